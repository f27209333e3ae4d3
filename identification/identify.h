// Identification of a robot's dynamic parameters (m1, r1, I1, m2, r2, I2,
// m_p, I_p, b_v, f_c; docs/model.md#identifiable-parameters) from a recorded trajectory, with Ceres:
//
// - equation error: least squares on the torque residual
//   tau_measured - tau_model(theta, theta', theta''; p), the model being the
//   same scalar-templated inverse dynamics the simulator uses, differentiated
//   by Jets;
// - output error by multiple shooting: the plant is simulated (fixed-step
//   RK4) over short windows from free initial states under the logged
//   torques and fitted to the measured angles and velocities, with the
//   windows joined by soft continuity residuals.
//
// Before fitting, the identifiability of the free parameters is analysed
// from the Jacobian of the torques with respect to them (columns scaled to
// unit norm): its rank, condition and singular values. The free parameters
// are taken in a priority order and a parameter is identified only if its
// column is independent of those already taken; the others are held at their
// prior (the robot file's value) and reported as not identifiable, with the
// combination through which they reach the torques. Standard errors come from
// ceres::Covariance, scaled by the residual variance.
#pragma once

#include <atomic>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Dense>

#include "common/parallel.h"
#include "identification/filter.h"
#include "identification/recording.h"
#include "models/robot_params.h"

namespace fassmc::identification {

enum class Method { kEquationError, kOutputError };
enum class Loss { kNone, kHuber, kCauchy, kSoftL1 };

}  // namespace fassmc::identification

namespace fassmc {
template <>
struct EnumTable<identification::Method> {
  static constexpr const char* kNoun = "method";
  static constexpr std::array<std::pair<identification::Method, const char*>, 2> kEntries{
      {{identification::Method::kEquationError, "equation_error"}, {identification::Method::kOutputError, "output_error"}}};
};
template <>
struct EnumTable<identification::Loss> {
  static constexpr const char* kNoun = "loss";
  static constexpr std::array<std::pair<identification::Loss, const char*>, 4> kEntries{
      {{identification::Loss::kNone, "none"},
       {identification::Loss::kHuber, "huber"},
       {identification::Loss::kCauchy, "cauchy"},
       {identification::Loss::kSoftL1, "soft_l1"}}};
};
}  // namespace fassmc

namespace fassmc::identification {

inline const char* MethodName(Method m) { return EnumName(m); }
inline const char* LossName(Loss l) { return EnumName(l); }

// Drive gains by the known-payload method: the log's torques (currents
// times torque constants that are not trusted) are multiplied by one fitted
// gain per joint, and a second log of the same robot carrying `payload_mass`
// more at the platform fixes the scale the gains share with the masses,
// inertias and friction.
struct DriveGainOptions {
  std::string payload_log;     // the second log (the identify config's directory is the base of a relative path)
  double payload_mass = 0.0;   // [kg], added at P in the payload log

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(payload_log, "the log with the known payload at the platform (same columns and units)")
                 .Required());
    a->Visit(FASSMC_FIELD(payload_mass, "the payload's mass [kg]").Positive("mass [kg]").Required());
  }
};

// The dynamic parameters an options file's fields may name: the robot's
// (DynamicParamNames(robot)), the hand-written mechanisms' until set. Not a
// field of the file: what reads the robot sets it.
class ParameterNamesOf {
 public:
  const std::vector<std::string>& parameter_names() const { return names_.empty() ? DynamicParamNames() : names_; }
  void set_parameter_names(std::vector<std::string> names) { names_ = std::move(names); }

 private:
  std::vector<std::string> names_;
};

struct IdentifyOptions : ParameterNamesOf {
  Method method = Method::kEquationError;
  // The parameters to fit (names of DynamicParamNames()); the others keep the
  // robot file's values. Empty: all of them.
  std::vector<std::string> free;
  // Bounds replacing the defaults (masses >= 1e-6 kg, every other parameter >= 0).
  std::map<std::string, std::pair<double, double>> bounds;
  // Gaussian priors around the robot file's value: the standard deviation
  // per parameter. A prior adds the residual (p - p0) / std, in units of the
  // fit's residual standard deviation.
  std::map<std::string, double> prior_std;
  // Which parameter absorbs a combination the data determine only as a whole:
  // the first in this order whose column is independent. Empty: the default
  // (inertias first, then masses of the platform, friction, CoM distances, link masses).
  std::vector<std::string> priority;
  Loss loss = Loss::kNone;     // robust loss on each sample's residual
  double loss_scale = 0.05;    // where the robust loss bends [N m] (equation error) or [1] (output error)
  double rank_tolerance = 1e-6;  // singular values below this times the largest count as zero
  int max_iterations = 100;
  int threads = 0;             // 0: all cores
  PreprocessOptions preprocess;
  // How the log's CSV maps onto the model; empty: the simulator's columns
  // t, theta1..n, dtheta1..n, tau1..n (ddtheta1..n optional) in SI units.
  std::optional<LogFormat> log;
  // Fit one gain per joint on the log's torques, with a payload log.
  std::optional<DriveGainOptions> drive_gains;
  // Output error.
  double window_s = 0.1;       // length of a shooting window [s]
  double theta_std = 1e-4;     // residual scale of the angles [rad]
  double dtheta_std = 1e-3;    // residual scale of the velocities [rad/s]
  double continuity_weight = 1.0;  // weight of the window-joining residuals

  void Validate() const;       // throws FieldError

  template <class Archive>
  void Serialize(Archive* a) {
    const auto& names = parameter_names();
    a->Visit(FASSMC_FIELD(method, "equation_error (filtered torque residual) or output_error (multiple shooting)"));
    a->Visit(FASSMC_FIELD(free, "the parameters to fit; the others keep the robot file's values; empty: all")
                 .OneOf(names, "parameter"));
    a->Visit(FASSMC_FIELD(bounds, "[lower, upper] per parameter, replacing the defaults (masses >= 1e-6 kg, others >= 0)")
                 .OneOf(names, "parameter"));
    a->Visit(FASSMC_FIELD(prior_std, "Gaussian prior around the robot file's value: its standard deviation per parameter")
                 .OneOf(names, "parameter").Positive("standard deviation"));
    a->Visit(FASSMC_FIELD(priority, "which parameter carries a combination the data determine only as a whole")
                 .OneOf(names, "parameter"));
    a->Visit(FASSMC_FIELD(loss, "robust loss on each sample's residual"));
    a->Visit(FASSMC_FIELD(loss_scale, "where the robust loss bends [N m] or [1]").Positive("number"));
    a->Visit(FASSMC_FIELD(rank_tolerance, "singular values below this times the largest count as zero")
                 .Within(0, 1, true, true, "a number in (0, 1)"));
    a->Visit(FASSMC_FIELD(max_iterations, "solver iterations").Within(1, 1e9, false, false, "at least 1"));
    a->Visit(FASSMC_FIELD(threads, "0: all cores").Within(0, kMaxThreads, false, false,
                                                          "a number of threads from 0 (all cores) to 256"));
    a->Visit(MakeField("filter", &preprocess, "preprocessing: filters, decimation, torque timing, gaps"));
    a->Visit(FASSMC_FIELD(log, "how the log's columns map onto the model (time, theta, dtheta, tau: columns, scale, "
                               "offset; resolution); absent: t, theta1..n, dtheta1..n, tau1..n in SI units"));
    a->Visit(FASSMC_FIELD(drive_gains, "fit a gain per joint on the log's torques, its scale fixed by a second log "
                                       "with a known payload (equation_error)"));
    a->Group("output_error", "multiple shooting", [&](auto* g) {
      g->Visit(FASSMC_FIELD(window_s, "length of a shooting window [s]").Positive("window length [s]"));
      g->Visit(FASSMC_FIELD(theta_std, "residual scale of the angles [rad]").Positive("scale [rad]"));
      g->Visit(FASSMC_FIELD(dtheta_std, "residual scale of the velocities [rad/s]").Positive("scale [rad/s]"));
      g->Visit(FASSMC_FIELD(continuity_weight, "weight of the window-joining residuals").NonNegative("weight"));
    });
  }
};

enum class ParamStatus { kIdentified, kNotIdentifiable, kFixed, kAtBound };
// How the solver ended.
enum class Termination { kConverged, kNoConvergence, kFailure, kInterrupted };

}  // namespace fassmc::identification

template <>
struct fassmc::EnumTable<fassmc::identification::Termination> {
  using E = fassmc::identification::Termination;
  static constexpr const char* kNoun = "termination";
  static constexpr std::array<std::pair<E, const char*>, 4> kEntries{
      {{E::kConverged, "converged"}, {E::kNoConvergence, "iteration limit"}, {E::kFailure, "failed"},
       {E::kInterrupted, "interrupted"}}};
};

template <>
struct fassmc::EnumTable<fassmc::identification::ParamStatus> {
  using S = fassmc::identification::ParamStatus;
  static constexpr const char* kNoun = "status";
  static constexpr std::array<std::pair<S, const char*>, 4> kEntries{
      {{S::kIdentified, "identified"}, {S::kNotIdentifiable, "not identifiable"}, {S::kFixed, "fixed"},
       {S::kAtBound, "at bound"}}};
};

namespace fassmc::identification {

inline const char* ParamStatusName(ParamStatus s) { return EnumName(s); }

struct ParameterResult {
  std::string name;
  double initial = 0.0;        // the robot file's value (the prior)
  double value = 0.0;
  double std_error = -1.0;     // standard error; negative where not defined
  ParamStatus status = ParamStatus::kFixed;
  std::string note;
};

// A quantity the data determine: an identified parameter together with what
// the not-identifiable ones add to it, to first order at the solution:
// value = sum_j coefficient_j * p_j.
struct BaseParameter {
  std::string name;            // the identified parameter that carries it
  std::vector<std::pair<std::string, double>> terms;  // (parameter, coefficient), its own first (1)
  double value = 0.0;
  double std_error = -1.0;
  std::string Formula() const; // e.g. "I1 + 0.04 m1 + 0.4 r1 + 0.16 m2"
};

// Identifiability of the free parameters at one point.
struct Identifiability {
  std::vector<std::string> free;       // the free parameters, in the order of DynamicParamNames
  std::vector<double> singular_values; // of the column-scaled Jacobian, descending, largest = 1
  int rank = 0;
  double condition = 0.0;              // of the identified (base) columns
  std::vector<std::string> base;       // identified parameters, in priority order
  std::vector<std::string> dependent;  // free but not identifiable
};

// How well a model's torques match a log.
struct TorqueFit {
  std::vector<double> rms_error;   // per joint [N m]
  std::vector<double> rms_torque;  // RMS of the measured torque per joint [N m]
  std::vector<double> r_squared;   // 1 - SSE / SST per joint
  int num_samples = 0;
  // The compared series: time, measured and model torques (rows x joints), as fitted.
  std::vector<double> t;
  Eigen::MatrixXd measured, model;
};

struct IdentifyResult {
  Method method = Method::kEquationError;
  RobotParams<double> robot;        // the robot with the identified values
  std::vector<ParameterResult> params;  // every dynamic parameter
  std::vector<BaseParameter> base;
  Identifiability before, after;    // at the initial guess and at the solution
  TorqueFit fit;                    // on the prepared identification data
  std::vector<std::string> warnings;
  std::string preprocessing;        // filter and derivative, as done
  std::vector<LogSegment> segments; // the log's stretches between gaps, as prepared
  std::vector<TimeGap> gaps;        // steps above 1.5 nominal ones
  double nominal_step = 0.0;        // the log's median step [s]
  Termination termination = Termination::kFailure;
  std::string termination_message;  // the solver's own words
  int iterations = 0;
  double initial_cost = 0.0, final_cost = 0.0;
  double seconds = 0.0;
  int num_samples = 0;              // samples fitted
  int num_windows = 0;              // output error
  bool interrupted = false;         // stopped early by *interrupt: the best point so far
  // Drive gains (opt.drive_gains): per joint, the factor on the log's
  // torques, its standard error (negative where not defined), and what fixes
  // their scale, in words.
  std::vector<double> gains, gain_std_errors;
  std::string gain_scale;
  int payload_samples = 0;          // fitted rows of the payload log
};

// Identifies `robot`'s dynamic parameters from `rec`; `robot` gives the
// geometry (known) and the initial guess and priors. Throws
// std::invalid_argument on bad input: a log for another number of joints,
// angles that the robot's loops cannot close, bad options.
// `progress`, if given, is called after every solver iteration with (iteration, cost);
// once *interrupt is set the solver stops and the result holds the point reached.
// With opt.drive_gains, `payload` is the log carrying the known payload.
IdentifyResult Identify(const RobotParams<double>& robot, const Recording& rec, const IdentifyOptions& opt,
                        const std::function<void(int, double)>& progress = {},
                        const std::atomic<bool>* interrupt = nullptr, const Recording* payload = nullptr);

// The torques of `robot` on `rec`, prepared as for identification, against
// the measured (prepared) torques.
// `threads`: at most this many (<= 0: every core).
// `gains`: drive gains on the log's torques (null: none).
TorqueFit PredictTorques(const RobotParams<double>& robot, const Recording& rec, const PreprocessOptions& opt,
                         int threads = 0, const std::vector<double>* gains = nullptr);

// Samples of the state along a trajectory, for the torque Jacobian.
struct StateSamples {
  Eigen::MatrixXd theta, X, dtheta, ddtheta;  // rows are samples
};

// d tau / d p for every sample (rows sample-major: sample s, joint i at
// s * n + i) and every parameter of DynamicParamNames(robot) (columns), by Jets
// through the inverse dynamics; the poses X must close the loops.
Eigen::MatrixXd CalcTorqueJacobian(const RobotParams<double>& robot, const StateSamples& states);

// The identifiability analysis of a torque Jacobian (CalcTorqueJacobian)
// for the parameters `free`, in `priority` order (empty: default).
// The jacobian's columns are the parameters `names` (the hand-written
// mechanisms' by default).
Identifiability AnalyzeIdentifiability(const Eigen::MatrixXd& jacobian, const std::vector<std::string>& free,
                                       const std::vector<std::string>& priority, double rank_tolerance,
                                       const std::vector<std::string>& names = DynamicParamNames());

// The default priority order of the parameters `names` (docs/identification.md,
// docs/urdf.md#inertial-parameters).
std::vector<std::string> DefaultPriority(const std::vector<std::string>& names = DynamicParamNames());

}  // namespace fassmc::identification
