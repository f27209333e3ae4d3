// Pieces the identification methods share (not a public interface).
#pragma once

#include <array>
#include <atomic>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <ceres/ceres.h>

#include "identification/identify.h"
#include "models/active_joint_model.h"
#include "models/robot_params.h"

namespace fassmc::identification::internal {

constexpr int kNumParams = 10;  // DynamicParamNames()
using ParamVector = std::array<double, kNumParams>;

int ParamIndex(const std::string& name);  // throws std::invalid_argument for an unknown name

// The dynamic parameters p (in DynamicParamNames order) written into a
// robot of any scalar.
template <typename J>
void SetDynamicParams(const J* p, RobotParams<J>* robot) {
  const std::vector<std::string>& names = DynamicParamNames();
  for (int k = 0; k < kNumParams; ++k) *FindScalarField(robot, names[k]) = p[k];
}
ParamVector GetDynamicParams(const RobotParams<double>& robot);

// The task poses of every sample, by forward kinematics from the previous
// one (the first from the mechanism's home pose). Throws
// std::invalid_argument naming the row when the angles do not close the loops.
template <class Mech>
Eigen::MatrixXd SolvePoses(const ActiveJointModel<Mech>& model, const Eigen::MatrixXd& theta, int first_row) {
  constexpr int kN = Mech::kNumActive, kNX = Mech::kNumTask;
  Eigen::MatrixXd X(theta.rows(), kNX);
  Vec<double, kNX> x = Mech::HomePose();
  FkOptions first;
  first.max_change = std::numeric_limits<double>::infinity();
  for (Eigen::Index k = 0; k < theta.rows(); ++k) {
    const Vec<double, kN> th = theta.row(k).transpose();
    const FkStatus st = model.ForwardKinematics(th, &x, k == 0 ? first : FkOptions{});
    if (st != FkStatus::kOk) {
      throw std::invalid_argument("theta: row " + std::to_string(k + 1 + first_row) +
                                  ": the angles do not fit the robot's geometry (forward kinematics: " +
                                  FkStatusMessage(st) + "); is it the robot the log was recorded on?");
    }
    X.row(k) = x.transpose();
  }
  return X;
}

// What a solve reports back.
struct SolveReport {
  int iterations = 0;
  double initial_cost = 0.0, final_cost = 0.0;
  std::string termination;
  int num_residuals = 0;
  Eigen::MatrixXd covariance;   // kNumParams square, unscaled (J^T J)^-1; empty if not available
  std::string covariance_failure;
  int num_windows = 0;
};

// Bounds and the set of parameters the solve varies.
struct SolveSetup {
  ParamVector initial{}, lower{}, upper{};
  std::vector<int> vary;        // indices of the identified parameters
  std::vector<std::pair<int, double>> priors;  // (index, std) on varied parameters
  double prior_scale = 1.0;     // residual standard deviation the priors are expressed in
  const std::atomic<bool>* interrupt = nullptr;  // stops the solver when set
};

// Ceres plumbing both methods use.
class ProgressCallback : public ceres::IterationCallback {
 public:
  ProgressCallback(const std::function<void(int, double)>& f, const std::atomic<bool>* interrupt);
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override;

 private:
  const std::function<void(int, double)>& f_;
  const std::atomic<bool>* interrupt_;
};
ceres::LossFunction* MakeLoss(Loss loss, double scale);  // null for kNone
// The parameter block p: fixed coordinates (a SubsetManifold), bounds, priors.
void AddParameterBlock(const SolveSetup& setup, double* p, ceres::Problem* problem);
int NumThreads(const IdentifyOptions& opt);
// Levenberg-Marquardt with the options' budget; fills the report's counts and costs.
void Solve(const IdentifyOptions& opt, ceres::LinearSolverType solver, const std::function<void(int, double)>& progress,
           const std::atomic<bool>* interrupt, ceres::Problem* problem, SolveReport* report);
// The unscaled covariance of p into report (or the reason it failed).
bool ComputeCovariance(double* p, ceres::Problem* problem, bool sparse, int threads, SolveReport* report);

// Output error by multiple shooting; p starts at setup.initial and ends at the solution.
void FitOutputError(const RobotParams<double>& robot, const Recording& rec, const IdentifyOptions& opt,
                    const SolveSetup& setup, ParamVector* p, SolveReport* report,
                    const std::function<void(int, double)>& progress);

}  // namespace fassmc::identification::internal
