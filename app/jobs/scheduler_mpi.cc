// The scheduler over MPI ranks (built when CMake finds MPI): rank 0 hands
// out one job at a time to every rank that is free, its own worker thread
// among them, and gathers the results as they come; only rank 0's main
// thread calls MPI (MPI_THREAD_FUNNELED).
#include <mpi.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <thread>

#include "app/jobs/scheduler.h"
#include "app/jobs/scheduler_internal.h"
#include "common/parallel.h"
#include "common/stopwatch.h"

namespace fassmc {
namespace {

constexpr int kTagJob = 1;
constexpr int kTagStop = 2;
constexpr int kTagResult = 3;

void Send(const std::string& s, int dest, int tag) {
  if (s.size() > static_cast<size_t>(std::numeric_limits<int>::max())) throw std::runtime_error("MPI message too long");
  MPI_Send(s.data(), static_cast<int>(s.size()), MPI_CHAR, dest, tag, MPI_COMM_WORLD);
}

// The message `status` announced (MPI_Probe or MPI_Iprobe).
std::string Receive(const MPI_Status& status) {
  int count = 0;
  MPI_Get_count(&status, MPI_CHAR, &count);
  std::string s(count, '\0');
  MPI_Recv(s.data(), count, MPI_CHAR, status.MPI_SOURCE, status.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  return s;
}

// A worker's answer: 'R' and the result, or 'E' and an error's message;
// then the seconds the job took, a newline, and the body.
std::string Answer(char kind, double seconds, const std::string& body) {
  return std::string(1, kind) + std::to_string(seconds) + "\n" + body;
}

struct Answered {
  char kind;
  double seconds;
  std::string body;
};

Answered Parse(const std::string& s) {
  const size_t nl = s.find('\n');
  if (s.empty() || nl == std::string::npos) throw std::runtime_error("a malformed answer from an MPI rank");
  return {s[0], std::atof(s.substr(1, nl - 1).c_str()), s.substr(nl + 1)};
}

// Rank 0's side of one Run: it hands the ready jobs to the free ranks, its
// own worker among them, and gathers their answers as they come.
// Runs one request with `hooks`, timed: its result, or the message of what it threw.
Answered RunJob(const JobHooks& hooks, const std::string& request) {
  const Stopwatch watch;
  Answered a{'R', 0.0, ""};
  try {
    a.body = hooks.run(request);
  } catch (const std::exception& e) {
    a = {'E', 0.0, e.what()};
  }
  a.seconds = watch.Seconds();
  return a;
}

class Coordination {
 public:
  Coordination(const JobGraph& g, const JobHooks& hooks, const std::atomic<bool>* interrupt, int ranks)
      : ready_(g), hooks_(hooks), interrupt_(interrupt), busy_(ranks, -1) {}

  // Until every job has finished or, once stopped, the running ones have
  // answered (or had 30 s to). Two threads of the one pool
  // (common/parallel.h): the calling one coordinates, and is the only one to
  // call MPI; the other is rank 0's worker.
  void Run() {
    RunOnThreads(2, [&](int worker) {
      if (worker == 1) return Work();
      struct QuitOnExit {
        std::atomic<bool>* quit;
        ~QuitOnExit() { *quit = true; }
      } quit{&local_quit_};
      Coordinate();
    });
  }

  // Whether a rank (or rank 0's worker) still runs a job; which one each runs.
  bool Running() const {
    for (int b : busy_) {
      if (b >= 0) return true;
    }
    return false;
  }
  const std::vector<int>& busy() const { return busy_; }
  // The first error a worker answered with; empty if none.
  const std::string& first_error() const { return first_error_; }
  int finished() const { return finished_; }

 private:
  bool Stopped() const { return (interrupt_ && interrupt_->load()) || !first_error_.empty(); }

  void Coordinate() {
    std::optional<Stopwatch> since_stop;
    for (;;) {
      bool progress = false;
      if (!Stopped()) {
        progress = HandOut();
      } else if (!since_stop) {
        since_stop.emplace();
      }
      progress = GatherRank() || progress;
      progress = GatherLocal() || progress;
      if (!Running() && (ready_.Empty() || Stopped())) break;
      // Stopped: the running jobs have 30 s to stop too (a rank that never
      // answers is lost; the job is reported as not finished).
      if (since_stop && since_stop->Seconds() > 30.0) break;
      if (!progress) std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }

  // Gives every free rank the ready job of highest priority; whether any was given.
  bool HandOut() {
    bool given = false;
    for (int r = 0; r < static_cast<int>(busy_.size()) && !ready_.Empty(); ++r) {
      if (busy_[r] >= 0) continue;
      const int job = ready_.Take();
      busy_[r] = job;
      const std::string request = hooks_.request(job);
      if (r == 0) {
        std::lock_guard<std::mutex> lock(mu_);
        local_request_ = request;
      } else {
        Send(request, r, kTagJob);
      }
      given = true;
    }
    return given;
  }

  // One answer of a rank above 0, if one has come.
  bool GatherRank() {
    int flag = 0;
    MPI_Status status;
    MPI_Iprobe(MPI_ANY_SOURCE, kTagResult, MPI_COMM_WORLD, &flag, &status);
    if (flag) Handle(status.MPI_SOURCE, Parse(Receive(status)));
    return flag != 0;
  }

  // The answer of rank 0's worker, if it has come.
  bool GatherLocal() {
    std::optional<Answered> a;
    {
      std::lock_guard<std::mutex> lock(mu_);
      a.swap(local_answer_);
    }
    if (a) Handle(0, *a);
    return a.has_value();
  }

  void Handle(int rank, const Answered& a) {
    const int job = busy_[rank];
    busy_[rank] = -1;
    if (a.kind == 'E') {
      if (first_error_.empty()) first_error_ = a.body;
      return;
    }
    ready_.Finished(job, !a.body.empty());
    if (!a.body.empty()) ++finished_;
    hooks_.finished(job, a.body, a.seconds, rank);
  }

  // Rank 0's worker: runs what it is given until told to quit.
  void Work() {
    for (;;) {
      std::string request;
      {
        std::unique_lock<std::mutex> lock(mu_);
        if (!local_request_) {
          lock.unlock();
          if (local_quit_) return;
          std::this_thread::sleep_for(std::chrono::milliseconds(1));
          continue;
        }
        request = *local_request_;
        local_request_.reset();
      }
      const Answered a = RunJob(hooks_, request);
      std::lock_guard<std::mutex> lock(mu_);
      local_answer_ = a;
    }
  }

  ReadySet ready_;
  const JobHooks& hooks_;
  const std::atomic<bool>* interrupt_;
  std::vector<int> busy_;  // the job each rank runs; rank 0: its worker thread
  std::string first_error_;
  int finished_ = 0;
  std::mutex mu_;  // guards the two below, between the coordinator and rank 0's worker
  std::optional<std::string> local_request_;
  std::optional<Answered> local_answer_;
  std::atomic<bool> local_quit_{false};
};

class MpiCluster : public Cluster {
 public:
  MpiCluster() {
    int provided = 0;
    MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
  }
  ~MpiCluster() override {
    // Ranks told to serve and never given a job (the coordinator failed
    // before Run) are idle: told to stop, they end. Ranks still busy (an
    // interrupt, a rank lost) would hang MPI_Finalize.
    if (rank_ == 0 && serving_ && clean_) {
      for (int r = 1; r < size_; ++r) Send("", r, kTagStop);
    }
    if (clean_) {
      MPI_Finalize();
    } else {
      MPI_Abort(MPI_COMM_WORLD, 130);
    }
  }
  int rank() const override { return rank_; }
  int size() const override { return size_; }
  const char* kind() const override { return "mpi"; }
  int Workers(int /*threads*/) const override { return size_; }

  // Non-blocking and polled on every rank, so that a rank waiting for the
  // coordinator sleeps instead of spinning on a core the work needs.
  void Broadcast(std::string* s) override {
    long long n = static_cast<long long>(s->size());
    Wait([&](MPI_Request* r) { MPI_Ibcast(&n, 1, MPI_LONG_LONG, 0, MPI_COMM_WORLD, r); });
    s->resize(static_cast<size_t>(n));
    Wait([&](MPI_Request* r) { MPI_Ibcast(s->data(), static_cast<int>(n), MPI_CHAR, 0, MPI_COMM_WORLD, r); });
  }

  bool Start(bool go) override {
    std::string word = go ? "go" : "stop";
    Broadcast(&word);
    serving_ = rank_ == 0 && word == "go";
    return word == "go";
  }

  JobsOutcome Run(const JobGraph& g, const JobHooks& hooks, int /*threads*/,
                  const std::atomic<bool>* interrupt) override {
    return rank_ == 0 ? Coordinate(g, hooks, interrupt) : Serve(hooks);
  }

 private:
  // Ranks above 0: one job at a time until told to stop.
  JobsOutcome Serve(const JobHooks& hooks) {
    JobsOutcome out;
    for (;;) {
      MPI_Status status;
      int flag = 0;
      while (MPI_Iprobe(0, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &status), !flag) {
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
      const std::string request = Receive(status);
      if (status.MPI_TAG == kTagStop) break;
      const Answered a = RunJob(hooks, request);
      if (a.kind == 'R' && !a.body.empty()) ++out.finished;
      const std::string answer = Answer(a.kind, a.seconds, a.body);
      Send(answer, 0, kTagResult);
    }
    return out;
  }

  JobsOutcome Coordinate(const JobGraph& g, const JobHooks& hooks, const std::atomic<bool>* interrupt) {
    Coordination c(g, hooks, interrupt, size_);
    c.Run();
    clean_ = !c.Running();
    for (int r = 1; r < size_; ++r) {
      if (c.busy()[r] < 0) Send("", r, kTagStop);
    }
    serving_ = false;
    if (!c.first_error().empty()) throw std::runtime_error(c.first_error());
    JobsOutcome out;
    out.finished = c.finished();
    out.interrupted = interrupt && interrupt->load();
    out.unfinished = JobsToRun(g) - out.finished;
    return out;
  }

  // Starts a non-blocking call and sleeps until it completes.
  template <class Start>
  static void Wait(Start&& start) {
    MPI_Request r;
    start(&r);
    int done = 0;
    while (MPI_Test(&r, &done, MPI_STATUS_IGNORE), !done) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }

  int rank_ = 0, size_ = 1;
  bool clean_ = true;
  bool serving_ = false;  // rank 0: the other ranks wait for jobs or a stop
};

}  // namespace

std::unique_ptr<Cluster> JoinCluster() {
  // Started by mpirun (Open MPI, or a PMI launcher): join the job's ranks.
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"}) {
    if (std::getenv(v)) return std::make_unique<MpiCluster>();
  }
  return std::make_unique<Cluster>();
}

bool BuiltWithMpi() { return true; }

}  // namespace fassmc
