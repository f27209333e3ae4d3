// What the local and the MPI schedulers share: the set of ready jobs.
#pragma once

#include <set>
#include <utility>
#include <vector>

#include "app/jobs/scheduler.h"

namespace fassmc {

// The jobs whose dependencies are all done, by priority; Finished() makes
// the dependents of a finished job ready (a job that did not finish leaves
// them waiting for ever).
class ReadySet {
 public:
  explicit ReadySet(const JobGraph& g);
  bool Empty() const { return ready_.empty(); }
  int Take();
  void Finished(int job, bool ok);

 private:
  const JobGraph& g_;
  std::vector<int> waiting_;
  std::vector<std::vector<int>> dependents_;
  std::set<std::pair<int, int>> ready_;  // (priority, job)
};

int JobsToRun(const JobGraph& g);

}  // namespace fassmc
