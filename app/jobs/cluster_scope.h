// The coordinator/worker handshake every command that spreads jobs over
// MPI ranks goes through (tune, validate, study; docs/studies.md, "Under MPI"):
//
//   ClusterScope scope;
//   if (scope.ServeIfWorker(graph, run)) return 0;  // ranks above 0
//   ... check the inputs: a throw releases the waiting ranks ...
//   scope.Go();          // jobs will come: scope.cluster().Run(...)
//
// The worker ranks wait for the coordinator's word. The coordinator says it
// once: Go() when jobs will come, NoJobs() when they will not (a single
// search), or, should it leave the scope without either (bad input, a
// throw) after ServeIfWorker, the scope says "no jobs" on its way out so
// that no rank waits for ever. Input every rank reads before
// ServeIfWorker fails alike on all of them, and needs no word. Without MPI the scope is this process alone and every word is
// free.
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "app/jobs/scheduler.h"

namespace fassmc {

class ClusterScope {
 public:
  ClusterScope() : cluster_(JoinCluster()) {}
  ~ClusterScope() {
    if (cluster_->coordinator() && waiting_ && !said_) cluster_->Start(false);
  }
  ClusterScope(const ClusterScope&) = delete;
  ClusterScope& operator=(const ClusterScope&) = delete;

  Cluster& cluster() { return *cluster_; }
  bool coordinator() const { return cluster_->coordinator(); }

  // On a rank above 0: waits for the coordinator's word and, when jobs
  // come, serves them (serve(cluster) calls Run); returns true, and the
  // command ends. On the coordinator: returns false at once.
  bool ServeIfWorker(const std::function<void(Cluster&)>& serve) {
    waiting_ = true;
    if (cluster_->coordinator()) return false;
    if (cluster_->Start(false)) serve(*cluster_);
    return true;
  }
  // The same, serving the jobs of `graph` one at a time with `run`.
  bool ServeIfWorker(const JobGraph& graph, const std::function<std::string(const std::string&)>& run,
                     const std::atomic<bool>* interrupt) {
    return ServeIfWorker([&](Cluster& c) {
      JobHooks hooks;
      hooks.run = run;
      c.Run(graph, hooks, 1, interrupt);
    });
  }

  // The coordinator's word: jobs will come (Run follows) or none will.
  void Go() { Say(true); }
  void NoJobs() { Say(false); }

 private:
  void Say(bool go) {
    if (said_) return;
    said_ = true;
    cluster_->Start(go);
  }

  std::unique_ptr<Cluster> cluster_;
  bool waiting_ = false;  // the other ranks wait for the word (ServeIfWorker was called)
  bool said_ = false;
};

}  // namespace fassmc
