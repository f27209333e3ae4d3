// A tuning problem: the cost of a controller's tunables x over the job's
// scenarios, and its gradient by one of three methods:
//   adjoint  the discrete adjoint (tuning/adjoint.h): one forward run and
//            one reverse sweep per scenario, whatever the number of tunables;
//   forward  forward-mode automatic differentiation through the same loop
//            (Jets of kJetSize derivatives, ceil(n / kJetSize) passes), the check;
//   central  central differences of the cost (2 n runs per scenario).
// The first two are exact to rounding and agree with each other to rounding.
// Independent runs (scenarios, passes) go to separate threads (at most
// `threads`, each writing its own slot, so the result does not depend on
// them). Immutable after construction, so it may be evaluated from several threads.
#pragma once

#include <string>
#include <vector>

#include "tuning/adjoint.h"
#include "tuning/cost.h"
#include "tuning/tunables.h"

namespace fassmc::tuning {

inline constexpr int kJetSize = 16;

enum class GradientMethod { kAdjoint, kForward, kCentral };

}  // namespace fassmc::tuning

template <>
struct fassmc::EnumTable<fassmc::tuning::GradientMethod> {
  using G = fassmc::tuning::GradientMethod;
  static constexpr const char* kNoun = "gradient method";
  static constexpr std::array<std::pair<G, const char*>, 3> kEntries{
      {{G::kAdjoint, "adjoint"}, {G::kForward, "forward"}, {G::kCentral, "central"}}};
};

namespace fassmc::tuning {

struct GradientOptions {
  GradientMethod method = GradientMethod::kAdjoint;
  double max_memory_mb = 256.0;  // adjoint: what one scenario's sweep may keep
  double fd_step = 3e-5;         // central: the relative step (tuning/gradcheck.h)
  AdjointOptions::Fault fault;   // adjoint: a fault injected in tests (none by default)
};

template <class Tag>
class TuningProblem {
 public:
  // `threads`: at most this many runs at once (ParallelFor; <= 0: every core).
  TuningProblem(RobotParams<double> robot, ControllerOptions base, std::vector<Tunable> tunables,
                std::vector<TuningScenario> scenarios, CostOptions cost, int threads = 0,
                GradientOptions gradient = {})
      : robot_(std::move(robot)), base_(std::move(base)), tunables_(std::move(tunables)),
        scenarios_(std::move(scenarios)), cost_(std::move(cost)), threads_(threads), gradient_(gradient) {}

  int dimension() const { return static_cast<int>(tunables_.size()); }
  const std::vector<Tunable>& tunables() const { return tunables_; }
  const std::vector<TuningScenario>& scenarios() const { return scenarios_; }
  const ControllerOptions& base() const { return base_; }
  const CostOptions& cost_options() const { return cost_; }
  int threads() const { return threads_; }
  const GradientOptions& gradient() const { return gradient_; }

  // The cost at x; *reason names the failed scenario, if any. `per_scenario`
  // receives each J_s.
  double Cost(const std::vector<double>& x, std::string* reason,
              std::vector<double>* per_scenario = nullptr) const;

  // The cost and its gradient with respect to x by the problem's method
  // (a zero gradient when a run fails).
  double CostAndGradient(const std::vector<double>& x, std::vector<double>* grad, std::string* reason) const {
    return CostAndGradient(gradient_.method, x, grad, reason);
  }
  // The same by `method`; `stats`, for the adjoint, what the first scenario's sweep kept.
  double CostAndGradient(GradientMethod method, const std::vector<double>& x, std::vector<double>* grad,
                         std::string* reason, AdjointStats* stats = nullptr) const;

  // The tunables' values at x.
  std::vector<double> Values(const std::vector<double>& x) const;

 private:
  double ForwardGradient(const std::vector<double>& x, std::vector<double>* grad, std::string* reason) const;
  double AdjointGradient(const std::vector<double>& x, std::vector<double>* grad, std::string* reason,
                         AdjointStats* stats) const;
  double CentralGradient(const std::vector<double>& x, std::vector<double>* grad, std::string* reason) const;

  RobotParams<double> robot_;
  ControllerOptions base_;
  std::vector<Tunable> tunables_;
  std::vector<TuningScenario> scenarios_;
  CostOptions cost_;
  int threads_ = 0;
  GradientOptions gradient_;
};

}  // namespace fassmc::tuning
