// Benchmarks of the simulation core (Release build): one forward-dynamics
// evaluation, one RK4 step, and whole 7 s paper-scenario runs at 1 kHz with
// RK4 and with CVODE, reported with their real-time factors
// (simulated seconds per wall-clock second).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <functional>

#include "controllers/controller_factory.h"
#include "io/files.h"
#include "io/identification_io.h"
#include "io/run_output.h"
#include "io/scenario.h"
#include "io/tuning_config.h"
#include "models/registry.h"
#include "tuning/problem.h"
#include "identification/excitation.h"
#include "identification/identify.h"

namespace fassmc {
namespace {

Scenario PaperScenario() {
  return ReadScenario(std::string(FASSMC_SOURCE_DIR) + "/experiments/paper/paper.json");
}

// Forward kinematics from a warm start 1e-8 off (a typical prediction error
// inside an RK4 step), the pose with Psi, then theta''. The pose is kept
// from one call to the next, as a controller keeps it: the generic mechanism
// starts its Newton iterations from the configuration it holds.
template <class Mech>
void ForwardDynamics(benchmark::State& state, RobotParams<double> p) {
  p.b_v = p.f_c = 0.05;
  const ActiveJointModel<Mech> model(p);
  const auto X0 = model.HomePose();
  Vec<double, Mech::kNumActive> theta, dtheta = Vec<double, Mech::kNumActive>::Constant(0.3);
  const Vec<double, Mech::kNumActive> tau = Vec<double, Mech::kNumActive>::Constant(0.1);
  if (!model.InverseKinematics(X0, &theta)) state.SkipWithError("inverse kinematics failed");
  typename ActiveJointModel<Mech>::Pose q;
  for (auto _ : state) {
    Vec<double, Mech::kNumTask> X = X0;
    X[0] += 1e-8;
    if (model.ForwardKinematics(theta, &X, FkOptions(), &q) != FkStatus::kOk) {
      state.SkipWithError("forward kinematics failed");
    }
    benchmark::DoNotOptimize(model.CalcForwardDynamics(q, dtheta, tau));
  }
}
template <template <typename> class M>
void BM_ForwardDynamics(benchmark::State& state) {
  ForwardDynamics<M<double>>(state, M<double>::DefaultParams());
}
BENCHMARK_TEMPLATE(BM_ForwardDynamics, ThreeRrr);
BENCHMARK_TEMPLATE(BM_ForwardDynamics, FiveBar);
BENCHMARK_TEMPLATE(BM_ForwardDynamics, Delta);

// The same robots read from their URDF files (experiments/*/..._urdf.json),
// on the generic mechanism.
Scenario UrdfTwin(const std::string& file) {
  return ReadScenario(std::string(FASSMC_SOURCE_DIR) + "/experiments/" + file);
}
void BM_ForwardDynamicsUrdf3Rrr(benchmark::State& state) {
  ForwardDynamics<Urdf3<double>>(state, UrdfTwin("paper/3rrr_urdf.json").robot);
}
void BM_ForwardDynamicsUrdfFiveBar(benchmark::State& state) {
  ForwardDynamics<Urdf2<double>>(state, UrdfTwin("five_bar/five_bar_urdf.json").robot);
}
void BM_ForwardDynamicsUrdfDelta(benchmark::State& state) {
  ForwardDynamics<Urdf3<double>>(state, UrdfTwin("delta/delta_urdf.json").robot);
}
BENCHMARK(BM_ForwardDynamicsUrdf3Rrr);
BENCHMARK(BM_ForwardDynamicsUrdfFiveBar);
BENCHMARK(BM_ForwardDynamicsUrdfDelta);

void BM_ForwardDynamicsAtPose(benchmark::State& state) {
  using Mech = ThreeRrr<double>;
  const ActiveJointModel<Mech> model(Mech::DefaultParams());
  const auto X = Mech::HomePose();
  Vec<double, 3> theta, dtheta = Vec<double, 3>::Constant(0.3), tau = Vec<double, 3>::Constant(0.1);
  model.InverseKinematics(X, &theta);
  typename ActiveJointModel<Mech>::Pose q;
  model.CalcPose(theta, X, &q);
  for (auto _ : state) benchmark::DoNotOptimize(model.CalcForwardDynamics(q, dtheta, tau));
}
BENCHMARK(BM_ForwardDynamicsAtPose);

// The configuration at a task pose by closed-form inverse kinematics (what
// each RK4 stage computes instead of forward kinematics).
void BM_PoseAtTask(benchmark::State& state) {
  using Mech = ThreeRrr<double>;
  const ActiveJointModel<Mech> model(Mech::DefaultParams());
  Vec<double, 3> X = Mech::HomePose();
  X[0] += 0.01;
  typename ActiveJointModel<Mech>::Pose q;
  for (auto _ : state) {
    benchmark::DoNotOptimize(X);
    if (!model.PoseAtTask(X, nullptr, &q)) state.SkipWithError("inverse kinematics failed");
    benchmark::DoNotOptimize(q);
  }
}
BENCHMARK(BM_PoseAtTask);

void BM_Rk4Step(benchmark::State& state) {
  using Mech = ThreeRrr<double>;
  const Scenario sc = PaperScenario();
  const ActiveJointModel<Mech> plant(MakePlantParams(sc.robot, sc.plant));
  Vec<double, 3> X = Mech::HomePose(), theta, dtheta = Vec<double, 3>::Constant(0.1);
  plant.InverseKinematics(X, &theta);
  const Vec<double, 3> tau = Vec<double, 3>::Zero();
  const Vec<double, 3> theta0 = theta;
  ActiveJointModel<Mech>::Pose q0, q;
  plant.CalcPose(theta, X, &q0);
  for (auto _ : state) {
    theta = theta0;
    dtheta = Vec<double, 3>::Constant(0.1);
    q = q0;
    Rk4Step(plant, sc.plant.disturbance, 0.0, 1e-3, tau, &theta, &dtheta, &q);
    benchmark::DoNotOptimize(theta);
  }
}
BENCHMARK(BM_Rk4Step);

// One run of scenario sc's controller `name` per iteration, with `integrator`;
// the counter is the real-time factor, simulated seconds per wall second.
template <class Mech>
void ScenarioRun(benchmark::State& state, Scenario sc, const std::string& name, IntegratorType integrator) {
  sc.sim.integrator = integrator;
  const ActiveJointModel<Mech> model(sc.robot);
  const ActiveJointModel<Mech> plant(MakePlantParams(sc.robot, sc.plant));
  auto controller = MakeController<Mech>(sc.Find(name), model);
  for (auto _ : state) {
    auto run = Simulate(plant, sc.plant, model, controller.get(), sc.trajectory, sc.sim);
    if (!run.ok()) state.SkipWithError(run.message.c_str());
    benchmark::DoNotOptimize(run.samples.back().theta);
  }
  state.counters["realtime_factor"] =
      benchmark::Counter(sc.sim.duration * state.iterations(), benchmark::Counter::kIsRate);
}

// The 7 s paper run with computed torque.
void BM_PaperRunRk4(benchmark::State& state) {
  ScenarioRun<ThreeRrr<double>>(state, PaperScenario(), "computed_torque", IntegratorType::kRk4);
}
void BM_PaperRunCvode(benchmark::State& state) {
  ScenarioRun<ThreeRrr<double>>(state, PaperScenario(), "computed_torque", IntegratorType::kCvode);
}
void BM_PaperRunRk4Urdf(benchmark::State& state) {
  ScenarioRun<Urdf3<double>>(state, UrdfTwin("paper/3rrr_urdf.json"), "computed_torque", IntegratorType::kRk4);
}
BENCHMARK(BM_PaperRunRk4)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PaperRunRk4Urdf)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PaperRunCvode)->Unit(benchmark::kMillisecond);

// One 2.4 s pick-and-place cycle of the Delta (experiments/delta/delta.json:
// the payload picked and dropped, the paper scenario's uncertainty) with FASSMC (125
// rules) at 1 kHz.
Scenario DeltaCycle() {
  Scenario sc = ReadScenario(std::string(FASSMC_SOURCE_DIR) + "/experiments/delta/delta.json");
  sc.sim.duration = 2.4;
  return sc;
}
void BM_DeltaCycleFassmcRk4(benchmark::State& state) {
  ScenarioRun<Delta<double>>(state, DeltaCycle(), "fassmc", IntegratorType::kRk4);
}
void BM_DeltaCycleFassmcCvode(benchmark::State& state) {
  ScenarioRun<Delta<double>>(state, DeltaCycle(), "fassmc", IntegratorType::kCvode);
}
void BM_DeltaCycleFassmcRk4Urdf(benchmark::State& state) {
  Scenario sc = UrdfTwin("delta/delta_urdf.json");
  sc.sim.duration = 2.4;
  ScenarioRun<Urdf3<double>>(state, sc, "fassmc", IntegratorType::kRk4);
}
BENCHMARK(BM_DeltaCycleFassmcRk4)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DeltaCycleFassmcRk4Urdf)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DeltaCycleFassmcCvode)->Unit(benchmark::kMillisecond);

// One FASSMC control step (the model's FK, M_a, C_a, G_a, the fuzzy basis,
// W^T Phi and the adaptation), with 3, 5 or 7 memberships per input: 27, 125
// or 343 rules.
void BM_FassmcStep(benchmark::State& state) {
  using Mech = ThreeRrr<double>;
  const ActiveJointModel<Mech> model(Mech::DefaultParams());
  SlidingModeOptions opt = PaperScenario().Find("fassmc").sliding_mode;
  opt.fuzzy.count = static_cast<int>(state.range(0));
  opt.fuzzy.centers.clear();
  opt.fuzzy.widths.clear();
  opt.Resolve(3);
  SlidingModeController<Mech> ctrl(model, opt);
  ControlInput<Mech> in;
  in.X_d = Mech::HomePose();
  model.InverseKinematics(Vec<double, 3>(in.X_d + Vec<double, 3>(0.002, -0.001, 0.0)), &in.theta);
  model.InverseKinematics(in.X_d, &in.theta_d);
  in.dtheta = Vec<double, 3>(0.1, -0.05, 0.02);
  in.dtheta_d = Vec<double, 3>(0.12, -0.04, 0.0);
  in.ddtheta_d = Vec<double, 3>(0.3, 0.1, -0.2);
  in.dt = 1e-3;
  in.t = 0;
  Vec<double, 3> tau;
  ctrl.Compute(in, &tau);  // the first call solves FK from X_d
  for (auto _ : state) {
    in.theta[0] += 1e-9;  // the next sample, a hair away
    benchmark::DoNotOptimize(ctrl.Compute(in, &tau));
    benchmark::DoNotOptimize(tau);
  }
  state.counters["rules"] = static_cast<double>(ctrl.fuzzy().num_rules());
}
BENCHMARK(BM_FassmcStep)->Arg(3)->Arg(5)->Arg(7);

// The whole paper comparison: five controllers, 7 s each, RK4, one thread.
void BM_PaperComparison(benchmark::State& state) {
  using Mech = ThreeRrr<double>;
  const Scenario sc = PaperScenario();
  const ActiveJointModel<Mech> model(sc.robot);
  const ActiveJointModel<Mech> plant(MakePlantParams(sc.robot, sc.plant));
  for (auto _ : state) {
    for (const ControllerOptions& c : sc.controllers) {
      auto controller = MakeController<Mech>(c, model);
      auto run = Simulate(plant, sc.plant, model, controller.get(), sc.trajectory, sc.sim);
      if (!run.ok()) state.SkipWithError(run.message.c_str());
      benchmark::DoNotOptimize(run.samples.back().theta);
    }
  }
}
BENCHMARK(BM_PaperComparison)->Unit(benchmark::kMillisecond);

// The tuning cost of the paper job for FASSMC (experiments/paper/tuning/fassmc.json):
// one evaluation over its scenarios (2, in parallel on two cores), and the
// cost with its exact gradient for every default tunable (23).
tuning::TuningProblem<MechanismTag<ThreeRrr>> PaperJobProblem(int scenarios) {
  TuningJob job = ReadTuningJob(std::string(FASSMC_SOURCE_DIR) + "/experiments/paper/tuning/fassmc.json");
  job.scenarios.resize(scenarios);
  return tuning::TuningProblem<MechanismTag<ThreeRrr>>(
      job.base.robot, job.base.controller, tuning::MakeTunables(job.base.controller, job.groups, job.bounds),
      job.scenarios, job.cost);
}

void BM_TuningCost(benchmark::State& state) {
  const auto p = PaperJobProblem(static_cast<int>(state.range(0)));
  const auto x = tuning::StartVector(p.tunables());
  std::string why;
  for (auto _ : state) benchmark::DoNotOptimize(p.Cost(x, &why));
  state.counters["evaluations_per_s"] = benchmark::Counter(state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_TuningCost)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_TuningCostAndGradient(benchmark::State& state) {
  const auto p = PaperJobProblem(static_cast<int>(state.range(0)));
  const auto x = tuning::StartVector(p.tunables());
  std::string why;
  std::vector<double> grad;
  for (auto _ : state) benchmark::DoNotOptimize(p.CostAndGradient(x, &grad, &why));
  state.counters["tunables"] = p.dimension();
  state.counters["evaluations_per_s"] = benchmark::Counter(state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_TuningCostAndGradient)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// The gradient of the tuning cost on the 7 s paper scenario, one thread, by
// each method, for jobs of 12 (smc_bl, every gain), 23 (fassmc's default
// groups), 41 (fassmc, every group) and 101 tunables (fassmc with per-joint
// systems of 15 memberships: gains, c, mu, eta and 90 centres and widths).
// `cost_evaluations` is a gradient's time over one cost evaluation measured
// in the same benchmark; `stored_bytes_per_sample` what the adjoint keeps.
tuning::TuningProblem<MechanismTag<ThreeRrr>> GradientJob(int tunables, tuning::GradientMethod method) {
  const bool smc_bl = tunables == 12;
  TuningJob job =
      ReadTuningJob(std::string(FASSMC_SOURCE_DIR) + "/experiments/paper/tuning/" + (smc_bl ? "smc_bl" : "fassmc") + ".json");
  job.scenarios.resize(1);
  ControllerOptions c = job.base.controller;
  if (tunables == 101) {
    c.sliding_mode.fuzzy.structure = FuzzyStructure::kPerJoint;
    c.sliding_mode.fuzzy.count = 15;
    c.sliding_mode.fuzzy.centers.clear();
    c.sliding_mode.fuzzy.widths.clear();
    c.Resolve(3);
  }
  const std::vector<std::string> groups =
      tunables == 23 ? tuning::DefaultTunableGroups(c.name()) : tuning::TunableGroups(c.name());
  tuning::GradientOptions g;
  g.method = method;
  g.fd_step = job.gradient.fd_step;
  return tuning::TuningProblem<MechanismTag<ThreeRrr>>(job.base.robot, c, tuning::MakeTunables(c, groups, job.bounds),
                                                       job.scenarios, job.cost, 1, g);
}

double SecondsOf(const std::function<void()>& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void BM_Gradient(benchmark::State& state, tuning::GradientMethod method) {
  const int n = static_cast<int>(state.range(0));
  const auto p = GradientJob(n, method);
  if (p.dimension() != n) state.SkipWithError("unexpected number of tunables");
  const auto x = tuning::StartVector(p.tunables());
  std::string why;
  // One cost evaluation, the best of three, in this process.
  double cost_s = 1e300;
  for (int r = 0; r < 3; ++r) cost_s = std::min(cost_s, SecondsOf([&] { p.Cost(x, &why); }));
  std::vector<double> grad;
  tuning::AdjointStats stats;
  double total = 0.0;
  for (auto _ : state) {
    total += SecondsOf([&] { p.CostAndGradient(method, x, &grad, &why, &stats); });
    if (!why.empty()) state.SkipWithError(why.c_str());
  }
  state.counters["tunables"] = n;
  state.counters["cost_evaluations"] = total / state.iterations() / cost_s;
  state.counters["cost_ms"] = 1e3 * cost_s;
  if (method == tuning::GradientMethod::kAdjoint) {
    state.counters["stored_bytes_per_sample"] = stats.bytes_per_sample;
    state.counters["stored_MB"] = stats.stored_bytes / 1048576.0;
  }
}
BENCHMARK_CAPTURE(BM_Gradient, adjoint, tuning::GradientMethod::kAdjoint)
    ->Arg(12)->Arg(23)->Arg(41)->Arg(101)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_Gradient, forward, tuning::GradientMethod::kForward)
    ->Arg(12)->Arg(23)->Arg(41)->Arg(101)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);
BENCHMARK_CAPTURE(BM_Gradient, central, tuning::GradientMethod::kCentral)
    ->Arg(12)->Arg(23)->Arg(41)->Arg(101)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

// Identification of a 12 s log of experiments/paper/identification/ along its
// held-out sum of sines, noise-free, every dynamic parameter free, from the
// nominal robot: the simulator's own 1 kHz recording (record.json) by each
// method, and a logger's file (record_robot.json: 500 Hz, 20 %
// jitter, five 50 ms dropouts, 2^17 counts, currents, no velocities),
// written by simulate's writer and read back through identify_robot.json's
// log section as identify reads it; and the excitation design.
struct IdentificationCase {
  RobotParams<double> nominal;
  identification::Recording rec;
  identification::IdentifyOptions opt;
};

// The 12 s run of a scenario of experiments/paper/identification/ along the held-out trajectory.
SimResult<ThreeRrr<double>> TwelveSecondRun(const std::string& scenario, Scenario* sc) {
  const std::string dir = std::string(FASSMC_SOURCE_DIR) + "/experiments/paper/identification/";
  *sc = ReadScenario(dir + scenario);
  ApplyTrajectoryFile(dir + "heldout_trajectory.json", /*duration_given=*/true, sc);
  sc->sim.duration = 12.0;
  using Mech = ThreeRrr<double>;
  const ActiveJointModel<Mech> model(sc->robot), plant(MakePlantParams(sc->robot, sc->plant));
  auto ctrl = MakeController<Mech>(sc->controller, model);
  return Simulate(plant, sc->plant, model, ctrl.get(), sc->trajectory, sc->sim);
}

const IdentificationCase& TwelveSecondLog() {
  static const IdentificationCase c = [] {
    Scenario sc;
    const auto run = TwelveSecondRun("record.json", &sc);
    IdentificationCase out{sc.robot, {}, {}};
    const int n = static_cast<int>(run.samples.size());
    out.rec.theta.resize(n, 3);
    out.rec.dtheta.resize(n, 3);
    out.rec.tau.resize(n, 3);
    for (int k = 0; k < n; ++k) {
      out.rec.t.push_back(run.samples[k].t);
      out.rec.theta.row(k) = run.samples[k].theta.transpose();
      out.rec.dtheta.row(k) = run.samples[k].dtheta.transpose();
      out.rec.tau.row(k) = run.samples[k].tau.transpose();
    }
    return out;
  }();
  return c;
}

const IdentificationCase& TwelveSecondLoggerFile() {
  static const IdentificationCase c = [] {
    Scenario sc;
    const auto run = TwelveSecondRun("record_robot.json", &sc);
    const std::string csv = std::filesystem::temp_directory_path() / "fassmc_bench_logger.csv";
    {
      using Mech = ThreeRrr<double>;
      const ActiveJointModel<Mech> model(sc.robot);
      RunFileOptions files_opt;
      files_opt.recording = csv;
      files_opt.recording_options = sc.recording;
      files_opt.control_rate_hz = sc.sim.control_rate_hz;
      RunFiles<Mech> files(files_opt, *MakeController<Mech>(sc.controller, model));
      for (const auto& s : run.samples) files.Add(s);
      files.Finish();
    }
    IdentificationCase out{sc.robot, {}, ReadIdentifyConfig(std::string(FASSMC_SOURCE_DIR) +
                                                            "/experiments/paper/identification/identify_robot.json")};
    out.rec = ReadRecording(csv, 3, &*out.opt.log);
    std::filesystem::remove(csv);
    return out;
  }();
  return c;
}

void Identify(benchmark::State& state, const IdentificationCase& c, identification::Method method) {
  identification::IdentifyOptions opt = c.opt;
  opt.method = method;
  int iterations = 0;
  for (auto _ : state) {
    const auto r = identification::Identify(c.nominal, c.rec, opt);
    iterations = r.iterations;
    benchmark::DoNotOptimize(r.final_cost);
  }
  state.counters["samples"] = c.rec.num_samples();
  state.counters["solver_iterations"] = iterations;
}

void BM_IdentifyEquationError(benchmark::State& state) {
  Identify(state, TwelveSecondLog(), identification::Method::kEquationError);
}
void BM_IdentifyOutputError(benchmark::State& state) {
  Identify(state, TwelveSecondLog(), identification::Method::kOutputError);
}
void BM_IdentifyLoggerFile(benchmark::State& state) {
  Identify(state, TwelveSecondLoggerFile(), identification::Method::kEquationError);
}
BENCHMARK(BM_IdentifyEquationError)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_IdentifyLoggerFile)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_IdentifyOutputError)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

void BM_ExcitationDesign(benchmark::State& state) {
  const RobotParams<double> robot = ThreeRrr<double>::DefaultParams();
  identification::ExcitationOptions opt;
  opt.max_evaluations = static_cast<int>(state.range(0));
  int evaluations = 0;
  double condition = 0;
  for (auto _ : state) {
    const auto r = identification::DesignExcitation(robot, opt);
    evaluations = r.evaluations;
    condition = r.condition;
  }
  state.counters["evaluations"] = evaluations;
  state.counters["condition"] = condition;
}
BENCHMARK(BM_ExcitationDesign)->Arg(800)->Arg(2000)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

}  // namespace
}  // namespace fassmc

BENCHMARK_MAIN();
