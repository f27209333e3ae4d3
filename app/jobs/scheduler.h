// Independent jobs with dependencies, run with dynamic load balancing: a
// free worker takes the ready job of highest priority, so that long and
// short jobs mix without anyone waiting for a fixed share. Workers are the
// local threads of one process, or the ranks of an MPI job (when fassmc was
// built with MPI and started by mpirun), rank 0 coordinating and working too.
// A job is a request string in and a result string out, so that it travels
// between processes as it is; the coordinator alone builds requests and
// sees results, in the order they finish.
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace fassmc {

struct JobGraph {
  std::vector<std::vector<int>> deps;  // job i waits for these
  std::vector<int> priority;           // lower first; ties by index
  std::vector<bool> done;              // finished earlier (a resumed run): never run
  int size() const { return static_cast<int>(deps.size()); }
};

struct JobHooks {
  // Coordinator: the request of job i, called once its dependencies are done.
  std::function<std::string(int job)> request;
  // Any worker: the result of a request; empty when the job did not finish
  // (interrupted). A job must be a function of its request alone.
  std::function<std::string(const std::string& request)> run;
  // Coordinator, one at a time: job i finished on `worker` (its rank, or 0
  // for the coordinator's own threads) after `seconds`. An empty result: the
  // job did not finish, and its dependents do not run.
  std::function<void(int job, const std::string& result, double seconds, int worker)> finished;
};

// What one run of jobs ended with.
struct JobsOutcome {
  int finished = 0;
  int unfinished = 0;       // started and not finished, or never started
  bool interrupted = false;
};

// The processes of this run: this one alone, or the ranks of an MPI job.
class Cluster {
 public:
  virtual ~Cluster() = default;
  virtual int rank() const { return 0; }
  virtual int size() const { return 1; }
  bool coordinator() const { return rank() == 0; }
  virtual const char* kind() const { return "threads"; }
  bool mpi() const { return std::string(kind()) == "mpi"; }
  // How many jobs Run runs at once: `threads` local ones (<= 0: every
  // core), or one per rank under MPI.
  virtual int Workers(int threads) const;
  // The coordinator's *s, on every process.
  virtual void Broadcast(std::string* /*s*/) {}
  // Before the jobs: the coordinator's word whether any will come (false: its
  // input was bad, and every process ends), which the other ranks wait for.
  // After Start(true) the coordinator calls Run once; should it throw
  // first, the cluster's end releases the waiting ranks.
  virtual bool Start(bool go) { return go; }
  // Every job of `g` not done. On the coordinator it returns when all have
  // finished, or (interrupt set) when the running ones have stopped, with
  // `threads` local threads working (<= 0: every core; under MPI, one per
  // rank); on the other ranks it serves jobs until the coordinator is done.
  virtual JobsOutcome Run(const JobGraph& g, const JobHooks& hooks, int threads, const std::atomic<bool>* interrupt);
};

// An MPI cluster when this process was started by mpirun (and fassmc built
// with MPI), this process alone otherwise. Only the study joins one.
std::unique_ptr<Cluster> JoinCluster();

// Whether this fassmc was built with MPI.
bool BuiltWithMpi();

}  // namespace fassmc
