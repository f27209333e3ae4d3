// Ceres plumbing both methods share: the parameter block with its bounds and
// priors, the solver's options, progress and interruption, the covariance.
#include <ceres/ceres.h>
#include <ceres/dynamic_autodiff_cost_function.h>

#include <algorithm>
#include <cmath>
#include <tuple>
#include <limits>
#include <stdexcept>
#include <thread>

#include "common/parallel.h"
#include "identification/internal.h"

namespace fassmc::identification::internal {
namespace {

// (p_k - p0_k) / std_k in units of the data residuals' standard deviation.
struct PriorResidual {
  int k;
  double mean, inv_std;
  template <typename J>
  bool operator()(const J* p, J* r) const {
    r[0] = (p[k] - J(mean)) * J(inv_std);
    return true;
  }
  // The same on the blocks of a DynamicAutoDiffCostFunction.
  template <typename J>
  bool operator()(J const* const* blocks, J* r) const {
    return (*this)(blocks[0], r);
  }
};

// The prior's cost on a parameter block of n: fixed-size for a hand-written
// mechanism's ten, sized at run time for a URDF robot's.
ceres::CostFunction* PriorCost(int n, const PriorResidual& prior) {
  if (n == kNumMechanismParams) {
    return new ceres::AutoDiffCostFunction<PriorResidual, 1, kNumMechanismParams>(new PriorResidual(prior));
  }
  auto* cost = new ceres::DynamicAutoDiffCostFunction<PriorResidual>(new PriorResidual(prior));
  cost->AddParameterBlock(n);
  cost->SetNumResiduals(1);
  return cost;
}

// The default bounds of parameter `name`: masses from 1e-6 kg, first moments
// and products of inertia free, every other parameter from 0.
std::pair<double, double> DefaultBounds(const std::string& name) {
  const double inf = std::numeric_limits<double>::infinity();
  const int kind = LinkParamKind(name);
  if (name == "m1" || name == "m2" || name == "m_p" || kind == 0) return {1e-6, inf};
  for (int free : {1, 2, 3, 5, 6, 8}) {  // first moments, products of inertia
    if (kind == free) return {-inf, inf};
  }
  return {0.0, inf};
}

}  // namespace

SolveSetup MakeSolveSetup(const RobotParams<double>& robot, const IdentifyOptions& opt,
                          const std::vector<std::string>& base, const std::atomic<bool>* interrupt) {
  SolveSetup setup;
  setup.names = DynamicParamNames(robot);
  const std::vector<std::string>& names = setup.names;
  setup.interrupt = interrupt;
  setup.initial = GetDynamicParams(robot);
  const int n = static_cast<int>(names.size());
  setup.lower.resize(n);
  setup.upper.resize(n);
  // Bounds: the defaults, or the options'; the robot file's value must lie within.
  for (int k = 0; k < n; ++k) {
    const std::string& name = names[k];
    std::tie(setup.lower[k], setup.upper[k]) = DefaultBounds(name);
    const auto b = opt.bounds.find(name);
    if (b != opt.bounds.end()) {
      setup.lower[k] = b->second.first;
      setup.upper[k] = b->second.second;
    }
    if (!(setup.initial[k] >= setup.lower[k] && setup.initial[k] <= setup.upper[k])) {
      throw FieldError("bounds." + name, "the robot file's value " + std::to_string(setup.initial[k]) + " lies outside the bounds");
    }
  }
  for (const std::string& name : base) setup.vary.push_back(ParamIndex(names, name));
  // Priors on identified parameters only; their unit is the residual's
  // standard deviation, which a first fit without priors estimates.
  for (const auto& [name, s] : opt.prior_std) {
    const int k = ParamIndex(names, name);
    if (std::find(setup.vary.begin(), setup.vary.end(), k) != setup.vary.end()) setup.priors.push_back({k, s});
  }
  return setup;
}

bool AtBound(const SolveSetup& setup, const ParamVector& q, int k) {
  const double scale = std::max(std::abs(q[k]), 1e-12);
  return std::abs(q[k] - setup.lower[k]) <= 1e-9 * scale || std::abs(q[k] - setup.upper[k]) <= 1e-9 * scale;
}

ProgressCallback::ProgressCallback(const std::function<void(int, double)>& f, const std::atomic<bool>* interrupt)
    : f_(f), interrupt_(interrupt) {}

ceres::CallbackReturnType ProgressCallback::operator()(const ceres::IterationSummary& s) {
  if (f_) f_(s.iteration, s.cost);
  // Terminating "successfully" keeps the parameters of the last accepted step.
  return interrupt_ && interrupt_->load() ? ceres::SOLVER_TERMINATE_SUCCESSFULLY : ceres::SOLVER_CONTINUE;
}

ceres::LossFunction* MakeLoss(Loss loss, double scale) {
  switch (loss) {
    case Loss::kNone: return nullptr;
    case Loss::kHuber: return new ceres::HuberLoss(scale);
    case Loss::kCauchy: return new ceres::CauchyLoss(scale);
    case Loss::kSoftL1: return new ceres::SoftLOneLoss(scale);
  }
  return nullptr;
}

void AddParameterBlock(const SolveSetup& setup, double* p, ceres::Problem* problem) {
  const int n = static_cast<int>(setup.initial.size());
  problem->AddParameterBlock(p, n);
  std::vector<int> fixed;
  for (int k = 0; k < n; ++k) {
    if (std::find(setup.vary.begin(), setup.vary.end(), k) == setup.vary.end()) fixed.push_back(k);
  }
  if (!fixed.empty()) problem->SetManifold(p, new ceres::SubsetManifold(n, fixed));
  for (int k : setup.vary) {
    if (std::isfinite(setup.lower[k])) problem->SetParameterLowerBound(p, k, setup.lower[k]);
    if (std::isfinite(setup.upper[k])) problem->SetParameterUpperBound(p, k, setup.upper[k]);
  }
  for (const auto& [k, std] : setup.priors) {
    problem->AddResidualBlock(PriorCost(n, {k, setup.initial[k], setup.prior_scale / std}), nullptr, p);
  }
}

int NumThreads(const IdentifyOptions& opt) {
  return opt.threads > 0 ? opt.threads : DefaultThreads();
}

void Solve(const IdentifyOptions& opt, ceres::LinearSolverType solver, const std::function<void(int, double)>& progress,
           const std::atomic<bool>* interrupt, ceres::Problem* problem, SolveReport* report) {
  ceres::Solver::Options so;
  so.linear_solver_type = solver;
  so.max_num_iterations = opt.max_iterations;
  so.num_threads = NumThreads(opt);
  so.logging_type = ceres::SILENT;
  // Parameters to 1e-9 relative are far finer than any log determines them.
  so.function_tolerance = 1e-10;
  so.parameter_tolerance = 1e-9;
  so.gradient_tolerance = 1e-14;
  ProgressCallback cb(progress, interrupt);
  so.callbacks.push_back(&cb);
  ceres::Solver::Summary summary;
  ceres::Solve(so, problem, &summary);
  report->iterations = static_cast<int>(summary.iterations.size()) - 1;
  report->initial_cost = summary.initial_cost;
  report->final_cost = summary.final_cost;
  report->termination = summary.termination_type == ceres::CONVERGENCE     ? Termination::kConverged
                        : summary.termination_type == ceres::NO_CONVERGENCE ? Termination::kNoConvergence
                        : summary.termination_type == ceres::USER_SUCCESS   ? Termination::kInterrupted
                                                                            : Termination::kFailure;
  report->termination_message = summary.message;
  report->num_residuals = summary.num_residuals;
}

bool ComputeCovariance(double* p, ceres::Problem* problem, bool sparse, int threads, SolveReport* report,
                       const double* gains, int num_gains) {
  ceres::Covariance::Options copt;
  copt.algorithm_type = sparse ? ceres::SPARSE_QR : ceres::DENSE_SVD;
  if (!sparse) {
    copt.null_space_rank = -1;
    copt.min_reciprocal_condition_number = 1e-14;
  }
  copt.num_threads = threads;
  ceres::Covariance cov(copt);
  std::vector<std::pair<const double*, const double*>> blocks{{p, p}};
  if (gains) blocks.push_back({gains, gains});
  if (!cov.Compute(blocks, problem)) {
    report->covariance_failure = "ceres::Covariance could not invert the problem's Jacobian";
    return false;
  }
  const int n = problem->ParameterBlockSize(p);
  report->covariance.resize(n, n);
  cov.GetCovarianceBlock(p, p, report->covariance.data());
  if (gains) {
    report->gain_covariance.resize(num_gains, num_gains);
    cov.GetCovarianceBlock(gains, gains, report->gain_covariance.data());
  }
  return true;
}

}  // namespace fassmc::identification::internal
