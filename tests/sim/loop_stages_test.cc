// The stages of the sampled-data loop, each on its own: the initial state is
// at rest at the offset pose, Measure copies the state exactly without noise
// and adds the seeded noise DrawNoise draws with the given deviations, Control hands the
// controller the measurement, HoldAndLimit clips to the limit and nothing
// else, the checks report what they are for and nothing otherwise, Advance
// is Rk4Step repeated (or CVODE), and the stages composed by hand are Simulate.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "controllers/controller_factory.h"
#include "sim/loop_stages.h"
#include "test_util.h"

namespace fassmc {
namespace {

using Mech = ThreeRrr<double>;
using Model = ActiveJointModel<Mech>;
using VecA = Vec<double, 3>;
using State = LoopState<Mech>;

// Applies a fixed torque and remembers what it was given; fails when told to.
class Probe final : public Controller<Mech> {
 public:
  explicit Probe(VecA tau, bool fail = false) : tau_(tau), fail_(fail) {}
  void Reset() override {}
  const char* name() const override { return "probe"; }
  bool Compute(const ControlInput<Mech>& in, VecA* tau) override {
    seen = in;
    *tau = tau_;
    if (fail_) error_ = "probe failed";
    return !fail_;
  }
  std::vector<std::string> LogNames() const override { return {"calls"}; }
  void LogValues(std::vector<double>* v) const override { *v = {42.0}; }
  ControlInput<Mech> seen;

 private:
  VecA tau_;
  bool fail_;
};

struct Fixture {
  Model model{Mech::DefaultParams()};
  SimOptions opt;
  ReferenceSamples<Mech> ref;
  Fixture() {
    opt.duration = 0.2;
    TrajectoryOptions traj;
    const auto home = Mech::HomePose();
    ResolveTrajectory(std::vector<double>(home.data(), home.data() + home.size()), &traj);
    std::string why;
    EXPECT_EQ(CalcReferences(model, traj, opt, &ref, &why), SimStatus::kOk) << why;
  }
  // A workspace at the initial state, at sample k.
  State Start(std::uint64_t seed = 1, int k = 0) {
    State ws(seed);
    std::string why;
    EXPECT_EQ(InitialState(model, ref, opt, &ws, &why), SimStatus::kOk) << why;
    ws.k = k;
    return ws;
  }
};

TEST(LoopStagesTest, TheInitialStateIsAtRestAtTheOffsetPose) {
  Fixture f;
  State ws = f.Start();
  EXPECT_EQ(ws.h, 1.0 / f.opt.control_rate_hz);
  EXPECT_EQ(ws.dtheta, VecA::Zero());
  EXPECT_NEAR(ws.q.X[0], f.ref.X[0][0] + 0.01, 1e-12);
  EXPECT_NEAR(ws.q.X[1], f.ref.X[0][1] - 0.01, 1e-12);
  EXPECT_NEAR(ws.q.X[2], f.ref.X[0][2], 1e-12);
  EXPECT_EQ(ws.q.theta, ws.theta);
  // An offset out of reach is reported, naming the field.
  f.opt.initial_offset = {2.0, 0.0, 0.0};
  State far(1);
  std::string why;
  EXPECT_EQ(InitialState(f.model, f.ref, f.opt, &far, &why), SimStatus::kUnreachable);
  EXPECT_EQ(why.rfind("sim.initial_offset: the initial pose is out of reach of chain", 0), 0u) << why;
}

TEST(LoopStagesTest, MeasureWithoutNoiseCopiesTheStateAndTheReferences) {
  Fixture f;
  State ws = f.Start(1, 7);
  ws.dtheta = VecA(0.1, -0.2, 0.3);
  Measure(f.model, f.ref, NoiseOptions(), &ws);
  const SimSample<Mech>& s = ws.sample;
  EXPECT_EQ(s.t, 7 * ws.h);
  EXPECT_EQ(s.theta, ws.theta);
  EXPECT_EQ(s.dtheta, ws.dtheta);
  EXPECT_EQ(s.theta_meas, ws.theta);
  EXPECT_EQ(s.dtheta_meas, ws.dtheta);
  EXPECT_EQ(s.X, ws.q.X);
  EXPECT_EQ(s.X_d, f.ref.X[7]);
  EXPECT_EQ(s.theta_d, f.ref.theta[7]);
  EXPECT_EQ(s.dtheta_d, f.ref.dtheta[7]);
  EXPECT_EQ(s.ddtheta_d, f.ref.ddtheta[7]);
  const auto sing = f.model.CalcSingularity(ws.q);
  EXPECT_EQ(s.sing_inverse, sing.inverse);
  EXPECT_EQ(s.sing_direct, sing.direct);
  // No draw was made: the generator is where a fresh one starts.
  std::mt19937_64 fresh(1);
  EXPECT_EQ(ws.rng(), fresh());
}

TEST(LoopStagesTest, DrawNoiseAndMeasureGiveTheSeededNoiseWithTheGivenDeviations) {
  Fixture f;
  NoiseOptions noise;
  noise.theta_std = 1e-3;
  noise.dtheta_std = 2e-2;
  noise.seed = 7;
  State ws = f.Start(noise.seed), again = f.Start(noise.seed), other = f.Start(8);
  // The draws are N(0, 1) from the seed, in the order theta_1, theta'_1, theta_2, ...
  std::mt19937_64 rng(noise.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  double sum2_theta = 0.0, sum2_dtheta = 0.0;
  const int samples = 2000;
  for (int k = 0; k < samples; ++k) {
    ws.k = again.k = other.k = k % 100;
    for (State* w : {&ws, &again, &other}) {
      DrawNoise(noise, w);
      Measure(f.model, f.ref, noise, w);
    }
    ASSERT_EQ(ws.sample.theta_meas, again.sample.theta_meas);
    ASSERT_EQ(ws.sample.dtheta_meas, again.sample.dtheta_meas);
    ASSERT_NE(ws.sample.theta_meas, other.sample.theta_meas) << "another seed, other noise";
    for (int i = 0; i < 3; ++i) {
      const double expected_theta = ws.theta[i] + noise.theta_std * normal(rng);
      const double expected_dtheta = ws.dtheta[i] + noise.dtheta_std * normal(rng);
      ASSERT_EQ(ws.sample.theta_meas[i], expected_theta) << "sample " << k << ", joint " << i;
      ASSERT_EQ(ws.sample.dtheta_meas[i], expected_dtheta) << "sample " << k << ", joint " << i;
      sum2_theta += std::pow(ws.sample.theta_meas[i] - ws.theta[i], 2);
      sum2_dtheta += std::pow(ws.sample.dtheta_meas[i] - ws.dtheta[i], 2);
    }
    EXPECT_EQ(ws.sample.theta, ws.theta) << "the noise is on the measurement, not the state";
  }
  EXPECT_NEAR(std::sqrt(sum2_theta / (3 * samples)), noise.theta_std, 0.05 * noise.theta_std);
  EXPECT_NEAR(std::sqrt(sum2_dtheta / (3 * samples)), noise.dtheta_std, 0.05 * noise.dtheta_std);
}

TEST(LoopStagesTest, ControlGivesTheControllerTheMeasurementAndLogsItsValues) {
  Fixture f;
  NoiseOptions noise;
  noise.theta_std = 1e-3;
  State ws = f.Start(3, 4);
  DrawNoise(noise, &ws);
  Measure(f.model, f.ref, noise, &ws);
  Probe probe(VecA(0.1, 0.2, 0.3));
  Control(&probe, &ws);
  EXPECT_TRUE(ws.control_ok);
  EXPECT_EQ(ws.tau, VecA(0.1, 0.2, 0.3));
  EXPECT_EQ(probe.seen.t, ws.sample.t);
  EXPECT_EQ(probe.seen.dt, ws.h);
  EXPECT_EQ(probe.seen.theta, ws.sample.theta_meas);
  EXPECT_NE(probe.seen.theta, ws.sample.theta) << "the noisy measurement, not the state";
  EXPECT_EQ(probe.seen.dtheta, ws.sample.dtheta_meas);
  EXPECT_EQ(probe.seen.theta_d, f.ref.theta[4]);
  EXPECT_EQ(probe.seen.dtheta_d, f.ref.dtheta[4]);
  EXPECT_EQ(probe.seen.ddtheta_d, f.ref.ddtheta[4]);
  EXPECT_EQ(probe.seen.X_d, f.ref.X[4]);
  EXPECT_EQ(ws.sample.controller_state, std::vector<double>{42.0});
  Probe broken(VecA(0.1, 0.2, 0.3), /*fail=*/true);
  Control(&broken, &ws);
  EXPECT_FALSE(ws.control_ok);
}

TEST(LoopStagesTest, HoldAndLimitClipsToTheLimitAndLeavesSmallerTorques) {
  State ws(1);
  ws.control_ok = true;
  ws.tau = VecA(0.7, -0.9, 0.2);
  HoldAndLimit(0.5, &ws);
  EXPECT_EQ(ws.tau, VecA(0.5, -0.5, 0.2));
  EXPECT_EQ(ws.sample.tau, ws.tau) << "the held torque is the limited one";
  // No limit: untouched.
  ws.tau = VecA(0.7, -0.9, 0.2);
  HoldAndLimit(0.0, &ws);
  EXPECT_EQ(ws.sample.tau, VecA(0.7, -0.9, 0.2));
  // Torques within the limit: untouched, to the last bit.
  ws.tau = VecA(0.1234567890123, -0.4999999999, 0.0);
  HoldAndLimit(0.5, &ws);
  EXPECT_EQ(ws.sample.tau, VecA(0.1234567890123, -0.4999999999, 0.0));
  // A failed controller holds zero.
  ws.control_ok = false;
  ws.tau = VecA(0.3, 0.3, 0.3);
  HoldAndLimit(0.5, &ws);
  EXPECT_EQ(ws.sample.tau, VecA::Zero());
}

TEST(LoopStagesTest, CheckSingularityReportsAMeasureBelowTheThreshold) {
  SimOptions opt;
  opt.singularity_threshold = 1e-3;
  State ws(1);
  ws.h = 1e-3;
  ws.k = 250;
  ws.sample.sing_inverse = 0.2;
  ws.sample.sing_direct = 0.3;
  std::string why = "untouched";
  EXPECT_EQ(CheckSingularity(ws, opt, &why), SimStatus::kOk);
  EXPECT_EQ(why, "untouched");
  ws.sample.sing_inverse = 5e-4;
  EXPECT_EQ(CheckSingularity(ws, opt, &why), SimStatus::kSingular);
  EXPECT_EQ(why, "t = 0.25 s: the plant is too close to a type I (chain stretched or folded) singularity "
                 "(measure below sim.singularity_threshold = 0.001)");
  ws.sample.sing_inverse = 0.2;
  ws.sample.sing_direct = 5e-4;
  EXPECT_EQ(CheckSingularity(ws, opt, &why), SimStatus::kSingular);
  EXPECT_NE(why.find("type II (direct-kinematic)"), std::string::npos) << why;
}

TEST(LoopStagesTest, AdvanceWithRk4IsRk4StepRepeated) {
  Fixture f;
  f.opt.rk4_substeps = 3;
  DisturbanceOptions dist;
  dist.amplitude = {0.05, 0.05, 0.05};
  State ws = f.Start(1, 5);
  ws.tau = VecA(0.2, -0.1, 0.05);
  ws.dtheta = VecA(0.1, 0.0, -0.1);
  VecA theta = ws.theta, dtheta = ws.dtheta;
  auto q = ws.q;
  ASSERT_TRUE(Advance(f.model, dist, f.opt, &ws));
  EXPECT_TRUE(ws.step_ok);
  EXPECT_TRUE(ws.step_error.empty());
  const double h_sub = ws.h / 3;
  for (int j = 0; j < 3; ++j) {
    ASSERT_TRUE(Rk4Step(f.model, dist, 5 * ws.h + j * h_sub, h_sub, ws.tau, &theta, &dtheta, &q));
  }
  EXPECT_EQ(ws.theta, theta);
  EXPECT_EQ(ws.dtheta, dtheta);
  EXPECT_EQ(ws.q.X, q.X);
  // The same steps from t = 0 instead of t_5 meet another disturbance (the
  // comparison can fail).
  VecA theta0 = f.Start(1, 5).theta, dtheta0(0.1, 0.0, -0.1);
  auto q0 = f.Start(1, 5).q;
  for (int j = 0; j < 3; ++j) {
    ASSERT_TRUE(Rk4Step(f.model, dist, j * h_sub, h_sub, ws.tau, &theta0, &dtheta0, &q0));
  }
  EXPECT_NE(ws.dtheta, dtheta0);
}

TEST(LoopStagesTest, AdvanceWithCvodeIsTheIntegratorAndThePoseItEndsAt) {
  Fixture f;
  f.opt.integrator = IntegratorType::kCvode;
  State ws = f.Start(1, 2);
  std::string why;
  ASSERT_EQ(StartIntegrator(f.model, DisturbanceOptions(), f.opt, &ws, &why), SimStatus::kOk) << why;
  ASSERT_TRUE(ws.cvode != nullptr);
  ws.tau = VecA(0.2, -0.1, 0.05);
  VecA theta = ws.theta, dtheta = ws.dtheta;
  auto pose = ws.q;
  ASSERT_TRUE(Advance(f.model, DisturbanceOptions(), f.opt, &ws)) << ws.step_error;
  CvodeIntegrator<Mech> cvode(f.model, DisturbanceOptions(), f.opt.cvode_rtol, f.opt.cvode_atol);
  ASSERT_TRUE(cvode.Advance(2 * ws.h, 3 * ws.h, ws.tau, &theta, &dtheta, &pose, &why)) << why;
  EXPECT_EQ(ws.theta, theta);
  EXPECT_EQ(ws.dtheta, dtheta);
  EXPECT_NEAR((ws.q.X - pose.X).cwiseAbs().maxCoeff(), 0.0, 1e-12);
  // Other scalars have no CVODE.
  using JetMech = ThreeRrr<testing::Jet1>;
  const ActiveJointModel<JetMech> jet_model(Mech::DefaultParams().Cast<testing::Jet1>());
  LoopState<JetMech> jet(1);
  EXPECT_EQ(StartIntegrator(jet_model, DisturbanceOptions(), f.opt, &jet, &why), SimStatus::kIntegratorFailed);
  EXPECT_EQ(why, "sim.integrator: cvode integrates double states only; use rk4");
}

TEST(LoopStagesTest, CheckHealthReportsANonFiniteOrTooFastStateAndAFailedStep) {
  SimOptions opt;
  opt.max_speed = 10.0;
  State ws(1);
  ws.h = 1e-3;
  ws.k = 99;
  ws.theta = VecA(0.1, 0.2, 0.3);
  ws.dtheta = VecA(9.9, -9.9, 0.0);
  std::string why = "untouched";
  EXPECT_EQ(CheckHealth(ws, opt, &why), SimStatus::kOk);
  EXPECT_EQ(why, "untouched");
  // Too fast.
  ws.dtheta[1] = -10.5;
  EXPECT_EQ(CheckHealth(ws, opt, &why), SimStatus::kDiverged);
  EXPECT_EQ(why, "t = 0.1 s: a joint speed exceeds sim.max_speed = 10 rad/s (diverged)");
  // Not finite, before anything else.
  ws.theta[2] = std::numeric_limits<double>::quiet_NaN();
  ws.step_ok = false;
  EXPECT_EQ(CheckHealth(ws, opt, &why), SimStatus::kDiverged);
  EXPECT_EQ(why, "t = 0.1 s: the state is no longer finite");
  // A failed RK4 step, with and without a reason.
  ws.theta[2] = 0.3;
  ws.dtheta[1] = 0.0;
  ws.step_error = "a chain cannot reach the pose of an RK4 stage";
  EXPECT_EQ(CheckHealth(ws, opt, &why), SimStatus::kKinematicsFailed);
  EXPECT_EQ(why, "t = 0.1 s: a chain cannot reach the pose of an RK4 stage");
  ws.step_error.clear();
  EXPECT_EQ(CheckHealth(ws, opt, &why), SimStatus::kKinematicsFailed);
  EXPECT_EQ(why, "t = 0.1 s: plant forward kinematics failed");
}

// The stages in the driver's order give Simulate's samples, bit for bit.
TEST(LoopStagesTest, TheStagesComposedByHandAreSimulate) {
  Fixture f;
  const RobotParams<double> robot = Mech::DefaultParams();
  PlantOptions p;
  p.mass_scale = 1.2;
  p.disturbance.amplitude = {0.05, 0.05, 0.05};
  p.noise.theta_std = 1e-4;
  p.noise.seed = 11;
  p.torque_limit = 0.6;
  const Model plant(MakePlantParams(robot, p));
  ComputedTorqueController<Mech> a(f.model, ComputedTorqueOptions()), b(f.model, ComputedTorqueOptions());
  TrajectoryOptions traj;
  const auto home = Mech::HomePose();
  ResolveTrajectory(std::vector<double>(home.data(), home.data() + home.size()), &traj);
  const SimResult<Mech> run = Simulate(plant, p, f.model, &a, traj, f.opt);
  ASSERT_TRUE(run.ok()) << run.message;

  State ws(p.noise.seed);
  std::string why;
  ASSERT_EQ(InitialState(plant, f.ref, f.opt, &ws, &why), SimStatus::kOk);
  ASSERT_EQ(StartIntegrator(plant, p.disturbance, f.opt, &ws, &why), SimStatus::kOk);
  b.Reset();
  const int num = f.opt.num_samples();
  ASSERT_EQ(run.samples.size(), static_cast<size_t>(num + 1));
  for (ws.k = 0; ws.k <= num; ++ws.k) {
    DrawNoise(p.noise, &ws);
    Measure(plant, f.ref, p.noise, &ws);
    Control(&b, &ws);
    HoldAndLimit(p.torque_limit, &ws);
    const SimSample<Mech>& s = run.samples[ws.k];
    ASSERT_EQ(ws.sample.theta, s.theta) << "sample " << ws.k;
    ASSERT_EQ(ws.sample.theta_meas, s.theta_meas) << "sample " << ws.k;
    ASSERT_EQ(ws.sample.tau, s.tau) << "sample " << ws.k;
    ASSERT_EQ(ws.sample.X, s.X) << "sample " << ws.k;
    if (ws.k == num) break;
    ASSERT_EQ(CheckSingularity(ws, f.opt, &why), SimStatus::kOk);
    Advance(plant, p.disturbance, f.opt, &ws);
    ASSERT_EQ(CheckHealth(ws, f.opt, &why), SimStatus::kOk) << why;
  }
}

}  // namespace
}  // namespace fassmc
