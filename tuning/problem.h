// A tuning problem: the cost of a controller's tunables x over the job's
// scenarios, and its exact gradient by forward-mode automatic
// differentiation through the sampled-data RK4 loop (Jets of kJetSize
// derivatives, ceil(n / kJetSize) passes). Independent runs (scenarios,
// passes) go to separate threads (at most `threads`, each writing its own
// slot, so the result does not depend on them). Immutable after construction, so it may be
// evaluated from several threads.
#pragma once

#include <string>
#include <vector>

#include "tuning/cost.h"
#include "tuning/tunables.h"

namespace fassmc::tuning {

inline constexpr int kJetSize = 16;

template <class Tag>
class TuningProblem {
 public:
  // `threads`: at most this many runs at once (ParallelFor; <= 0: every core).
  TuningProblem(RobotParams<double> robot, ControllerOptions base, std::vector<Tunable> tunables,
                std::vector<TuningScenario> scenarios, CostOptions cost, int threads = 0)
      : robot_(std::move(robot)), base_(std::move(base)), tunables_(std::move(tunables)),
        scenarios_(std::move(scenarios)), cost_(std::move(cost)), threads_(threads) {}

  int dimension() const { return static_cast<int>(tunables_.size()); }
  const std::vector<Tunable>& tunables() const { return tunables_; }
  const std::vector<TuningScenario>& scenarios() const { return scenarios_; }
  const ControllerOptions& base() const { return base_; }
  const CostOptions& cost_options() const { return cost_; }
  int threads() const { return threads_; }

  // The cost at x; *reason names the failed scenario, if any. `per_scenario`
  // receives each J_s.
  double Cost(const std::vector<double>& x, std::string* reason,
              std::vector<double>* per_scenario = nullptr) const;

  // The cost and its gradient with respect to x (exact up to rounding).
  double CostAndGradient(const std::vector<double>& x, std::vector<double>* grad, std::string* reason) const;

  // The tunables' values at x.
  std::vector<double> Values(const std::vector<double>& x) const;

 private:
  RobotParams<double> robot_;
  ControllerOptions base_;
  std::vector<Tunable> tunables_;
  std::vector<TuningScenario> scenarios_;
  CostOptions cost_;
  int threads_ = 0;
};

}  // namespace fassmc::tuning
