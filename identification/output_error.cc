// The output-error method by multiple shooting: the log is cut into windows;
// each window's initial state (theta, theta') is a parameter block, and the
// plant, integrated by the simulator's fixed-step RK4 under the logged
// zero-order-hold torques, must reproduce the measured angles (and the
// velocities, when the log has them) inside the window and arrive at the
// next window's initial state. Windows never cross a gap of the log's
// stamps; irregular stamps are resampled first (RegularSegments).
#include <ceres/ceres.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <thread>

#include "identification/internal.h"
#include "models/registry.h"
#include "sim/simulator.h"

namespace fassmc::identification::internal {

using MechanismParams = std::array<double, kNumMechanismParams>;
namespace {

template <class Tag>
struct WindowResidual {
  using Mech = typename Tag::template Of<double>;
  static constexpr int kN = Mech::kNumActive, kNX = Mech::kNumTask;
  using State = std::array<double, 2 * kN>;  // a window's initial (theta, theta')
  const RobotParams<double>* robot;
  const Recording* rec;
  int begin, end;            // integrates from sample `begin` to sample `end`
  Vec<double, kNX> X0;       // the pose at `begin`, a warm start for forward kinematics
  double w_theta, w_dtheta;  // 1 / residual scales
  double w_next;             // weight of the continuity residual (0: last window)
  bool angles_only;          // a positions-only log: no velocity residuals inside the window

  // Inside the window m per sample (the angles, and the velocities when
  // measured), then the continuity with the next window's state, 2 kN.
  static int NumResiduals(int begin, int end, bool angles_only) {
    return (end - begin - 1) * (angles_only ? kN : 2 * kN) + 2 * kN;
  }

  template <typename J>
  bool operator()(const J* p, const J* x0, const J* x_next, J* r) const {
    using M = typename Tag::template Of<J>;
    RobotParams<J> P = robot->template Cast<J>();
    SetDynamicParams(p, &P);
    const ActiveJointModel<M> model(P);
    Vec<J, kN> th, dth, tau;
    for (int i = 0; i < kN; ++i) {
      th[i] = x0[i];
      dth[i] = x0[kN + i];
    }
    Vec<J, kNX> X = X0.template cast<J>();
    typename ActiveJointModel<M>::Pose pose;
    FkOptions fk;
    fk.max_change = 1.0;
    if (model.ForwardKinematics(th, &X, fk, &pose) != FkStatus::kOk) return false;
    const DisturbanceOptions none;
    const double h = rec->period();
    for (int k = begin; k < end; ++k) {
      for (int i = 0; i < kN; ++i) tau[i] = J(rec->tau(k, i));
      if (!Rk4Step(model, none, J(rec->t[k]), J(h), tau, &th, &dth, &pose)) return false;
      J* out = r + (k - begin) * (angles_only ? kN : 2 * kN);
      if (k + 1 < end) {
        for (int i = 0; i < kN; ++i) {
          out[i] = (th[i] - J(rec->theta(k + 1, i))) * J(w_theta);
          if (!angles_only) out[kN + i] = (dth[i] - J(rec->dtheta(k + 1, i))) * J(w_dtheta);
        }
      } else {
        // Continuity with the next window's initial state.
        for (int i = 0; i < kN; ++i) {
          out[i] = (th[i] - x_next[i]) * J(w_theta * w_next);
          out[kN + i] = (dth[i] - x_next[kN + i]) * J(w_dtheta * w_next);
        }
      }
    }
    return true;
  }
};

// The shooting windows [b, e] of a segment of n > w samples: w samples
// each from the first; a remainder shorter than w / 2 is absorbed by the
// last window, a longer one is a window of its own.
std::vector<std::pair<int, int>> ShootingWindows(int n, int w) {
  std::vector<std::pair<int, int>> windows;
  for (int b = 0; b + w <= n - 1; b += w) windows.push_back({b, b + w});
  if (windows.back().second < n - 1) {
    if (n - 1 - windows.back().second < w / 2) windows.back().second = n - 1;
    else windows.push_back({windows.back().second, n - 1});
  }
  return windows;
}

// The initial states (theta, theta') of the windows' starts and of the
// segment's end, from the measurements there; without measured velocities
// theta'_s = (theta_{s+1} - theta_{s-1}) / (t_{s+1} - t_{s-1}), one-sided
// at the segment's ends.
template <class Tag>
void InitialStates(const Recording& rec, const std::vector<std::pair<int, int>>& windows, bool angles_only,
                   std::vector<typename WindowResidual<Tag>::State>* x0) {
  constexpr int kN = WindowResidual<Tag>::kN;
  const int n = rec.num_samples();
  auto velocity = [&](int s, int i) {
    if (!angles_only) return rec.dtheta(s, i);
    const int a = std::max(0, s - 1), c = std::min(n - 1, s + 1);
    return (rec.theta(c, i) - rec.theta(a, i)) / (rec.t[c] - rec.t[a]);
  };
  x0->resize(windows.size() + 1);
  for (size_t k = 0; k <= windows.size(); ++k) {
    const int s = k < windows.size() ? windows[k].first : windows.back().second;
    for (int i = 0; i < kN; ++i) {
      (*x0)[k][i] = rec.theta(s, i);
      (*x0)[k][kN + i] = velocity(s, i);
    }
  }
}

// One segment of the log with windows of w samples (ShootingWindows): their
// initial states into *x0 (InitialStates), then per window a residual block
// on p, its initial state and the next one (WindowResidual: the window's RK4
// run against the log, and the continuity with the next state, weighted
// sqrt(continuity_weight), 0 for the last window). The state after the last
// window only closes its residual and is held constant. Returns the number
// of windows.
template <class Tag>
int AddSegment(const RobotParams<double>& robot, const ActiveJointModel<typename Tag::template Of<double>>& model,
               const Recording& rec, int w, const IdentifyOptions& opt, bool angles_only, MechanismParams* p,
               std::vector<typename WindowResidual<Tag>::State>* x0, ceres::Problem* problem) {
  using Functor = WindowResidual<Tag>;
  constexpr int kS = 2 * Functor::kN;
  const Eigen::MatrixXd X = SolvePoses(model, rec.theta, rec.lines);
  const std::vector<std::pair<int, int>> windows = ShootingWindows(rec.num_samples(), w);
  InitialStates<Tag>(rec, windows, angles_only, x0);
  for (size_t k = 0; k < windows.size(); ++k) {
    const auto [b, e] = windows[k];
    const bool last = k + 1 == windows.size();
    auto* f = new Functor{&robot, &rec, b, e, X.row(b).transpose(), 1.0 / opt.theta_std, 1.0 / opt.dtheta_std,
                          last ? 0.0 : std::sqrt(opt.continuity_weight), angles_only};
    auto* cost = new ceres::AutoDiffCostFunction<Functor, ceres::DYNAMIC, kNumMechanismParams, kS, kS>(
        f, Functor::NumResiduals(b, e, angles_only));
    ceres::LossFunction* loss = MakeLoss(opt.loss, opt.loss_scale);
    problem->AddResidualBlock(cost, loss, p->data(), (*x0)[k].data(), (*x0)[k + 1].data());
  }
  problem->SetParameterBlockConstant(x0->back().data());
  return static_cast<int>(windows.size());
}

// The driver: the log's regular segments, their windows' residual blocks
// (AddSegment), the solve, and the covariance of p.
template <class Tag>
void Fit(const RobotParams<double>& robot, const Recording& log, const IdentifyOptions& opt, const SolveSetup& setup,
         MechanismParams* p, SolveReport* report, const std::function<void(int, double)>& progress) {
  using Mech = typename Tag::template Of<double>;
  // Identify() has checked the joint count and the filter's length (MakeData).
  // The log's stretches between gaps, each on a constant step (a logger's
  // jittered stamps resampled); windows never cross a gap.
  const std::vector<RegularSegment> segments = RegularSegments(log, opt.preprocess.gap_factor, nullptr);
  const bool angles_only = !log.has_velocity();
  const ActiveJointModel<Mech> model(robot);

  ceres::Problem::Options popt;
  popt.loss_function_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(popt);
  AddParameterBlock(setup, p->data(), &problem);
  // Per segment its windows [b, e] (the last absorbs a short remainder) and
  // the initial states of their starts and of the segment's end.
  std::vector<std::vector<typename WindowResidual<Tag>::State>> states(segments.size());
  report->num_windows = 0;
  int longest = 0;
  for (size_t g = 0; g < segments.size(); ++g) {
    const Recording& rec = segments[g].rec;
    const int n = rec.num_samples();
    longest = std::max(longest, n);
    const int w = std::max(2, static_cast<int>(std::lround(opt.window_s / rec.period())));
    if (n < w + 1) continue;  // shorter than a window: not fitted
    report->num_windows += AddSegment<Tag>(robot, model, rec, w, opt, angles_only, p, &states[g], &problem);
  }
  if (report->num_windows == 0) {
    const int w = std::max(2, static_cast<int>(std::lround(opt.window_s / log.median_step())));
    throw RecordingError("t", 0, std::string(segments.size() > 1 ? "the log's longest segment has " : "the log has ") +
                                     std::to_string(longest) + " samples, fewer than one shooting window (" +
                                     std::to_string(w + 1) + " samples of window_s)");
  }
  Solve(opt, ceres::SPARSE_NORMAL_CHOLESKY, progress, setup.interrupt, &problem, report);
  ComputeCovariance(p->data(), &problem, /*sparse=*/true, NumThreads(opt), report);
}

}  // namespace

void FitOutputError(const RobotParams<double>& robot, const Recording& rec, const IdentifyOptions& opt,
                    const SolveSetup& setup, ParamVector* p, SolveReport* report,
                    const std::function<void(int, double)>& progress) {
  if (robot.tree_values) {
    // Its Jets would carry every parameter of every body through the
    // simulation (docs/urdf.md#inertial-parameters).
    throw FieldError("method", "output_error takes a hand-written mechanism; identify a URDF robot by equation_error");
  }
  // The block in a fixed-size array of its own, the mechanisms' ten: Ceres
  // orders the blocks of the sparse covariance by address.
  MechanismParams block;
  std::copy(p->begin(), p->end(), block.begin());
  DispatchMechanism(robot.type, [&](auto tag) { Fit<decltype(tag)>(robot, rec, opt, setup, &block, report, progress); });
  p->assign(block.begin(), block.end());
}

}  // namespace fassmc::identification::internal
