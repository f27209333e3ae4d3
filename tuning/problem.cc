// The tuning problem for every registered mechanism: the cost and the
// gradient by differences here; the gradient by forward-mode Jets in
// problem_forward.cc and by the adjoint in problem_adjoint.cc (split, so that
// the heaviest instantiations of the build compile in parallel).
#include "tuning/problem.h"

#include <ceres/jet.h>

#include <stdexcept>

#include "common/parallel.h"
#include "models/registry.h"
#include "tuning/gradcheck.h"

namespace fassmc::tuning {

void CostOptions::Validate() const {
  CostOptions copy = *this;
  CheckFields(&copy, FieldContext{});
}

template <class Tag>
std::vector<double> TuningProblem<Tag>::Values(const std::vector<double>& x) const {
  std::vector<double> v(x.size());
  for (size_t k = 0; k < x.size(); ++k) v[k] = TunableValue(tunables_[k], x[k]);
  return v;
}

template <class Tag>
double TuningProblem<Tag>::Cost(const std::vector<double>& x, std::string* reason,
                                std::vector<double>* per_scenario) const {
  using Mech = typename Tag::template Of<double>;
  const std::vector<double> values = Values(x);
  // One run per scenario, each into its own slot.
  const int ns = static_cast<int>(scenarios_.size());
  std::vector<double> J(ns);
  std::vector<std::string> why(ns);
  ParallelFor(ns, threads_, [&](int s) {
    J[s] = ScenarioCost<Mech>(robot_, base_, tunables_, values, scenarios_[s], cost_, &why[s]);
  });
  // The first failure in scenario order, and the aggregate.
  reason->clear();
  for (const std::string& w : why) {
    if (!w.empty() && reason->empty()) *reason = w;
  }
  if (per_scenario) *per_scenario = J;
  return Aggregate(J, cost_);
}

template <class Tag>
double TuningProblem<Tag>::CostAndGradient(GradientMethod method, const std::vector<double>& x,
                                           std::vector<double>* grad, std::string* reason,
                                           AdjointStats* stats) const {
  switch (method) {
    case GradientMethod::kForward: return ForwardGradient(x, grad, reason);
    case GradientMethod::kCentral: return CentralGradient(x, grad, reason);
    case GradientMethod::kAdjoint: break;
  }
  return AdjointGradient(x, grad, reason, stats);
}

template <class Tag>
double TuningProblem<Tag>::CentralGradient(const std::vector<double>& x, std::vector<double>* grad,
                                           std::string* reason) const {
  const double J = Cost(x, reason);
  std::string why;
  *grad = CalcCentralDifferences([&](const std::vector<double>& xk) { return Cost(xk, &why); }, x, gradient_.fd_step);
  if (!reason->empty()) grad->assign(x.size(), 0.0);
  return J;
}

#define FASSMC_INSTANTIATE_PROBLEM(M) template class TuningProblem<MechanismTag<M>>;
FASSMC_FOR_EACH_MECHANISM(FASSMC_INSTANTIATE_PROBLEM)
FASSMC_FOR_EACH_TREE_MECHANISM(FASSMC_INSTANTIATE_PROBLEM)
#undef FASSMC_INSTANTIATE_PROBLEM

}  // namespace fassmc::tuning
