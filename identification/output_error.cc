// The output-error method by multiple shooting: the log is cut into windows;
// each window's initial state (theta, theta') is a parameter block, and the
// plant, integrated by the simulator's fixed-step RK4 under the logged
// zero-order-hold torques, must reproduce the measured angles and velocities
// inside the window and arrive at the next window's initial state.
#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <thread>

#include "identification/internal.h"
#include "models/registry.h"
#include "sim/simulator.h"

namespace fassmc::identification::internal {
namespace {

template <class Tag>
struct WindowResidual {
  using Mech = typename Tag::template Of<double>;
  static constexpr int kN = Mech::kNumActive, kNX = Mech::kNumTask;
  const RobotParams<double>* robot;
  const Recording* rec;
  int begin, end;            // integrates from sample `begin` to sample `end`
  Vec<double, kNX> X0;       // the pose at `begin`, a warm start for forward kinematics
  double w_theta, w_dtheta;  // 1 / residual scales
  double w_next;             // weight of the continuity residual (0: last window)

  static int NumResiduals(int begin, int end) { return (end - begin) * 2 * kN; }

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
      J* out = r + (k - begin) * 2 * kN;
      if (k + 1 < end) {
        for (int i = 0; i < kN; ++i) {
          out[i] = (th[i] - J(rec->theta(k + 1, i))) * J(w_theta);
          out[kN + i] = (dth[i] - J(rec->dtheta(k + 1, i))) * J(w_dtheta);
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

template <class Tag>
void Fit(const RobotParams<double>& robot, const Recording& rec, const IdentifyOptions& opt, const SolveSetup& setup,
         ParamVector* p, SolveReport* report, const std::function<void(int, double)>& progress) {
  using Mech = typename Tag::template Of<double>;
  using Functor = WindowResidual<Tag>;
  constexpr int kN = Mech::kNumActive, kS = 2 * kN;
  // Identify() has checked the joint count and the filter's length (MakeData).
  if (!rec.has_velocity()) {
    throw RecordingError("dtheta", 0, "output_error fits angles and velocities: this log has positions only "
                                      "(use method equation_error)");
  }
  if (!rec.regular()) {
    throw RecordingError("t", 0, "output_error steps the plant once per log sample and needs a constant rate: "
                                 "this log's stamps are irregular or have gaps (use method equation_error)");
  }
  const int n = rec.num_samples();
  const int w = std::max(2, static_cast<int>(std::lround(opt.window_s / rec.period())));
  if (n < w + 1) {
    throw RecordingError("t", 0, "the log has " + std::to_string(n) + " samples, fewer than one shooting window (" +
                                     std::to_string(w + 1) + " samples of window_s)");
  }
  const ActiveJointModel<Mech> model(robot);
  const Eigen::MatrixXd X = SolvePoses(model, rec.theta, rec.lines);

  // Windows [b, e]; the last one absorbs a short remainder.
  std::vector<std::pair<int, int>> windows;
  for (int b = 0; b + w <= n - 1; b += w) windows.push_back({b, b + w});
  if (windows.back().second < n - 1) {
    if (n - 1 - windows.back().second < w / 2) windows.back().second = n - 1;
    else windows.push_back({windows.back().second, n - 1});
  }
  report->num_windows = static_cast<int>(windows.size());

  ceres::Problem::Options popt;
  popt.loss_function_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(popt);
  AddParameterBlock(setup, p->data(), &problem);
  // Initial states from the measurements at the window starts.
  std::vector<std::array<double, kS>> x0(windows.size() + 1);
  for (size_t k = 0; k <= windows.size(); ++k) {
    const int s = k < windows.size() ? windows[k].first : windows.back().second;
    for (int i = 0; i < kN; ++i) {
      x0[k][i] = rec.theta(s, i);
      x0[k][kN + i] = rec.dtheta(s, i);
    }
  }
  for (size_t k = 0; k < windows.size(); ++k) {
    const auto [b, e] = windows[k];
    const bool last = k + 1 == windows.size();
    auto* f = new Functor{&robot, &rec, b, e, X.row(b).transpose(), 1.0 / opt.theta_std, 1.0 / opt.dtheta_std,
                          last ? 0.0 : std::sqrt(opt.continuity_weight)};
    auto* cost = new ceres::AutoDiffCostFunction<Functor, ceres::DYNAMIC, kNumParams, kS, kS>(
        f, Functor::NumResiduals(b, e));
    ceres::LossFunction* loss = MakeLoss(opt.loss, opt.loss_scale);
    problem.AddResidualBlock(cost, loss, p->data(), x0[k].data(), x0[k + 1].data());
  }
  // The state after the last window only closes the last residual (weight 0).
  problem.SetParameterBlockConstant(x0.back().data());
  Solve(opt, ceres::SPARSE_NORMAL_CHOLESKY, progress, setup.interrupt, &problem, report);
  ComputeCovariance(p->data(), &problem, /*sparse=*/true, NumThreads(opt), report);
}

}  // namespace

void FitOutputError(const RobotParams<double>& robot, const Recording& rec, const IdentifyOptions& opt,
                    const SolveSetup& setup, ParamVector* p, SolveReport* report,
                    const std::function<void(int, double)>& progress) {
  DispatchMechanism(robot.type, [&](auto tag) { Fit<decltype(tag)>(robot, rec, opt, setup, p, report, progress); });
}

}  // namespace fassmc::identification::internal
