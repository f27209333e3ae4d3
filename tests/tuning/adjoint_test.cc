// The discrete adjoint: its gradient equals the forward-mode (Jet) gradient
// to rounding and central differences to the gradient check's tolerance, for
// every tunable of fassmc (41) and smc_bl (12) on the 7 s paper scenario and
// on a two-scenario job with the smooth worst case; checkpointing changes
// nothing; a wrong stage derivative is caught.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "io/scenario.h"
#include "io/tuning_config.h"
#include "models/registry.h"
#include "tuning/gradcheck.h"
#include "tuning/problem.h"

namespace fassmc {
namespace {

using Problem = tuning::TuningProblem<MechanismTag<ThreeRrr>>;
using tuning::GradientMethod;

TuningJob EveryTunableJob(const std::string& name) {
  TuningJob job = ReadTuningJob(std::string(FASSMC_SOURCE_DIR) + "/experiments/paper/tuning/" + name + ".json");
  job.groups = tuning::TunableGroups(job.base.controller.name());  // every tunable
  return job;
}

Problem MakeAdjointProblem(const TuningJob& job, tuning::GradientOptions g = {}) {
  return Problem(job.base.robot, job.base.controller, tuning::MakeTunables(job.base.controller, job.groups, job.bounds),
                 job.scenarios, job.cost, 0, g);
}

std::vector<double> Gradient(const Problem& p, GradientMethod m, tuning::AdjointStats* stats = nullptr) {
  std::vector<double> grad;
  std::string why;
  p.CostAndGradient(m, tuning::StartVector(p.tunables()), &grad, &why, stats);
  EXPECT_TRUE(why.empty()) << why;
  return grad;
}

// max_k |a_k - b_k| / max(|a_k|, |b_k|), components below 1e-14 |a|_inf
// counting as agreement.
double MaxRelative(const std::vector<double>& a, const std::vector<double>& b) {
  double scale = 0.0;
  for (double v : a) scale = std::max(scale, std::abs(v));
  double worst = 0.0;
  for (size_t k = 0; k < a.size(); ++k) {
    const double m = std::max({std::abs(a[k]), std::abs(b[k]), 1e-14 * scale});
    if (m > 0) worst = std::max(worst, std::abs(a[k] - b[k]) / m);
  }
  return worst;
}

// To rounding: what two exact derivatives of the same computation share.
constexpr double kForwardTolerance = 1e-9;
constexpr double kCentralTolerance = 1e-6;

// Every tunable of fassmc (41) and smc_bl (12), 7 s paper scenario (central
// differences for the same are in tuning_test: the adjoint is the default).
TEST(AdjointTest, EqualsForwardModeOnThePaperScenario) {
  for (const std::string name : {"fassmc", "smc_bl"}) {
    TuningJob job = EveryTunableJob(name);
    job.scenarios.resize(1);
    const Problem p = MakeAdjointProblem(job);
    EXPECT_EQ(p.dimension(), name == "fassmc" ? 41 : 12);
    const std::vector<double> adjoint = Gradient(p, GradientMethod::kAdjoint);
    const std::vector<double> forward = Gradient(p, GradientMethod::kForward);
    EXPECT_LT(MaxRelative(adjoint, forward), kForwardTolerance) << name;
  }
}

// Two scenarios (the paper plant and the payload) combined by the smooth
// worst case: the aggregate's weights enter the gradient too.
TEST(AdjointTest, EqualsForwardModeAndCentralDifferencesOnTheSmoothWorstCase) {
  TuningJob job = EveryTunableJob("fassmc");
  ASSERT_EQ(job.scenarios.size(), 2u);
  job.cost.aggregate = tuning::CostAggregate::kLogSumExp;
  job.cost.temperature = 0.5;
  const Problem p = MakeAdjointProblem(job);
  const std::vector<double> adjoint = Gradient(p, GradientMethod::kAdjoint);
  EXPECT_LT(MaxRelative(adjoint, Gradient(p, GradientMethod::kForward)), kForwardTolerance);
  const auto central = tuning::CalcCentralDifferences(
      [&](const std::vector<double>& x) {
        std::string why;
        return p.Cost(x, &why);
      },
      tuning::StartVector(p.tunables()), job.gradient.fd_step);
  EXPECT_LT(tuning::CompareGradients(adjoint, central).max_rel_error, kCentralTolerance);
}

// What the paper job leaves out: measurement noise (replayed from the
// stored draws), a torque limit that clips (zero derivative where it does),
// two RK4 substeps per period.
TEST(AdjointTest, EqualsForwardModeWithNoiseATorqueLimitAndSubsteps) {
  TuningJob job = EveryTunableJob("smc_bl");
  job.scenarios.resize(1);
  tuning::TuningScenario& sc = job.scenarios[0];
  sc.sim.duration = 2.0;
  sc.sim.rk4_substeps = 2;
  sc.plant.noise.theta_std = 1e-4;
  sc.plant.noise.dtheta_std = 1e-3;
  sc.plant.noise.seed = 3;
  sc.plant.torque_limit = 20.0;  // below smc_bl's first peaks (about 45 N m)
  const Problem p = MakeAdjointProblem(job);
  EXPECT_LT(MaxRelative(Gradient(p, GradientMethod::kAdjoint), Gradient(p, GradientMethod::kForward)),
            kForwardTolerance);
}

// fassmc's other fuzzy systems: per-joint triangular memberships (the
// weights' hand-written blocks with one basis per column), with leakage and
// a projection bound that acts (both recorded on the tape as usual).
TEST(AdjointTest, EqualsForwardModeWithPerJointTriangularMembershipsLeakageAndAProjection) {
  TuningJob job = EveryTunableJob("fassmc");
  job.scenarios.resize(1);
  job.scenarios[0].sim.duration = 2.0;
  FuzzyOptions& f = job.base.controller.sliding_mode.fuzzy;
  f.structure = FuzzyStructure::kPerJoint;
  f.membership = MembershipType::kTriangular;
  f.count = 7;
  f.centers.clear();
  f.widths.clear();
  job.base.controller.sliding_mode.leakage = 0.05;
  job.base.controller.sliding_mode.w_max = 2.0;
  job.base.controller.Resolve(3);
  const Problem p = MakeAdjointProblem(job);
  EXPECT_EQ(p.dimension(), 41 - 30 + 2 * 21);  // gains, then 21 centres and 21 widths per joint systems
  // The bound acts: without it the run differs.
  TuningJob unbounded = job;
  unbounded.base.controller.sliding_mode.w_max = 0.0;
  std::string why;
  const double cost = p.Cost(tuning::StartVector(p.tunables()), &why);
  EXPECT_NE(cost, MakeAdjointProblem(unbounded).Cost(tuning::StartVector(p.tunables()), &why));
  const std::vector<double> adjoint = Gradient(p, GradientMethod::kAdjoint);
  EXPECT_LT(MaxRelative(adjoint, Gradient(p, GradientMethod::kForward)), kForwardTolerance);
}

// A payload picked and dropped: each period's step uses the plant of its sample.
TEST(AdjointTest, EqualsForwardModeWithPayloadEvents) {
  TuningJob job = EveryTunableJob("smc_bl");
  job.scenarios.resize(1);
  job.scenarios[0].sim.duration = 2.0;
  job.scenarios[0].plant.payload_events = {{0.5, 0.4}, {1.5, 0.0}};
  const Problem p = MakeAdjointProblem(job);
  std::string why;
  TuningJob plain = job;
  plain.scenarios[0].plant.payload_events.clear();
  EXPECT_NE(p.Cost(tuning::StartVector(p.tunables()), &why), MakeAdjointProblem(plain).Cost(tuning::StartVector(p.tunables()), &why));
  EXPECT_LT(MaxRelative(Gradient(p, GradientMethod::kAdjoint), Gradient(p, GradientMethod::kForward)),
            kForwardTolerance);
}

// The other mechanism: the five-bar (a point platform, 2 joints), fassmc.
TEST(AdjointTest, EqualsForwardModeOnTheFiveBar) {
  using FiveBarProblem = tuning::TuningProblem<MechanismTag<FiveBar>>;
  const Scenario base = ReadScenario(std::string(FASSMC_SOURCE_DIR) + "/experiments/five_bar/five_bar.json");
  const ControllerOptions c = base.Find("fassmc");
  tuning::TuningScenario sc{"five_bar", MakePlantParams(base.robot, base.plant), base.plant, base.trajectory, base.sim};
  sc.sim.duration = 2.0;
  const FiveBarProblem p(base.robot, c, tuning::MakeTunables(c, tuning::TunableGroups("fassmc"), {}), {sc},
                         tuning::CostOptions());
  std::vector<double> adjoint, forward;
  std::string why;
  const std::vector<double> x = tuning::StartVector(p.tunables());
  p.CostAndGradient(GradientMethod::kAdjoint, x, &adjoint, &why);
  ASSERT_TRUE(why.empty()) << why;
  p.CostAndGradient(GradientMethod::kForward, x, &forward, &why);
  EXPECT_EQ(adjoint.size(), p.tunables().size());
  EXPECT_LT(MaxRelative(adjoint, forward), kForwardTolerance);
}

// Under a memory bound the sweep recomputes segments from checkpoints: the
// same gradient to the last bit, and it kept no more than the bound.
TEST(AdjointTest, CheckpointingKeepsWithinTheBoundAndChangesNothing) {
  TuningJob job = EveryTunableJob("smc_bl");
  job.scenarios.resize(1);
  tuning::AdjointStats all, bounded;
  const std::vector<double> whole = Gradient(MakeAdjointProblem(job), GradientMethod::kAdjoint, &all);
  tuning::GradientOptions g;
  g.max_memory_mb = 0.5;
  const std::vector<double> segmented = Gradient(MakeAdjointProblem(job, g), GradientMethod::kAdjoint, &bounded);
  EXPECT_EQ(all.segments, 1);
  EXPECT_GT(bounded.segments, 1);
  EXPECT_EQ(all.samples, 7001);
  EXPECT_DOUBLE_EQ(all.stored_bytes, all.bytes_per_sample * all.samples);
  EXPECT_LE(bounded.stored_bytes, 0.5 * 1024 * 1024);
  EXPECT_EQ(whole, segmented);
}

// The 7 s FASSMC paper run with 125 rules keeps under 50 MB.
TEST(AdjointTest, ThePaperRunWith125RulesKeepsUnder50MB) {
  TuningJob job = EveryTunableJob("fassmc");
  job.scenarios.resize(1);
  tuning::AdjointStats stats;
  Gradient(MakeAdjointProblem(job), GradientMethod::kAdjoint, &stats);
  EXPECT_EQ(stats.segments, 1);
  EXPECT_LT(stats.stored_bytes, 50.0 * 1024 * 1024);
  // z_k: theta, dtheta, X, the previous torque and its flag, the integrals,
  // W (125 x 3) and the model pose tracker; then the noise.
  EXPECT_EQ(stats.state_size, 3 + 3 + 3 + 3 + 1 + 3 + 375 + 7 + 6);
}

// A derivative made wrong in one stage by a tenth of a percent: the
// comparison with forward mode fails. (Measure records only the singularity
// measures, which the cost never reads, and HoldAndLimit records nothing
// within the limit: they have no derivative to get wrong here.)
TEST(AdjointTest, AWrongStageDerivativeFailsTheCheck) {
  TuningJob job = EveryTunableJob("smc_bl");
  job.scenarios.resize(1);
  const std::vector<double> forward = Gradient(MakeAdjointProblem(job), GradientMethod::kForward);
  for (const auto stage : {tuning::AdjointStage::kControl, tuning::AdjointStage::kCost, tuning::AdjointStage::kAdvance}) {
    tuning::GradientOptions g;
    g.fault = {stage, 1.001};
    const std::vector<double> wrong = Gradient(MakeAdjointProblem(job, g), GradientMethod::kAdjoint);
    EXPECT_GT(MaxRelative(wrong, forward), 1e3 * kForwardTolerance) << static_cast<int>(stage);
  }
}

}  // namespace
}  // namespace fassmc
