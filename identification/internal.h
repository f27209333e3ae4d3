// Pieces the identification methods share (not a public interface).
#pragma once

#include <array>
#include <atomic>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <ceres/ceres.h>

#include "identification/identify.h"
#include "models/active_joint_model.h"
#include "models/robot_params.h"

namespace fassmc::identification::internal {

// The dynamic parameters of a robot, in the order of DynamicParamNames(robot):
// the ten of a hand-written mechanism, or the ten of each body with mass of
// a URDF robot and its friction (docs/urdf.md#inertial-parameters).
using ParamVector = std::vector<double>;
constexpr int kNumMechanismParams = 10;  // DynamicParamNames(): a hand-written mechanism's

// Which of a link's ten parameters a URDF robot's parameter `name`
// ("<link>.<suffix>") is: its suffix's index in LinkParamSuffixes() (0 the
// mass, 1-3 the first moment, 4-9 ixx, ixy, ixz, iyy, iyz, izz); -1 for
// another name.
inline int LinkParamKind(const std::string& name) {
  const std::vector<std::string>& suffixes = LinkParamSuffixes();
  for (int k = 0; k < static_cast<int>(suffixes.size()); ++k) {
    const std::string& s = suffixes[k];
    if (name.size() > s.size() + 1 && name.compare(name.size() - s.size(), s.size(), s) == 0 &&
        name[name.size() - s.size() - 1] == '.') {
      return k;
    }
  }
  return -1;
}

// The index of `name` in `names`; for setting up, not for the evaluations.
// Throws std::invalid_argument for an unknown name. Without `names`, those of
// the hand-written mechanisms.
int ParamIndex(const std::vector<std::string>& names, const std::string& name);
int ParamIndex(const std::string& name);

// The fields of RobotParams<T> that DynamicParamNames() names, in its order,
// resolved once: robot.*DynamicParamMembers<T>()[k] is parameter k.
template <typename T>
const std::array<T RobotParams<T>::*, kNumMechanismParams>& DynamicParamMembers() {
  static const std::array<T RobotParams<T>::*, kNumMechanismParams> members{
      &RobotParams<T>::m1,  &RobotParams<T>::r1,  &RobotParams<T>::I1,  &RobotParams<T>::m2,  &RobotParams<T>::r2,
      &RobotParams<T>::I2,  &RobotParams<T>::m_p, &RobotParams<T>::I_p, &RobotParams<T>::b_v, &RobotParams<T>::f_c};
  return members;
}

// The dynamic parameters p (in DynamicParamNames(robot) order) written into
// a robot of any scalar: a hand-written mechanism's fields, or a URDF
// robot's bodies (a new tree in J; in double also `inertials`, so that the
// robot file written has them) and friction.
template <typename J>
void SetDynamicParams(const J* p, RobotParams<J>* robot) {
  if (!robot->tree_values) {
    const auto& members = DynamicParamMembers<J>();
    for (int k = 0; k < kNumMechanismParams; ++k) robot->*members[k] = p[k];
    return;
  }
  auto tree = std::make_shared<ClosedTree<J>>(*robot->tree);
  int k = 0;
  for (int i : InertialBodies(*robot->tree_values)) {
    SpatialInertia<J>& in = tree->tree.bodies[i].inertia;
    in.m = p[k];
    in.h = Vec3<J>(p[k + 1], p[k + 2], p[k + 3]);
    in.I << p[k + 4], p[k + 5], p[k + 6], p[k + 5], p[k + 7], p[k + 8], p[k + 6], p[k + 8], p[k + 9];
    if constexpr (std::is_same_v<J, double>) {
      robot->inertials[tree->tree.bodies[i].name] = {p[k], {p[k + 1], p[k + 2], p[k + 3]},
                                                     {p[k + 4], p[k + 5], p[k + 6], p[k + 7], p[k + 8], p[k + 9]}};
    }
    k += 10;
  }
  robot->b_v = p[k];
  robot->f_c = p[k + 1];
  robot->tree = tree;
  if constexpr (std::is_same_v<J, double>) robot->tree_values = tree;
}
ParamVector GetDynamicParams(const RobotParams<double>& robot);

// The task poses of every sample, by forward kinematics from the previous
// one (the first from the mechanism's home pose). Throws RecordingError
// naming the log's line (lines[k]; empty: sample k is line k + 2) when the
// angles do not close the loops.
template <class Mech>
Eigen::MatrixXd SolvePoses(const ActiveJointModel<Mech>& model, const Eigen::MatrixXd& theta,
                           const std::vector<int>& lines) {
  constexpr int kN = Mech::kNumActive, kNX = Mech::kNumTask;
  Eigen::MatrixXd X(theta.rows(), kNX);
  Vec<double, kNX> x = model.HomePose();
  FkOptions first;
  first.max_change = std::numeric_limits<double>::infinity();
  for (Eigen::Index k = 0; k < theta.rows(); ++k) {
    const Vec<double, kN> th = theta.row(k).transpose();
    const FkStatus st = model.ForwardKinematics(th, &x, k == 0 ? first : FkOptions{});
    if (st != FkStatus::kOk) {
      throw RecordingError("theta", lines.empty() ? static_cast<int>(k) + 2 : lines[k],
                           std::string("the angles do not fit the robot's geometry (forward kinematics: ") +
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
  Termination termination = Termination::kFailure;
  std::string termination_message;
  int num_residuals = 0;
  Eigen::MatrixXd covariance;   // one row and column per parameter, unscaled (J^T J)^-1; empty if not available
  std::string covariance_failure;
  std::vector<double> gains;    // the drive gains, when fitted
  Eigen::MatrixXd gain_covariance;  // theirs, unscaled (column-major); empty if not available
  int num_windows = 0;
};

// Bounds and the set of parameters the solve varies.
struct SolveSetup {
  std::vector<std::string> names;  // the robot's parameters (DynamicParamNames(robot))
  ParamVector initial, lower, upper;
  std::vector<int> vary;        // indices of the identified parameters
  std::vector<std::pair<int, double>> priors;  // (index, std) on varied parameters
  double prior_scale = 1.0;     // residual standard deviation the priors are expressed in
  const std::atomic<bool>* interrupt = nullptr;  // stops the solver when set
};

// solve.cc: Ceres plumbing both methods use.

// The setup at the robot file's values: the bounds (masses >= 1e-6 kg, the
// others >= 0, unless opt.bounds says otherwise), `base` varied, the priors
// of opt.prior_std on varied parameters. Throws std::invalid_argument when a
// value lies outside its bounds.
SolveSetup MakeSolveSetup(const RobotParams<double>& robot, const IdentifyOptions& opt,
                          const std::vector<std::string>& base, const std::atomic<bool>* interrupt);
// Whether q[k] lies on one of its bounds (to 1e-9 relative).
bool AtBound(const SolveSetup& setup, const ParamVector& q, int k);

// Reports every iteration to f and stops the solver once *interrupt is set.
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
// The unscaled covariance of p into report (or the reason it failed), and of
// the drive gains' block when given, from one computation.
bool ComputeCovariance(double* p, ceres::Problem* problem, bool sparse, int threads, SolveReport* report,
                       const double* gains = nullptr, int num_gains = 0);

// equation_error.cc

class FilteredModel;  // torque_model.h

// The equation-error problem on the parameter block p: one residual block
// of the joints' torques per fitted row of `fm`, with the options' loss. A
// ceres::EvaluationCallback evaluates `fm` once per point Ceres visits (with
// the Jacobian when Ceres asks for one) and the blocks read their rows.
class EquationErrorProblem {
 public:
  // g: the drive gains' block (num_joints values, bounded below by 1e-6),
  // or null when they are not fitted.
  EquationErrorProblem(const FilteredModel& fm, const IdentifyOptions& opt, const SolveSetup& setup, double* p,
                       double* g = nullptr);
  ~EquationErrorProblem();
  ceres::Problem* problem() { return problem_.get(); }

  class SharedTorques;  // the callback the residual blocks read

 private:
  std::unique_ptr<SharedTorques> shared_;  // outlives the problem, which only points to it
  std::unique_ptr<ceres::Problem> problem_;
};

// Equation error: Levenberg-Marquardt on EquationErrorProblem from p (and
// drive gains of 1 when opt.drive_gains is set), the covariance at the solution.
void FitEquationError(const FilteredModel& fm, const IdentifyOptions& opt, const SolveSetup& setup, ParamVector* p,
                      SolveReport* report, const std::function<void(int, double)>& progress);

// output_error.cc: output error by multiple shooting; p starts at
// setup.initial and ends at the solution.
void FitOutputError(const RobotParams<double>& robot, const Recording& rec, const IdentifyOptions& opt,
                    const SolveSetup& setup, ParamVector* p, SolveReport* report,
                    const std::function<void(int, double)>& progress);

// identifiability.cc

// The parameters of opt.free (all of `names` if empty) in the order of `names`.
// Throws std::invalid_argument if there are none.
std::vector<std::string> FreeParameters(const IdentifyOptions& opt, const std::vector<std::string>& names);

// Which free parameters are identified, as the fit goes.
struct Selection {
  std::vector<std::string> free;      // FreeParameters
  Identifiability analysis;           // at the initial guess, in the current order
  std::vector<std::string> demoted;   // held at their priors to stay within their bounds, as found
};

// Re-analyses `dtau` (d tau_model / d p at the initial guess) with `blocked`
// moved to the end of the priority order, after those demoted before. If the
// base changes, adopts it: demotes `blocked`, varies the new base in `setup`
// (keeping only their priors) and adds a warning. Returns whether it did.
bool Reselect(const Eigen::MatrixXd& dtau, const IdentifyOptions& opt, const std::vector<std::string>& blocked,
              Selection* sel, SolveSetup* setup, std::vector<std::string>* warnings);

// Before the fit: one Gauss-Newton step on the residual r0 (Jacobian J0 =
// d r / d p = -dtau) from the initial guess; the base parameters it takes
// out of their bounds are demoted by Reselect, for up to three rounds while
// some free parameter is dependent.
void ReselectByStep(const Eigen::MatrixXd& J0, const Eigen::VectorXd& r0, const IdentifyOptions& opt, Selection* sel,
                    SolveSetup* setup, std::vector<std::string>* warnings);

// The names of the varied parameters at one of their bounds (AtBound).
std::vector<std::string> VariedAtBounds(const SolveSetup& setup, const ParamVector& p);

// How a dependent parameter d reaches the torques through the base ones, to
// first order: J_d = sum_b c_b J_b (least squares on the unscaled columns),
// with the terms whose |c_b| exceeds 1e-6 |J_d| / |J_b|.
struct Combination {
  int dependent = 0;                          // index in the robot's parameters
  bool reaches = true;                        // false: J_d is zero
  std::vector<std::pair<int, double>> terms;  // (position in `base`, c_b), in base order
};
std::vector<Combination> CalcCombinations(const Eigen::MatrixXd& dtau, const std::vector<int>& base,
                                          const std::vector<int>& dependent, const std::vector<bool>& rounding);

// Which columns of a torque Jacobian (columns `names`) are rounding rather
// than data: a link's parameter (LinkParamKind) whose column is below 1e-10
// times the largest column of the same unit (the masses, the first moments
// or the inertias of all links) reaches the torques only through terms the
// robot's structure cancels, the cancellation left to rounding; it counts as
// a zero column (docs/urdf.md#inertial-parameters). Other parameters never.
std::vector<bool> RoundingColumns(const Eigen::MatrixXd& jacobian, const std::vector<std::string>& names);

// report.cc

// The measured against the model's torques: RMS error, RMS torque, R^2 per joint.
TorqueFit CompareTorques(const Eigen::MatrixXd& measured, const Eigen::MatrixXd& model, const PreparedData& prepared);

// Every dynamic parameter's result at the solution p: fixed, not
// identifiable (held at its prior), identified or at its bound, the standard
// error sqrt(sigma^2 C_kk) with sigma^2 = 2 cost / (residuals - varied).
// Warns of a failed covariance, parameters at bounds, poorly determined ones.
std::vector<ParameterResult> ParameterResults(const Selection& sel, const SolveSetup& setup, const ParamVector& p,
                                              const SolveReport& report, std::vector<std::string>* warnings);

// The base parameters at p: each varied parameter with the dependent ones it
// carries (CalcCombinations on dtau, d tau_model / d p at p), and a warning
// per dependent parameter naming those it reaches the torques through.
std::vector<BaseParameter> BaseParameters(const Eigen::MatrixXd& dtau, const Selection& sel, const SolveSetup& setup,
                                          const ParamVector& p, const std::vector<ParameterResult>& params,
                                          std::vector<std::string>* warnings);

// Warnings on the fit: a rank that changed from the initial guess, a joint
// whose R^2 is below 0.9.
void AddFitWarnings(IdentifyResult* res);

}  // namespace fassmc::identification::internal
