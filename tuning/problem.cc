// The tuning problem for every registered mechanism; the Jet instantiations
// of the simulator live here and nowhere else.
#include "tuning/problem.h"

#include <ceres/jet.h>

#include <future>
#include <stdexcept>

#include "models/registry.h"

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
  std::vector<std::future<std::pair<double, std::string>>> jobs;
  for (const TuningScenario& sc : scenarios_) {
    jobs.push_back(std::async(scenarios_.size() > 1 ? std::launch::async : std::launch::deferred, [&, &sc = sc] {
      std::string why;
      const double J = ScenarioCost<Mech>(robot_, base_, tunables_, values, sc, cost_, &why);
      return std::make_pair(J, why);
    }));
  }
  std::vector<double> J;
  reason->clear();
  for (auto& j : jobs) {
    auto [value, why] = j.get();
    J.push_back(value);
    if (!why.empty() && reason->empty()) *reason = why;
  }
  if (per_scenario) *per_scenario = J;
  return Aggregate(J, cost_);
}

template <class Tag>
double TuningProblem<Tag>::CostAndGradient(const std::vector<double>& x, std::vector<double>* grad,
                                           std::string* reason) const {
  using Jet = ceres::Jet<double, kJetSize>;
  using JetMech = typename Tag::template Of<Jet>;
  const int n = dimension();
  const int passes = (n + kJetSize - 1) / kJetSize;
  // One job per (pass, scenario): pass p seeds the derivatives of x[p*16 .. p*16+15].
  struct Out {
    Jet J;
    std::string why;
  };
  std::vector<std::future<Out>> jobs;
  for (int p = 0; p < passes; ++p) {
    for (const TuningScenario& sc : scenarios_) {
      jobs.push_back(std::async(std::launch::async, [&, p, &sc = sc] {
        std::vector<Jet> values(n);
        for (int k = 0; k < n; ++k) {
          Jet xk(x[k]);
          if (k >= p * kJetSize && k < (p + 1) * kJetSize) xk.v[k - p * kJetSize] = 1.0;
          values[k] = TunableValue(tunables_[k], xk);
        }
        Out o;
        o.J = ScenarioCost<JetMech>(robot_, base_, tunables_, values, sc, cost_, &o.why);
        return o;
      }));
    }
  }
  grad->assign(n, 0.0);
  reason->clear();
  double cost = 0.0;
  const size_t ns = scenarios_.size();
  for (int p = 0; p < passes; ++p) {
    std::vector<Jet> J;
    for (size_t s = 0; s < ns; ++s) {
      Out o = jobs[p * ns + s].get();
      if (!o.why.empty() && reason->empty()) *reason = o.why;
      J.push_back(o.J);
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
