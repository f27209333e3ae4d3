// The sampled-data simulator: energy conservation under CVODE, the work of
// zero-order-hold torques equals the change of energy, RK4 agrees with CVODE
// on the paper scenario, runs stop cleanly at singularities and keep their
// log, derivatives flow through the whole RK4 loop, and a payload event
// changes the plant from its first sample on, as a heavier platform would.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "controllers/controller_factory.h"
#include "metrics/metrics.h"
#include "test_util.h"

namespace fassmc {
namespace {

using testing::Jet1;

// A controller that applies a fixed torque, to drive a plant anywhere.
template <class Mech>
class ConstantTorque final : public Controller<Mech> {
 public:
  using T = typename Mech::Scalar;
  explicit ConstantTorque(Vec<T, Mech::kNumActive> tau) : tau_(tau) {}
  void Reset() override {}
  const char* name() const override { return "constant"; }
  bool Compute(const ControlInput<Mech>&, Vec<T, Mech::kNumActive>* tau) override {
    *tau = tau_;
    return true;
  }

 private:
  Vec<T, Mech::kNumActive> tau_;
};

// The paper's scenario (docs/model.md#the-papers-scenario).
PlantOptions PaperPlant() {
  PlantOptions p;
  p.mass_scale = 1.2;
  p.inertia_scale = 1.2;
  p.overrides = {{"b_v", 0.05}, {"f_c", 0.05}, {"v_s", 0.01}};
  p.disturbance.amplitude = {0.05, 0.05, 0.05};
  p.disturbance.frequency_hz = 1.0;
  return p;
}

TrajectoryOptions Circle(const std::vector<double>& home) {
  TrajectoryOptions t;
  ResolveTrajectory(home, &t);
  return t;
}

template <class Mech>
std::vector<double> Home() {
  const auto h = Mech::HomePose();
  return std::vector<double>(h.data(), h.data() + h.size());
}

template <class Tag>
class SimTest : public ::testing::Test {};
using Mechanisms = ::testing::Types<MechanismTag<ThreeRrr>, MechanismTag<FiveBar>>;
class Namer {
 public:
  template <typename Tag>
  static std::string GetName(int) { return Tag::kName; }
};
TYPED_TEST_SUITE(SimTest, Mechanisms, Namer);

// tau = 0, no friction, no gravity: T = 1/2 theta'^T M_a theta' stays constant.
TYPED_TEST(SimTest, KineticEnergyIsConservedWithCvode) {
  using Mech = typename TypeParam::template Of<double>;
  constexpr int kN = Mech::kNumActive;
  const ActiveJointModel<Mech> plant(Mech::DefaultParams());
  Vec<double, Mech::kNumTask> X = Mech::HomePose();
  Vec<double, kN> theta, dtheta;
  ASSERT_TRUE(plant.InverseKinematics(X, &theta));
  for (int i = 0; i < kN; ++i) dtheta[i] = 0.15 * (i % 2 ? -1.0 : 1.0) + 0.05 * i;
  auto energy = [&](const Vec<double, kN>& th, const Vec<double, kN>& dth, Vec<double, Mech::kNumTask> x) {
    typename ActiveJointModel<Mech>::Pose q;
    EXPECT_EQ(plant.ForwardKinematics(th, &x, FkOptions(), &q), FkStatus::kOk);
    return plant.CalcKineticEnergy(q, dth);
  };
  const double T0 = energy(theta, dtheta, X);
  typename ActiveJointModel<Mech>::Pose pose;
  plant.CalcPose(theta, X, &pose);
  CvodeIntegrator<Mech> cvode(plant, DisturbanceOptions(), 1e-12, 1e-14);
  std::string why;
  for (int k = 0; k < 100; ++k) {  // 1 s in 10 ms pieces, each a CVODE restart
    ASSERT_TRUE(cvode.Advance(0.01 * k, 0.01 * (k + 1), Vec<double, kN>::Zero(), &theta, &dtheta, &pose, &why)) << why;
  }
  const double T1 = energy(theta, dtheta, pose.X);
  EXPECT_GT(T0, 1e-4);
  EXPECT_LT(std::abs(T1 - T0) / T0, 1e-9) << "T0 = " << T0 << ", T1 = " << T1;
  std::cout << "relative drift of the kinetic energy over 1 s: " << std::abs(T1 - T0) / T0 << "\n";
}

// Under zero-order-hold torques and without friction or disturbance the work
// done, sum_k tau_k . (theta_k+1 - theta_k), equals the change of T + V.
TYPED_TEST(SimTest, WorkOfHeldTorquesEqualsTheChangeOfEnergy) {
  using Mech = typename TypeParam::template Of<double>;
  constexpr int kN = Mech::kNumActive;
  for (bool gravity : {false, true}) {
    RobotParams<double> p = Mech::DefaultParams();
    if (gravity) p.gravity = {0.0, -9.81};
    const ActiveJointModel<Mech> model(p);
    ComputedTorqueOptions ct;
    ct.kp.assign(kN, 400.0);
    ct.kd.assign(kN, 40.0);
    ComputedTorqueController<Mech> controller(model, ct);
    SimOptions opt;
    opt.integrator = IntegratorType::kCvode;
    opt.cvode_rtol = 1e-12;
    opt.cvode_atol = 1e-14;
    opt.duration = 2.0;
    const SimResult<Mech> run = Simulate(model, PlantOptions(), model, &controller, Circle(Home<Mech>()), opt);
    ASSERT_TRUE(run.ok()) << run.message;
    auto energy = [&](const SimSample<Mech>& s) {
      typename ActiveJointModel<Mech>::Pose q;
      model.CalcPose(s.theta, s.X, &q);
      return model.CalcKineticEnergy(q, s.dtheta) + model.CalcPotentialEnergy(q);
    };
    double work = 0.0, scale = 0.0;
    for (size_t k = 0; k + 1 < run.samples.size(); ++k) {
      const double w = run.samples[k].tau.dot(run.samples[k + 1].theta - run.samples[k].theta);
      work += w;
      scale += std::abs(w);
    }
    const double dE = energy(run.samples.back()) - energy(run.samples.front());
    EXPECT_GT(scale, 1e-3);
    EXPECT_LT(std::abs(work - dE), 1e-8 * scale) << "work " << work << ", dE " << dE
                                                 << (gravity ? " (with gravity)" : "");
    std::cout << "work against the change of energy" << (gravity ? " (with gravity): " : ": ")
              << std::abs(work - dE) / scale << " of the work's scale\n";
  }
}

// The paper's plant (robot and uncertainty) under computed torque along the
// circle, with the given simulation options.
SimResult<ThreeRrr<double>> PaperRun(const SimOptions& opt) {
  using Mech = ThreeRrr<double>;
  const RobotParams<double> robot = Mech::DefaultParams();
  const PlantOptions plant_opt = PaperPlant();
  const ActiveJointModel<Mech> model(robot);
  const ActiveJointModel<Mech> plant(MakePlantParams(robot, plant_opt));
  ComputedTorqueController<Mech> controller(model, ComputedTorqueOptions());
  return Simulate(plant, plant_opt, model, &controller, Circle(Home<Mech>()), opt);
}

TEST(SimulatorTest, Rk4AgreesWithCvodeOnThePaperScenario) {
  SimOptions opt;
  opt.integrator = IntegratorType::kRk4;
  const auto rk4 = PaperRun(opt);
  opt.integrator = IntegratorType::kCvode;
  const auto cvode = PaperRun(opt);
  ASSERT_TRUE(rk4.ok()) << rk4.message;
  ASSERT_TRUE(cvode.ok()) << cvode.message;
  ASSERT_EQ(rk4.samples.size(), 7001u);
  ASSERT_EQ(cvode.samples.size(), rk4.samples.size());
  double worst = 0.0;
  for (size_t k = 0; k < rk4.samples.size(); ++k) {
    worst = std::max(worst, (rk4.samples[k].theta - cvode.samples[k].theta).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 1e-6);
  std::cout << "RK4 against CVODE: " << worst << " rad\n";
  // The transient converges: the last second tracks to well under a millimetre.
  const TrackingMetrics m = CalcTrackingMetrics(cvode);
  EXPECT_LT(m.planar.rms, 5e-3);
  EXPECT_GT(m.planar.max, 0.01);  // the 1.4 cm initial offset
}

// The largest joint-angle difference between two runs of the same length,
// and whether they differ at all.
double MaxThetaDifference(const SimResult<ThreeRrr<double>>& a, const SimResult<ThreeRrr<double>>& b,
                          bool* differ) {
  EXPECT_EQ(a.samples.size(), b.samples.size());
  double worst = 0.0;
  *differ = false;
  for (size_t k = 0; k < std::min(a.samples.size(), b.samples.size()); ++k) {
    worst = std::max(worst, (a.samples[k].theta - b.samples[k].theta).cwiseAbs().maxCoeff());
    *differ = *differ || a.samples[k].theta != b.samples[k].theta;
  }
  return worst;
}

// CVODE's choices of how to solve its implicit steps (fixed-point iteration,
// the default, or Newton) and of its first step after each restart (a tiny
// one, the default, or its own estimate) are the same integrator to its
// tolerance: on the paper scenario each stays within 1e-9 rad of a run at
// 1000 times tighter tolerances, twenty times closer than RK4 comes.
TEST(SimulatorTest, CvodeSolverChoicesAgree) {
  SimOptions opt;
  opt.integrator = IntegratorType::kCvode;
  opt.duration = 2.0;
  ASSERT_EQ(opt.cvode_iteration, CvodeIteration::kFixedPoint);
  ASSERT_GT(opt.cvode_first_step, 0.0);
  SimOptions tight = opt;
  tight.cvode_rtol = 1e-13;
  tight.cvode_atol = 1e-15;
  const auto reference = PaperRun(tight);
  ASSERT_TRUE(reference.ok()) << reference.message;
  SimOptions newton = opt;
  newton.cvode_iteration = CvodeIteration::kNewton;
  SimOptions estimate = opt;
  estimate.cvode_first_step = 0.0;
  const std::vector<std::pair<const char*, SimOptions>> choices = {
      {"default", opt}, {"Newton", newton}, {"CVODE's first-step estimate", estimate}};
  std::vector<SimResult<ThreeRrr<double>>> runs;
  for (const auto& [name, choice] : choices) {
    runs.push_back(PaperRun(choice));
    ASSERT_TRUE(runs.back().ok()) << runs.back().message;
    bool differ = false;
    const double error = MaxThetaDifference(reference, runs.back(), &differ);
    EXPECT_TRUE(differ);
    EXPECT_LT(error, 1e-9) << name;
    std::cout << name << ": " << error << " rad from the tight run\n";
  }
  for (size_t i = 1; i < runs.size(); ++i) {  // three solvers ran, not one thrice
    bool differ = false;
    MaxThetaDifference(runs[0], runs[i], &differ);
    EXPECT_TRUE(differ) << choices[i].first;
  }
}

// A plant pushed by a large constant torque runs into a singularity or the
// edge of its workspace: the run stops with a status and a message, and the
// log up to that point is kept.
TYPED_TEST(SimTest, ARunStopsCleanlyAtASingularityAndKeepsItsLog) {
  using Mech = typename TypeParam::template Of<double>;
  constexpr int kN = Mech::kNumActive;
  const ActiveJointModel<Mech> model(Mech::DefaultParams());
  Vec<double, kN> tau = Vec<double, kN>::Zero();
  tau[0] = 2.0;
  ConstantTorque<Mech> push(tau);
  SimOptions opt;
  opt.duration = 5.0;
  const auto run = Simulate(model, PlantOptions(), model, &push, Circle(Home<Mech>()), opt);
  EXPECT_FALSE(run.ok());
  EXPECT_TRUE(run.status == SimStatus::kSingular || run.status == SimStatus::kKinematicsFailed ||
              run.status == SimStatus::kDiverged)
      << SimStatusName(run.status);
  EXPECT_FALSE(run.message.empty());
  EXPECT_GT(run.samples.size(), 10u);
  EXPECT_LT(run.samples.size(), 5001u);
  for (const auto& s : run.samples) {
    EXPECT_TRUE(s.theta.allFinite());
    EXPECT_TRUE(s.X.allFinite());
  }
}

TEST(SimulatorTest, AnUnreachableTrajectoryIsReportedBeforeRunning) {
  using Mech = ThreeRrr<double>;
  const ActiveJointModel<Mech> model(Mech::DefaultParams());
  TrajectoryOptions t = Circle(Home<Mech>());
  t.radius = 0.6;
  ReferenceSamples<Mech> ref;
  std::string why;
  EXPECT_EQ(CalcReferences(model, t, SimOptions(), &ref, &why), SimStatus::kUnreachable);
  EXPECT_NE(why.find("out of reach"), std::string::npos) << why;
}

TEST(SimulatorTest, NoiseTorqueLimitAndPlantOptionsAct) {
  using Mech = ThreeRrr<double>;
  const RobotParams<double> robot = Mech::DefaultParams();
  PlantOptions p = PaperPlant();
  const RobotParams<double> pp = MakePlantParams(robot, p);
  EXPECT_DOUBLE_EQ(pp.m1, 1.2 * robot.m1);
  EXPECT_DOUBLE_EQ(pp.I_p, 1.2 * robot.I_p);
  EXPECT_DOUBLE_EQ(pp.b_v, 0.05);
  p.noise.theta_std = 1e-4;
  p.noise.seed = 42;
  p.torque_limit = 0.5;
  const ActiveJointModel<Mech> model(robot), plant(pp);
  ComputedTorqueController<Mech> controller(model, ComputedTorqueOptions());
  SimOptions opt;
  opt.duration = 0.5;
  const auto a = Simulate(plant, p, model, &controller, Circle(Home<Mech>()), opt);
  const auto b = Simulate(plant, p, model, &controller, Circle(Home<Mech>()), opt);
  ASSERT_TRUE(a.ok()) << a.message;
  double max_tau = 0.0, max_noise = 0.0;
  for (size_t k = 0; k < a.samples.size(); ++k) {
    EXPECT_EQ(a.samples[k].theta_meas, b.samples[k].theta_meas) << "same seed, same noise";
    max_tau = std::max(max_tau, a.samples[k].tau.cwiseAbs().maxCoeff());
    max_noise = std::max(max_noise, (a.samples[k].theta_meas - a.samples[k].theta).cwiseAbs().maxCoeff());
  }
  EXPECT_LE(max_tau, 0.5);
  EXPECT_DOUBLE_EQ(max_tau, 0.5) << "the 1.4 cm start saturates the limit";
  EXPECT_GT(max_noise, 1e-4);
  EXPECT_LT(max_noise, 1e-3);
}

// Automatic differentiation flows through the sampled-data RK4 loop: the Jet
// derivative of the final state with respect to the plant's platform mass
// equals a central difference of double runs, and its value the double run.
TEST(SimulatorTest, DerivativesFlowThroughTheRk4Loop) {
  using Mech = ThreeRrr<double>;
  using JetMech = ThreeRrr<Jet1>;
  const RobotParams<double> robot = Mech::DefaultParams();
  const PlantOptions plant_opt = PaperPlant();
  SimOptions opt;
  opt.duration = 0.5;
  const TrajectoryOptions traj = Circle(Home<Mech>());
  auto run_double = [&](double m_p) {
    RobotParams<double> pp = MakePlantParams(robot, plant_opt);
    pp.m_p = m_p;
    const ActiveJointModel<Mech> model(robot), plant(pp);
    ComputedTorqueController<Mech> c(model, ComputedTorqueOptions());
    const auto run = Simulate(plant, plant_opt, model, &c, traj, opt);
    EXPECT_TRUE(run.ok()) << run.message;
    return run.samples.back().theta;
  };
  RobotParams<Jet1> pj = MakePlantParams(robot, plant_opt).Cast<Jet1>();
  const double m_p = pj.m_p.a;
  pj.m_p = testing::MakeJet(m_p, 1.0);
  const ActiveJointModel<JetMech> model(robot.Cast<Jet1>()), plant(pj);
  ComputedTorqueController<JetMech> c(model, ComputedTorqueOptions());
  const auto run = Simulate(plant, plant_opt, model, &c, traj, opt);
  ASSERT_TRUE(run.ok()) << run.message;
  const auto th = run_double(m_p);
  const double h = 1e-6;
  const auto fd = ((run_double(m_p + h) - run_double(m_p - h)) / (2 * h)).eval();
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(run.samples.back().theta[i].a, th[i], 1e-12);
    EXPECT_NEAR(run.samples.back().theta[i].v[0], fd[i], 1e-6 * std::max(1e-3, std::abs(fd[i])));
  }
  EXPECT_GT(std::abs(fd[0]) + std::abs(fd[1]) + std::abs(fd[2]), 1e-6) << "the mass must matter";
}

// A payload event is the plant's platform mass from the first sample at or
// after its time: before it the run is the run without it, bit for bit; from
// t = 0 it is the run of a plant whose m_p carries the mass; between samples
// it waits for the next one; the metrics and samples say when. With RK4 and
// CVODE, on every mechanism's shape (the five-bar's point platform too).
template <class Mech>
void CheckPayloadEvents(IntegratorType integrator) {
  const RobotParams<double> robot = Mech::DefaultParams();
  const ActiveJointModel<Mech> model(robot);
  ComputedTorqueOptions ct;
  ct.kp.assign(Mech::kNumActive, 400);
  ct.kd.assign(Mech::kNumActive, 40);
  SimOptions opt;
  opt.duration = 0.6;
  opt.integrator = integrator;
  PlantOptions none;
  const ActiveJointModel<Mech> plant(robot);
  auto run = [&](const PlantOptions& p, const ActiveJointModel<Mech>& pl) {
    ComputedTorqueController<Mech> controller(model, ct);
    auto r = Simulate(pl, p, model, &controller, Circle(Home<Mech>()), opt);
    EXPECT_TRUE(r.ok()) << r.message;
    return r;
  };
  const auto plain = run(none, plant);
  PlantOptions events;
  events.payload_events = {{0.2004, 0.5}, {0.4, 0.0}};  // the first waits for t = 0.201
  const auto loaded = run(events, plant);
  ASSERT_EQ(plain.samples.size(), loaded.samples.size());
  for (size_t k = 0; k < plain.samples.size(); ++k) {
    const double t = plain.samples[k].t;
    const double expect = (k >= 201 && k < 400) ? 0.5 : 0.0;
    EXPECT_EQ(loaded.samples[k].payload, expect) << "t = " << t;
    if (k <= 201) {
      EXPECT_EQ(loaded.samples[k].theta, plain.samples[k].theta) << "t = " << t;
    }
  }
  EXPECT_NE(loaded.samples[300].theta, plain.samples[300].theta);
  const TrackingMetrics m = CalcTrackingMetrics(loaded);
  ASSERT_EQ(m.payload_changes.size(), 2u);
  EXPECT_NEAR(m.payload_changes[0].t, 0.201, 1e-12);
  EXPECT_EQ(m.payload_changes[0].mass, 0.5);
  EXPECT_NEAR(m.payload_changes[1].t, 0.4, 1e-12);
  EXPECT_EQ(m.payload_changes[1].mass, 0.0);
  EXPECT_TRUE(CalcTrackingMetrics(plain).payload_changes.empty());
  // From t = 0: the plant with the heavier platform.
  PlantOptions at_start;
  at_start.payload_events = {{0.0, 0.5}};
  RobotParams<double> heavy = robot;
  heavy.m_p += 0.5;
  const auto a = run(at_start, plant), b = run(none, ActiveJointModel<Mech>(heavy));
  for (size_t k = 0; k < a.samples.size(); ++k) EXPECT_EQ(a.samples[k].theta, b.samples[k].theta) << k;
}

TEST(SimulatorTest, PayloadEventsChangeThePlantFromTheirSampleOn) {
  CheckPayloadEvents<ThreeRrr<double>>(IntegratorType::kRk4);
  CheckPayloadEvents<ThreeRrr<double>>(IntegratorType::kCvode);
  CheckPayloadEvents<FiveBar<double>>(IntegratorType::kRk4);
  CheckPayloadEvents<Delta<double>>(IntegratorType::kRk4);
}

TEST(SimulatorTest, PayloadEventsOutOfOrderAreBadInput) {
  PlantOptions p;
  p.payload_events = {{0.5, 0.2}, {0.5, 0.0}};
  try {
    p.Validate(3);
    FAIL() << "accepted";
  } catch (const FieldError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("payload_events[1].t:", 0), 0u) << e.what();
  }
  p.payload_events = {{0.5, -0.2}};
  EXPECT_THROW(p.Validate(3), FieldError);
}

TEST(SimulatorTest, TheFiveBarTracksACircleThroughTheSameLoop) {
  using Mech = FiveBar<double>;
  const ActiveJointModel<Mech> model(Mech::DefaultParams());
  ComputedTorqueOptions ct;
  ct.kp = {400, 400};
  ct.kd = {40, 40};
  ComputedTorqueController<Mech> controller(model, ct);
  PlantOptions p;
  p.mass_scale = 1.2;
  p.disturbance.amplitude = {0.02, 0.02};
  const ActiveJointModel<Mech> plant(MakePlantParams(Mech::DefaultParams(), p));
  const auto run = Simulate(plant, p, model, &controller, Circle(Home<Mech>()), SimOptions());
  ASSERT_TRUE(run.ok()) << run.message;
  const TrackingMetrics m = CalcTrackingMetrics(run);
  EXPECT_EQ(m.task.size(), 2u);
  EXPECT_LT(m.planar.rms, 5e-3);
}

}  // namespace
}  // namespace fassmc
