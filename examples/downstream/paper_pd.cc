// A controller written outside fassmc, against its controller interface, run
// on the paper's scenario (docs/model.md#the-papers-scenario, experiments/paper/paper.json): the
// 3-RRR tracks a 0.1 m circle in 7 s from 1 cm off, its plant 20 % heavier
// than the controller's model, with friction and a 0.05 N m sinusoidal
// disturbance, under 1 kHz zero-order-hold control. Prints one line of
// metrics for this controller and one for fassmc's computed torque on the
// same scenario, and exits 0 when this controller tracked the circle (the
// run completed and its errors are within the bounds of kMaxPlanarRms and
// kMaxPlanarRmsAfter1s), 1 otherwise.
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "controllers/computed_torque.h"
#include "metrics/metrics.h"
#include "models/mechanisms/three_rrr.h"
#include "models/registry.h"  // the library's compiled 3-RRR model and simulator
#include "sim/controller.h"
#include "sim/simulator.h"

namespace {

using Mech = fassmc::ThreeRrr<double>;
using Model = fassmc::ActiveJointModel<Mech>;
using Vec3 = fassmc::Vec<double, 3>;

// PD feedback around the model's inverse dynamics along the reference,
//   tau = M_a(theta_d) theta_d'' + C_a(theta_d, theta_d') theta_d' + G_a(theta_d) - K_p e - K_d e',
// e = theta - theta_d. Unlike computed torque it evaluates the model at the
// reference, whose pose X_d and joint angles theta_d are given exactly, so
// it needs no forward kinematics of the measured angles.
class PdFeedforward final : public fassmc::Controller<Mech> {
 public:
  // kp [N m/rad] and kd [N m s/rad], the same for every joint.
  PdFeedforward(const Model& model, double kp, double kd) : model_(model), kp_(kp), kd_(kd) {}

  void Reset() override { feedforward_.setZero(); }
  const char* name() const override { return "pd_feedforward"; }

  bool Compute(const fassmc::ControlInput<Mech>& in, Vec3* tau) override {
    Model::Pose q;
    model_.CalcPose(in.theta_d, in.X_d, &q);
    feedforward_ = model_.CalcInverseDynamics(q, in.dtheta_d, in.ddtheta_d);
    *tau = feedforward_ - kp_ * (in.theta - in.theta_d) - kd_ * (in.dtheta - in.dtheta_d);
    if (!tau->allFinite()) {
      error_ = "non-finite torque";
      return false;
    }
    return true;
  }

  // The feedforward torque is logged beside the total.
  std::vector<std::string> LogNames() const override { return {"ff1", "ff2", "ff3"}; }
  void LogValues(std::vector<double>* values) const override {
    values->assign(feedforward_.data(), feedforward_.data() + feedforward_.size());
  }

 private:
  const Model& model_;
  double kp_, kd_;
  Vec3 feedforward_ = Vec3::Zero();
};

// The paper's plant: masses and inertias 20 % above the model's, viscous and
// Coulomb friction, d_i(t) = 0.05 sin(2 pi t + 120 deg (i - 1)) N m.
fassmc::PlantOptions PaperPlant() {
  fassmc::PlantOptions p;
  p.mass_scale = 1.2;
  p.inertia_scale = 1.2;
  p.overrides = {{"b_v", 0.05}, {"f_c", 0.05}, {"v_s", 0.01}};
  p.disturbance.amplitude = {0.05, 0.05, 0.05};
  p.disturbance.frequency_hz = 1.0;
  p.disturbance.phase_deg = {0.0, 120.0, 240.0};
  p.Resolve(Mech::kNumActive);
  return p;
}

// The 0.1 m circle about the home pose, one lap in 7 s.
fassmc::TrajectoryOptions PaperCircle() {
  fassmc::TrajectoryOptions t;
  t.type = fassmc::TrajectoryType::kCircle;
  t.center = {0.0, 0.0, 0.0};
  t.radius = 0.1;
  t.period = 7.0;
  const Vec3 home = Mech::HomePose();
  fassmc::ResolveTrajectory(std::vector<double>(home.data(), home.data() + home.size()), &t);
  t.Validate();
  return t;
}

// 7 s at 1 kHz with RK4, starting at rest 1 cm off in x and y.
fassmc::SimOptions PaperSim() {
  fassmc::SimOptions s;
  s.integrator = fassmc::IntegratorType::kRk4;
  s.control_rate_hz = 1000.0;
  s.duration = 7.0;
  s.initial_offset = {0.01, -0.01, 0.0};
  s.Resolve(Mech::kNumTask);
  return s;
}

// One line: the controller, the run's status and its metrics, in mm and N m.
void PrintMetrics(const char* name, const fassmc::SimResult<Mech>& run, const fassmc::TrackingMetrics& m) {
  std::printf(
      "%-16s status %s, %d samples: planar RMS %.4f mm, RMS after %.0f s %.4f mm, max %.4f mm; "
      "peak torque %.4f N m, chattering %.3f N m/s\n",
      name, fassmc::SimStatusName(run.status), m.num_samples, 1e3 * m.planar.rms, m.after_time,
      1e3 * m.planar_after.rms, 1e3 * m.planar.max, m.peak_torque, m.chattering_index);
  if (!run.ok()) std::printf("%-16s stopped: %s\n", name, run.message.c_str());
}

// What counts as tracking the circle (the gains in main give the joint
// error a critically damped response at 20 rad/s). Over the whole run the
// RMS is the transient of the 14.1 mm initial offset: e0 (1 + w t) exp(-w t)
// alone gives e0 sqrt(1.25 / (7 s w)) = 1.34 mm; measured 1.58 mm. 3 mm fails
// a loop that converges at less than 4 rad/s, or not at all. After 1 s what
// is left is the unmodelled torque (the 20 % inertia, friction and the
// disturbance), under about 0.12 N m per joint (paper.json's notes): through
// K_p that is at most 1.7 mrad over the three joints and, with |dX/dtheta|
// below 0.36 m/rad on the circle, 0.62 mm at the platform; measured 0.29 mm.
constexpr double kMaxPlanarRms = 3e-3;         // [m]
constexpr double kMaxPlanarRmsAfter1s = 1e-3;  // [m]

}  // namespace

int main() {
  try {
    const fassmc::RobotParams<double> robot = Mech::DefaultParams();  // the paper's 3-RRR
    const fassmc::PlantOptions plant_opt = PaperPlant();
    const Model model(robot);                                          // the controller's
    const Model plant(fassmc::MakePlantParams(robot, plant_opt));      // the true robot
    const fassmc::TrajectoryOptions circle = PaperCircle();
    const fassmc::SimOptions sim = PaperSim();

    // K_p = m w^2 and K_d = 2 m w with w = 20 rad/s and m = 0.3 kg m^2, the
    // diagonal of the model's M_a on the circle: computed torque's 400 1/s^2
    // and 40 1/s in torque units. K_d h / m = 0.04 is far inside the sampled
    // loop's stability limit.
    PdFeedforward mine(model, 120.0, 12.0);
    const fassmc::SimResult<Mech> run = fassmc::Simulate(plant, plant_opt, model, &mine, circle, sim);
    const fassmc::TrackingMetrics m = fassmc::CalcTrackingMetrics(run);
    PrintMetrics(mine.name(), run, m);

    fassmc::ComputedTorqueController<Mech> baseline(model, fassmc::ComputedTorqueOptions());
    const fassmc::SimResult<Mech> base_run = fassmc::Simulate(plant, plant_opt, model, &baseline, circle, sim);
    PrintMetrics(baseline.name(), base_run, fassmc::CalcTrackingMetrics(base_run));

    const bool tracked = run.ok() && m.planar.rms < kMaxPlanarRms && m.planar_after.rms < kMaxPlanarRmsAfter1s;
    if (!tracked) {
      std::printf("pd_feedforward did not track the circle (bounds: planar RMS %.1f mm, after 1 s %.1f mm)\n",
                  1e3 * kMaxPlanarRms, 1e3 * kMaxPlanarRmsAfter1s);
    }
    return tracked ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "paper_pd: %s\n", e.what());
    return 1;
  }
}
