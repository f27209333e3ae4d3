// The tuning problem's gradient by forward-mode Jets, for every registered
// mechanism: the Jet instantiations of the simulator live here and nowhere else.
#include "tuning/problem.h"

#include <ceres/jet.h>

#include "common/parallel.h"
#include "models/registry.h"

namespace fassmc::tuning {

template <class Tag>
double TuningProblem<Tag>::ForwardGradient(const std::vector<double>& x, std::vector<double>* grad,
                                           std::string* reason) const {
  using Jet = ceres::Jet<double, kJetSize>;
  using JetMech = typename Tag::template Of<Jet>;
  const int n = dimension();
  const int passes = (n + kJetSize - 1) / kJetSize;
  const int ns = static_cast<int>(scenarios_.size());
  // One job per (pass, scenario), job p * ns + s: pass p seeds the
  // derivatives of x[p*16 .. p*16+15].
  std::vector<Jet> costs(passes * ns);
  std::vector<std::string> why(passes * ns);
  ParallelFor(passes * ns, threads_, [&](int job) {
    const int p = job / ns;
    std::vector<Jet> values(n);
    for (int k = 0; k < n; ++k) {
      Jet xk(x[k]);
      if (k >= p * kJetSize && k < (p + 1) * kJetSize) xk.v[k - p * kJetSize] = 1.0;
      values[k] = TunableValue(tunables_[k], xk);
    }
    costs[job] = ScenarioCost<JetMech>(robot_, base_, tunables_, values, scenarios_[job % ns], cost_, &why[job]);
  });
  // Each pass's aggregate gives its slice of the gradient, in job order.
  grad->assign(n, 0.0);
  reason->clear();
  double cost = 0.0;
  for (int p = 0; p < passes; ++p) {
    std::vector<Jet> J;
    for (int s = 0; s < ns; ++s) {
      if (!why[p * ns + s].empty() && reason->empty()) *reason = why[p * ns + s];
      J.push_back(costs[p * ns + s]);
    }
    const Jet total = Aggregate(J, cost_);
    cost = total.a;
    for (int k = p * kJetSize; k < std::min(n, (p + 1) * kJetSize); ++k) (*grad)[k] = total.v[k - p * kJetSize];
  }
  if (!reason->empty()) grad->assign(n, 0.0);  // a failed run has no useful slope
  return cost;
}

#define FASSMC_INSTANTIATE_FORWARD(M)                                                                    \
  template double TuningProblem<MechanismTag<M>>::ForwardGradient(const std::vector<double>&, std::vector<double>*, \
                                                                  std::string*) const;
FASSMC_FOR_EACH_MECHANISM(FASSMC_INSTANTIATE_FORWARD)
FASSMC_FOR_EACH_TREE_MECHANISM(FASSMC_INSTANTIATE_FORWARD)
#undef FASSMC_INSTANTIATE_FORWARD

}  // namespace fassmc::tuning
