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
      const auto t0 = std::chrono::steady_clock::now();
      std::string answer;
      try {
        const std::string result = hooks.run(request);
        answer = Answer('R', Seconds(t0), result);
        if (!result.empty()) ++out.finished;
      } catch (const std::exception& e) {
        answer = Answer('E', Seconds(t0), e.what());
      }
      Send(answer, 0, kTagResult);
    }
    return out;
  }

  JobsOutcome Coordinate(const JobGraph& g, const JobHooks& hooks, const std::atomic<bool>* interrupt) {
    ReadySet ready(g);
    JobsOutcome out;
    const int n = JobsToRun(g);
    std::vector<int> busy(size_, -1);  // the job each rank runs; rank 0: its worker thread
    std::string first_error;
    auto stopped = [&] { return (interrupt && interrupt->load()) || !first_error.empty(); };
    auto handle = [&](int rank, const Answered& a) {
      const int job = busy[rank];
      busy[rank] = -1;
      if (a.kind == 'E') {
        if (first_error.empty()) first_error = a.body;
        return;
      }
      ready.Finished(job, !a.body.empty());
      if (!a.body.empty()) ++out.finished;
      hooks.finished(job, a.body, a.seconds, rank);
    };
    // Rank 0's own worker: a thread that runs what it is given.
    std::mutex mu;
    std::optional<std::string> local_request;
    std::optional<Answered> local_answer;
    std::atomic<bool> local_quit{false};
    std::thread local([&] {
      for (;;) {
        std::string request;
        {
          std::unique_lock<std::mutex> lock(mu);
          if (!local_request) {
            lock.unlock();
            if (local_quit) return;
            std::this_thread::sleep_for(std::chrono::milliseconds(1));
            continue;
          }
          request = *local_request;
          local_request.reset();
        }
        const auto t0 = std::chrono::steady_clock::now();
        Answered a{'R', 0.0, ""};
        try {
          a.body = hooks.run(request);
        } catch (const std::exception& e) {
          a = {'E', 0.0, e.what()};
        }
        a.seconds = Seconds(t0);
        std::lock_guard<std::mutex> lock(mu);
        local_answer = a;
      }
    });
    auto running = [&] {
      for (int b : busy) {
        if (b >= 0) return true;
      }
      return false;
    };
    std::optional<std::chrono::steady_clock::time_point> stop_time;
    for (;;) {
      bool progress = false;
      if (!stopped()) {
        for (int r = 0; r < size_ && !ready.Empty(); ++r) {
          if (busy[r] >= 0) continue;
          const int job = ready.Take();
          busy[r] = job;
          const std::string request = hooks.request(job);
          if (r == 0) {
            std::lock_guard<std::mutex> lock(mu);
            local_request = request;
          } else {
            Send(request, r, kTagJob);
          }
          progress = true;
        }
      } else if (!stop_time) {
        stop_time = std::chrono::steady_clock::now();
      }
      int flag = 0;
      MPI_Status status;
      MPI_Iprobe(MPI_ANY_SOURCE, kTagResult, MPI_COMM_WORLD, &flag, &status);
      if (flag) {
        const int source = status.MPI_SOURCE;
        handle(source, Parse(Receive(status)));
        progress = true;
      }
      {
        std::optional<Answered> a;
        {
          std::lock_guard<std::mutex> lock(mu);
          a.swap(local_answer);
        }
        if (a) {
          handle(0, *a);
          progress = true;
        }
      }
      if (!running() && (ready.Empty() || stopped())) break;
      // Stopped: the running jobs have 30 s to stop too (a rank that never
      // answers is lost; the job is reported as not finished).
      if (stop_time && Seconds(*stop_time) > 30.0) break;
      if (!progress) std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    local_quit = true;
    local.join();
    clean_ = !running();
    for (int r = 1; r < size_; ++r) {
      if (busy[r] < 0) Send("", r, kTagStop);
    }
    serving_ = false;
    if (!first_error.empty()) throw std::runtime_error(first_error);
    out.interrupted = interrupt && interrupt->load();
    out.unfinished = n - out.finished;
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
