// The tuning problem's gradient by the discrete adjoint (tuning/adjoint.h),
// for every registered mechanism.
#include "tuning/problem.h"

#include "common/parallel.h"
#include "models/registry.h"

namespace fassmc::tuning {

template <class Tag>
double TuningProblem<Tag>::AdjointGradient(const std::vector<double>& x, std::vector<double>* grad,
                                           std::string* reason, AdjointStats* stats) const {
  const int n = dimension();
  const int ns = static_cast<int>(scenarios_.size());
  const std::vector<double> values = Values(x);
  // One sweep per scenario, each into its own slot: J_s and dJ_s/dvalues.
  std::vector<double> J(ns);
  std::vector<std::vector<double>> dJ(ns);
  std::vector<std::string> why(ns);
  std::vector<AdjointStats> kept(ns);
  const AdjointOptions opt{gradient_.max_memory_mb, gradient_.fault};
  ParallelFor(ns, threads_, [&](int s) {
    J[s] = ScenarioCostAndAdjoint<Tag>(robot_, base_, tunables_, values, scenarios_[s], cost_, opt, &dJ[s], &why[s],
                                       &kept[s]);
  });
  if (stats) *stats = kept[0];
  reason->clear();
  for (const std::string& w : why) {
    if (!w.empty() && reason->empty()) *reason = w;
  }
  // dJ/dx_k = sum_s w_s dJ_s/dvalue_k dvalue_k/dx_k, the weights w_s = dJ/dJ_s
  // and dvalue/dx by reverse mode through Aggregate and TunableValue themselves.
  ad::Tape tape;
  ad::TapeScope scope(&tape);
  std::vector<ad::Var> Jv, xv, vv;
  for (double j : J) Jv.push_back(ad::Var::Input(j));
  const ad::Var total = Aggregate(Jv, cost_);
  for (int k = 0; k < n; ++k) {
    xv.push_back(ad::Var::Input(x[k]));
    vv.push_back(TunableValue(tunables_[k], xv[k]));
  }
  std::vector<double> adj(tape.size(), 0.0);
  if (!total.constant()) adj[total.index()] = 1.0;
  tape.Sweep(&adj);
  std::vector<double> w(ns);
  for (int s = 0; s < ns; ++s) {
    w[s] = adj[Jv[s].index()];
    adj[Jv[s].index()] = 0.0;
  }
  for (int k = 0; k < n; ++k) {
    double dvalue = 0.0;
    for (int s = 0; s < ns; ++s) dvalue += w[s] * dJ[s][k];
    adj[vv[k].index()] += dvalue;
  }
  tape.Sweep(&adj);
  grad->assign(n, 0.0);
  for (int k = 0; k < n; ++k) (*grad)[k] = adj[xv[k].index()];
  if (!reason->empty()) grad->assign(n, 0.0);  // a failed run has no useful slope
  return total.value();
}

#define FASSMC_INSTANTIATE_ADJOINT(M)                                                                    \
  template double TuningProblem<MechanismTag<M>>::AdjointGradient(const std::vector<double>&, std::vector<double>*, \
                                                                  std::string*, AdjointStats*) const;
FASSMC_FOR_EACH_MECHANISM(FASSMC_INSTANTIATE_ADJOINT)
FASSMC_FOR_EACH_TREE_MECHANISM(FASSMC_INSTANTIATE_ADJOINT)
#undef FASSMC_INSTANTIATE_ADJOINT

}  // namespace fassmc::tuning
