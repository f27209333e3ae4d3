#include "identification/excitation.h"

#include <cmath>
#include <limits>
#include <random>
#include <sstream>
#include <stdexcept>

#include "common/stopwatch.h"
#include "models/registry.h"
#include "optim/nlopt_minimize.h"

namespace fassmc::identification {

void ExcitationOptions::Validate(int num_task) const {
  ExcitationOptions copy = *this;
  CheckFields(&copy, FieldContext{0, num_task});
  if (!(ramp_time < duration)) {
    std::ostringstream os;
    os << "expected more than the ramp time of " << ramp_time << " s, got " << duration;
    throw FieldError("duration", os.str());
  }
}

namespace {

// Decision vector: (a_jk, b_jk) for coordinate j, harmonic k, as
// z[2 (k nx + j)] = a, z[2 (k nx + j) + 1] = b.
TrajectoryOptions MakeTrajectory(const std::vector<double>& z, const std::vector<double>& home,
                                 const ExcitationOptions& opt) {
  const int nx = static_cast<int>(home.size());
  TrajectoryOptions t;
  t.type = TrajectoryType::kSines;
  t.num_task = nx;
  t.center = home;
  t.ramp_time = opt.ramp_time;
  for (int k = 0; k < opt.harmonics; ++k) {
    SineComponent c;
    c.frequency_hz = (k + 1) * opt.base_frequency_hz;
    for (int j = 0; j < nx; ++j) {
      const double a = z[2 * (k * nx + j)], b = z[2 * (k * nx + j) + 1];
      // a sin(w t) + b cos(w t) = A sin(w t + phase)
      c.amplitude.push_back(std::hypot(a, b));
      c.phase_deg.push_back(std::atan2(b, a) * 180.0 / M_PI);
    }
    t.components.push_back(c);
  }
  return t;
}

struct Evaluation {
  bool reachable = true;
  double violation = 0.0;     // sum of squared relative constraint violations
  double condition = std::numeric_limits<double>::infinity();
  double min_inverse = 1.0, min_direct = 1.0, max_speed = 0.0;
  Identifiability id;
};

template <class Tag>
Evaluation Evaluate(const RobotParams<double>& robot, const TrajectoryOptions& traj, const ExcitationOptions& opt,
                    const std::vector<std::string>& free) {
  using Mech = typename Tag::template Of<double>;
  using Model = ActiveJointModel<Mech>;
  constexpr int kN = Mech::kNumActive, kNX = Mech::kNumTask;
  const Model model(robot);
  const int m = std::max(2, static_cast<int>(std::lround(opt.duration * opt.samples_per_second)));
  StateSamples st;
  st.theta.resize(m, kN);
  st.dtheta.resize(m, kN);
  st.ddtheta.resize(m, kN);
  st.X.resize(m, kNX);
  Evaluation ev;
  for (int s = 0; s < m; ++s) {
    const double t = opt.duration * s / (m - 1);
    const TaskReference<double> ref = EvalTrajectory(traj, t);
    const Vec<double, kNX> X = ref.X.head(kNX), dX = ref.dX.head(kNX), ddX = ref.ddX.head(kNX);
    Vec<double, kN> th, dth, ddth;
    if (!model.InverseKinematics(X, dX, ddX, &th, &dth, &ddth)) {
      ev.reachable = false;
      ev.violation += 1.0;
      continue;
    }
    typename Model::Pose q;
    model.CalcPose(th, X, &q);
    const auto sing = model.CalcSingularity(q);
    ev.min_inverse = std::min(ev.min_inverse, sing.inverse);
    ev.min_direct = std::min(ev.min_direct, sing.direct);
    auto short_of = [](double v, double lim) { return lim > 0 && v < lim ? (lim - v) / lim : 0.0; };
    const double a = short_of(sing.inverse, opt.min_inverse), b = short_of(sing.direct, opt.min_direct);
    const double speed = dth.cwiseAbs().maxCoeff();
    ev.max_speed = std::max(ev.max_speed, speed);
    const double c = speed > opt.max_joint_speed ? (speed - opt.max_joint_speed) / opt.max_joint_speed : 0.0;
    ev.violation += a * a + b * b + c * c;
    st.theta.row(s) = th.transpose();
    st.dtheta.row(s) = dth.transpose();
    st.ddtheta.row(s) = ddth.transpose();
    st.X.row(s) = X.transpose();
  }
  if (!ev.reachable) return ev;
  ev.id = AnalyzeIdentifiability(CalcTorqueJacobian(robot, st), free, {}, 1e-6, opt.parameter_names());
  ev.condition = ev.id.condition;
  return ev;
}

}  // namespace

const char* ExcitationStopName(StopReason r) {
  switch (r) {
    case StopReason::kMaxEval: return "evaluation budget reached";
    case StopReason::kMaxTime: return "time limit reached";
    case StopReason::kRoundoff: return "stopped by round-off";
    case StopReason::kInterrupted: return "interrupted";
    case StopReason::kConverged:
    case StopReason::kFailed: break;
  }
  return "converged";
}

namespace {

// The bounds on the decision vector (lower = -upper): harmonic k may reach
// max_amplitude / k in each of sin and cos.
std::vector<double> UpperBounds(const ExcitationOptions& opt, int nx) {
  std::vector<double> amp = opt.max_amplitude;
  if (amp.empty()) {
    amp.assign(nx, 0.08);
    if (nx > 2) amp[2] = 0.25;
  }
  std::vector<double> hi(2 * opt.harmonics * nx);
  for (int k = 0; k < opt.harmonics; ++k) {
    for (int j = 0; j < nx; ++j) {
      for (int c = 0; c < 2; ++c) hi[2 * (k * nx + j) + c] = amp[j] / (k + 1) / std::sqrt(2.0);
    }
  }
  return hi;
}

// A feasible random start: amplitudes shrunk until every constraint holds;
// *condition is its condition number. Throws std::invalid_argument when 30
// shrinks do not get there.
template <class Tag>
std::vector<double> FeasibleStart(const RobotParams<double>& robot, const std::vector<double>& home,
                                  const std::vector<double>& hi, const ExcitationOptions& opt,
                                  const std::vector<std::string>& free, double* condition) {
  std::mt19937_64 rng(opt.seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int dim = static_cast<int>(hi.size());
  std::vector<double> z(dim);
  for (int i = 0; i < dim; ++i) z[i] = 0.5 * hi[i] * u(rng);
  for (int attempt = 0;; ++attempt) {
    const Evaluation ev = Evaluate<Tag>(robot, MakeTrajectory(z, home, opt), opt, free);
    if (ev.reachable && ev.violation == 0.0) {
      *condition = ev.condition;
      return z;
    }
    if (attempt == 30) {
      throw std::invalid_argument("no excitation within the limits: even small motions about the home pose "
                                  "violate min_inverse, min_direct or max_joint_speed");
    }
    for (double& v : z) v *= 0.7;
  }
}

// Subplex from the start z on the log condition, plus a penalty that pushes
// back into the feasible set (unreachable samples cost most). The best design
// that keeps every limit is the result, whatever point the search stops at
// (the penalty lets it graze a limit); the search's best point if none did.
template <class Tag>
std::vector<double> SearchDesign(const RobotParams<double>& robot, const std::vector<double>& home,
                                 const std::vector<double>& hi, const std::vector<double>& z,
                                 const ExcitationOptions& opt, const std::vector<std::string>& free,
                                 const std::function<void(int, double)>& progress,
                                 const std::atomic<bool>* interrupt, ExcitationResult* res) {
  int evaluations = 0;
  std::vector<double> best_feasible;
  double best_feasible_value = std::numeric_limits<double>::infinity();
  double best = std::numeric_limits<double>::infinity();
  auto objective = [&](const std::vector<double>& x, std::vector<double>*) {
    const Evaluation ev = Evaluate<Tag>(robot, MakeTrajectory(x, home, opt), opt, free);
    ++evaluations;
    double value = 1e3 + 1e2 * ev.violation;
    if (ev.reachable) {
      value = std::log10(ev.condition) + 1e2 * ev.violation;
      if (ev.violation == 0.0 && value < best_feasible_value) {
        best_feasible_value = value;
        best_feasible = x;
      }
    }
    // The progress every 50 evaluations.
    if (value < best) best = value;
    if (progress && evaluations % 50 == 0) progress(evaluations, std::pow(10.0, best));
    return value;
  };
  MinimizeOptions search;
  search.algorithm = "LN_SBPLX";
  search.maxeval = opt.max_evaluations;
  search.maxtime = opt.seconds_limit;
  search.xtol_rel = 1e-4;
  std::vector<double> lo(hi.size());
  for (size_t i = 0; i < hi.size(); ++i) lo[i] = -hi[i];
  const MinimizeResult found = NloptMinimize(objective, z, lo, hi, search, interrupt);
  if (found.error) std::rethrow_exception(found.error);
  if (found.stop_reason == StopReason::kFailed) throw std::runtime_error(found.message);
  res->stop_reason = found.stop_reason;
  res->evaluations = evaluations;
  return best_feasible.empty() ? found.x_best : best_feasible;
}

}  // namespace

ExcitationResult DesignExcitation(const RobotParams<double>& robot, const ExcitationOptions& opt,
                                  const std::function<void(int, double)>& progress,
                                  const std::atomic<bool>* interrupt) {
  const Stopwatch watch;
  ExcitationResult res;
  DispatchRobot(robot, [&](auto tag) {
    using Tag = decltype(tag);
    using Mech = typename Tag::template Of<double>;
    constexpr int kNX = Mech::kNumTask;
    // The options naming the robot's own parameters, once for every evaluation.
    ExcitationOptions named = opt;
    named.set_parameter_names(DynamicParamNames(robot));
    named.Validate(kNX);
    const Vec<double, kNX> home_v = ActiveJointModel<Mech>(robot).HomePose();
    const std::vector<double> home(home_v.data(), home_v.data() + kNX);
    const std::vector<std::string> free = opt.free.empty() ? named.parameter_names() : opt.free;

    // A feasible start, the search, and the design's measures.
    const std::vector<double> hi = UpperBounds(named, kNX);
    const std::vector<double> z0 = FeasibleStart<Tag>(robot, home, hi, named, free, &res.initial_condition);
    const std::vector<double> z = SearchDesign<Tag>(robot, home, hi, z0, named, free, progress, interrupt, &res);
    res.trajectory = MakeTrajectory(z, home, named);
    const Evaluation ev = Evaluate<Tag>(robot, res.trajectory, named, free);
    if (!ev.reachable || ev.violation > 0) {
      throw std::runtime_error("excitation search ended outside the limits (violation " + std::to_string(ev.violation) + ")");
    }
    res.condition = ev.condition;
    res.identifiability = ev.id;
    res.min_inverse = ev.min_inverse;
    res.min_direct = ev.min_direct;
    res.max_joint_speed = ev.max_speed;
  });
  res.seconds = watch.Seconds();
  return res;
}

}  // namespace fassmc::identification
