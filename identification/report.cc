// What an identification reports: the torque fit, every parameter's status
// and standard error, the base parameters, the warnings.
#include <algorithm>
#include <cmath>
#include <sstream>

#include "identification/internal.h"

namespace fassmc::identification {

std::string BaseParameter::Formula() const {
  std::ostringstream s;
  s.precision(4);
  for (size_t k = 0; k < terms.size(); ++k) {
    const double c = terms[k].second;
    if (k == 0) {
      s << terms[k].first;
      continue;
    }
    s << (c < 0 ? " - " : " + ") << std::abs(c) << " " << terms[k].first;
  }
  return s.str();
}

namespace internal {

TorqueFit CompareTorques(const Eigen::MatrixXd& measured, const Eigen::MatrixXd& model, const PreparedData& prepared) {
  TorqueFit f;
  for (int k : prepared.rows) f.t.push_back(prepared.t[k]);
  f.measured = measured;
  f.model = model;
  f.num_samples = static_cast<int>(measured.rows());
  for (Eigen::Index i = 0; i < measured.cols(); ++i) {
    const Eigen::VectorXd m = measured.col(i), e = m - model.col(i);
    const double n = static_cast<double>(m.size());
    const double sse = e.squaredNorm(), sst = (m.array() - m.mean()).square().sum();
    f.rms_error.push_back(std::sqrt(sse / n));
    f.rms_torque.push_back(std::sqrt(m.squaredNorm() / n));
    f.r_squared.push_back(sst > 0 ? 1.0 - sse / sst : 0.0);
  }
  return f;
}

namespace {

bool Contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

// An identified parameter's standard error, status and warnings.
void ReportIdentified(const SolveSetup& setup, const ParamVector& p, const SolveReport& report, double sigma2, int k,
                      ParameterResult* r, std::vector<std::string>* warnings) {
  r->status = ParamStatus::kIdentified;
  if (report.covariance.size() > 0 && report.covariance(k, k) >= 0) {
    r->std_error = std::sqrt(sigma2 * report.covariance(k, k));
  }
  if (AtBound(setup, p, k)) {
    r->status = ParamStatus::kAtBound;
    r->note = "at its bound: the data push it beyond; its standard error does not apply";
    r->std_error = -1.0;
    warnings->push_back(r->name + " ended at its bound (" + std::to_string(p[k]) + ")");
  } else if (r->std_error > 0.1 * std::abs(p[k]) && std::abs(p[k]) > 0) {
    warnings->push_back(r->name + " is poorly determined: standard error " + std::to_string(r->std_error) +
                        " against a value of " + std::to_string(p[k]));
  }
}

}  // namespace

std::vector<ParameterResult> ParameterResults(const Selection& sel, const SolveSetup& setup, const ParamVector& p,
                                              const SolveReport& report, std::vector<std::string>* warnings) {
  const std::vector<std::string>& names = setup.names;
  // Standard errors: the covariance scaled by the residual variance.
  const int dof = std::max(1, report.num_residuals - static_cast<int>(setup.vary.size()));
  const double sigma2 = 2.0 * report.final_cost / dof;
  if (!report.covariance_failure.empty()) warnings->push_back("standard errors: " + report.covariance_failure);
  std::vector<ParameterResult> params;
  for (int k = 0; k < static_cast<int>(names.size()); ++k) {
    ParameterResult r;
    r.name = names[k];
    r.initial = setup.initial[k];
    r.value = p[k];
    const bool varied = std::find(setup.vary.begin(), setup.vary.end(), k) != setup.vary.end();
    if (!Contains(sel.free, names[k])) {
      r.status = ParamStatus::kFixed;
      r.note = "not free: the robot file's value";
    } else if (!varied) {
      r.status = ParamStatus::kNotIdentifiable;
      r.note = !Contains(sel.demoted, names[k])
                   ? "the data do not determine it apart from the identified parameters; held at its prior"
                   : "could carry a combination, but only by leaving its bounds; held at its prior while another "
                     "parameter carries it";
    } else {
      ReportIdentified(setup, p, report, sigma2, k, &r, warnings);
    }
    params.push_back(r);
  }
  return params;
}

std::vector<BaseParameter> BaseParameters(const Eigen::MatrixXd& dtau, const Selection& sel, const SolveSetup& setup,
                                          const ParamVector& p, const std::vector<ParameterResult>& params,
                                          std::vector<std::string>* warnings) {
  const std::vector<std::string>& names = setup.names;
  const std::vector<int>& base = setup.vary;
  std::vector<int> dependent;
  for (const auto& n : sel.analysis.dependent) dependent.push_back(ParamIndex(names, n));
  // What each base parameter carries, and a warning per dependent parameter.
  std::vector<std::vector<std::pair<std::string, double>>> extra(base.size());
  for (const Combination& comb : CalcCombinations(dtau, base, dependent, RoundingColumns(dtau, names))) {
    const int d = comb.dependent;
    if (!comb.reaches) {
      warnings->push_back(names[d] + " does not reach the torques at all on this log; held at its prior " +
                          std::to_string(p[d]));
      continue;
    }
    std::string where;
    for (const auto& [b, c] : comb.terms) {
      extra[b].push_back({names[d], c});
      where += (where.empty() ? "" : ", ") + names[base[b]];
    }
    warnings->push_back(names[d] + " is not identifiable from this log (it reaches the torques only through " +
                        (where.empty() ? std::string("the other parameters") : where) + "); held at its prior " +
                        std::to_string(p[d]));
  }
  // value = p_k + sum_d c_d p_d.
  std::vector<BaseParameter> out;
  for (size_t b = 0; b < base.size(); ++b) {
    BaseParameter bp;
    const int k = base[b];
    bp.name = names[k];
    bp.terms.push_back({names[k], 1.0});
    bp.value = p[k];
    for (const auto& [n, c] : extra[b]) {
      bp.terms.push_back({n, c});
      bp.value += c * p[ParamIndex(names, n)];
    }
    bp.std_error = params[k].std_error;
    out.push_back(bp);
  }
  return out;
}

void AddFitWarnings(IdentifyResult* res) {
  if (res->after.rank != res->before.rank) {
    res->warnings.push_back("the rank changed from " + std::to_string(res->before.rank) + " at the initial guess to " +
                            std::to_string(res->after.rank) + " at the solution");
  }
  for (size_t i = 0; i < res->fit.r_squared.size(); ++i) {
    if (res->fit.r_squared[i] < 0.9) {
      res->warnings.push_back("joint " + std::to_string(i + 1) + ": the model explains only " +
                              std::to_string(100 * res->fit.r_squared[i]) +
                              " % of the torque variance; does the robot file match the robot of the log?");
    }
  }
}

}  // namespace internal
}  // namespace fassmc::identification
