// The tuning problem for every registered mechanism; the Jet instantiations
// of the simulator live here and nowhere else.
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

template <class Tag>
double TuningProblem<Tag>::CentralGradient(const std::vector<double>& x, std::vector<double>* grad,
                                           std::string* reason) const {
  const double J = Cost(x, reason);
  std::string why;
  *grad = CalcCentralDifferences([&](const std::vector<double>& xk) { return Cost(xk, &why); }, x, gradient_.fd_step);
  if (!reason->empty()) grad->assign(x.size(), 0.0);
  return J;
}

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

#define FASSMC_INSTANTIATE_PROBLEM(M) template class TuningProblem<MechanismTag<M>>;
FASSMC_FOR_EACH_MECHANISM(FASSMC_INSTANTIATE_PROBLEM)
#undef FASSMC_INSTANTIATE_PROBLEM

}  // namespace fassmc::tuning
