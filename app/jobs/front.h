// The arithmetic of a trade-off study, apart from any file: which points of
// a front are non-dominated, the hypervolume a front dominates, which
// controller tracks best at each level of the other objective, and how long
// a set of jobs with dependencies takes on N workers under the study's
// scheduler (a simulation, for the scaling table).
#pragma once

#include <limits>
#include <string>
#include <vector>

namespace fassmc {

// A point of two objectives, both minimized.
struct FrontPoint {
  double x = 0.0;  // the second objective (chattering, energy)
  double y = 0.0;  // the first (RMS planar error)
};

// Per point, whether no other point is at least as good in both objectives
// and better in one. Equal points are all non-dominated.
std::vector<bool> NonDominated(const std::vector<FrontPoint>& points);

// The area dominated by `points` and bounded by `reference`, in log10 of
// both objectives (the plot's axes): decades squared. Points not below the
// reference in both objectives add nothing; points must be positive.
double LogHypervolume(const std::vector<FrontPoint>& points, const FrontPoint& reference);

// Who tracks best where: the levels of x (every point's x, ascending) split
// into runs over which one front reaches the lowest y among its points with
// x at or below the level. `leader` -1: no front has a point that low.
struct Leadership {
  double from = 0.0;                                      // the run starts at this x
  double to = std::numeric_limits<double>::infinity();    // and ends before this one
  int leader = -1;
  double y = 0.0;                                         // the leader's best y at `from`
};
std::vector<Leadership> Leaders(const std::vector<std::vector<FrontPoint>>& fronts);

// The time N workers need for jobs of the given durations, where job i
// starts only after every job of deps[i] has finished, a free worker taking
// the ready job of highest priority (a lower rank in `priority`; ties by
// index), as the study's scheduler does. Communication is free.
double SimulateSchedule(const std::vector<double>& durations, const std::vector<std::vector<int>>& deps,
                        const std::vector<int>& priority, int workers);

}  // namespace fassmc
