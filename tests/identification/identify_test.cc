#include "identification/identify.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "identification_fixture.h"
#include "models/mechanisms/delta.h"
#include "models/mechanisms/three_rrr.h"

namespace fassmc::identification {
namespace {

using fassmc::testing::kNominal;
using fassmc::testing::kTrue;
using fassmc::testing::RelErr;
using fassmc::testing::LumpedOf;
using fassmc::testing::NoiseLevels;
using fassmc::testing::Record;
using fassmc::testing::TestTrajectory;
using fassmc::testing::TruePlant;
using Mech = ThreeRrr<double>;

const ParameterResult& Param(const IdentifyResult& r, const std::string& name) {
  for (const auto& p : r.params) {
    if (p.name == name) return p;
  }
  ADD_FAILURE() << "no parameter " << name;
  return r.params.front();
}

// The parameters that are individually identifiable in a horizontal plane
// when m1, r1, m2 and r2 are known (see LumpedOf): I1 carries the active
// link's lumped inertia, I2 the passive link's coupling, m_p and I_p the
// platform's lumped mass and inertia.
const std::vector<std::string> kIdentifiable{"I1", "I2", "m_p", "I_p", "b_v", "f_c"};

// The robot file of a test: the true values where the parameter is not
// identified, the nominal ones (the initial guess) where it is.
RobotParams<double> InitialGuess() {
  RobotParams<double> p = kTrue;
  RobotParams<double> nominal = kNominal;
  for (const auto& name : kIdentifiable) *FindScalarField(&p, name) = *FindScalarField(&nominal, name);
  return p;
}

TEST(IdentifyTest, NoiseFreeLogRecoversTheIdentifiableParametersTo0p1Percent) {
  const Recording rec = Record<Mech>(kNominal, kTrue, TestTrajectory(0), 8.0);
  IdentifyOptions opt;
  opt.free = kIdentifiable;
  const IdentifyResult r = Identify(InitialGuess(), rec, opt);
  EXPECT_EQ(r.before.rank, 6);
  EXPECT_EQ(r.termination, Termination::kConverged) << r.termination_message;
  RobotParams<double> truth = kTrue;
  for (const auto& name : kIdentifiable) {
    const ParameterResult& p = Param(r, name);
    EXPECT_EQ(p.status, ParamStatus::kIdentified) << name;
    EXPECT_LT(RelErr(p.value, *FindScalarField(&truth, name)), 1e-3)
        << name << ": " << p.value << " against " << *FindScalarField(&truth, name);
    EXPECT_GT(p.std_error, 0.0) << name;
  }
  for (double r2 : r.fit.r_squared) EXPECT_GT(r2, 0.9999);
}

TEST(IdentifyTest, AnIterationLimitIsReportedAsSuch) {
  const Recording rec = Record<Mech>(kNominal, kTrue, TestTrajectory(0), 4.0);
  IdentifyOptions opt;
  opt.free = kIdentifiable;
  opt.max_iterations = 1;
  const IdentifyResult r = Identify(InitialGuess(), rec, opt);
  EXPECT_EQ(r.termination, Termination::kNoConvergence) << r.termination_message;
  EXPECT_STREQ(EnumName(r.termination), "iteration limit");
}

TEST(IdentifyTest, AllParametersFreeFindsRankSixAndReportsTheRest) {
  const Recording rec = Record<Mech>(kNominal, kTrue, TestTrajectory(0), 8.0);
  const IdentifyResult r = Identify(kNominal, rec, IdentifyOptions{});
  // Ten free parameters, six combinations reach the torques in a horizontal plane.
  EXPECT_EQ(r.before.rank, 6);
  EXPECT_EQ(r.before.base.size(), 6u);
  // Four are reported as not identifiable, with no standard error and a
  // warning each. (From the nominal guess, I2 would have to go negative to
  // carry the passive link's coupling, so m2 carries it and I2 is held.)
  int not_identifiable = 0;
  for (const ParameterResult& p : r.params) {
    if (p.status != ParamStatus::kNotIdentifiable) continue;
    ++not_identifiable;
    EXPECT_LT(p.std_error, 0.0) << p.name << " must not get a confident standard error";
    EXPECT_EQ(p.value, p.initial) << p.name << " must stay at its prior";
    bool warned = false;
    for (const auto& w : r.warnings) warned = warned || w.rfind(p.name + " is not identifiable", 0) == 0;
    EXPECT_TRUE(warned) << p.name;
  }
  EXPECT_EQ(not_identifiable, 4);
  for (const char* name : {"m1", "r1", "r2"}) EXPECT_EQ(Param(r, name).status, ParamStatus::kNotIdentifiable) << name;
  // The identified robot is physical (positive masses, non-negative inertias).
  EXPECT_NO_THROW(ValidateRobotParams(r.robot, 3));
  // What is determined is recovered: the lumped inertias and the rest.
  const auto got = LumpedOf(r.robot), want = LumpedOf(kTrue);
  EXPECT_LT(RelErr(got.active, want.active), 1e-3);
  EXPECT_LT(RelErr(got.coupling, want.coupling), 1e-3);
  EXPECT_LT(RelErr(got.platform_mass, want.platform_mass), 1e-3);
  EXPECT_LT(RelErr(got.platform_inertia, want.platform_inertia), 1e-3);
  for (const char* name : {"b_v", "f_c"}) {
    RobotParams<double> truth = kTrue;
    EXPECT_LT(RelErr(Param(r, name).value, *FindScalarField(&truth, name)), 1e-3) << name;
  }
}

TEST(IdentifyTest, GravityMakesTheFirstMomentsIdentifiable) {
  // In a vertical plane G_a adds the first moment of the active link with
  // what the passive link hangs at B: rank 7.
  RobotParams<double> nominal = kNominal, truth = kTrue;
  nominal.gravity = {0.0, -9.81};
  truth.gravity = nominal.gravity;
  const Recording rec = Record<Mech>(nominal, truth, TestTrajectory(0), 6.0);
  const IdentifyResult r = Identify(nominal, rec, IdentifyOptions{});
  EXPECT_EQ(r.before.rank, 7);
}

// The Delta: every parameter free from the nominal robot, on a log whose
// every parameter is moved. Rank 6 (four inertial combinations, b_v, f_c),
// each recovered to 0.1 % on a clean log and 2 % on a noisy one.
void ExpectDeltaCombinations(const IdentifyResult& r, double tolerance) {
  const RobotParams<double> truth = testing::TrueDelta();
  EXPECT_EQ(r.before.rank, 6);
  EXPECT_EQ(Param(r, "I_p").status, ParamStatus::kNotIdentifiable);
  const auto got = testing::DeltaLumpedOf(r.robot), want = testing::DeltaLumpedOf(truth);
  EXPECT_LT(RelErr(got.arm_inertia, want.arm_inertia), tolerance) << got.arm_inertia << " against " << want.arm_inertia;
  EXPECT_LT(RelErr(got.arm_moment, want.arm_moment), tolerance) << got.arm_moment << " against " << want.arm_moment;
  EXPECT_LT(RelErr(got.platform_weight, want.platform_weight), tolerance)
      << got.platform_weight << " against " << want.platform_weight;
  EXPECT_LT(RelErr(got.coupling, want.coupling), tolerance) << got.coupling << " against " << want.coupling;
  EXPECT_LT(RelErr(Param(r, "b_v").value, truth.b_v), tolerance);
  EXPECT_LT(RelErr(Param(r, "f_c").value, truth.f_c), tolerance);
  // The check can fail: the nominal robot is off in every combination.
  const auto nominal = testing::DeltaLumpedOf(Delta<double>::DefaultParams());
  EXPECT_GT(RelErr(nominal.arm_inertia, want.arm_inertia), 5 * tolerance);
  EXPECT_GT(RelErr(nominal.coupling, want.coupling), 5 * tolerance);
}

TEST(IdentifyTest, DeltaLogWithEveryParameterMovedGivesRankSixAndItsCombinations) {
  const RobotParams<double> nominal = Delta<double>::DefaultParams();
  const Recording rec = Record<Delta<double>>(nominal, testing::TrueDelta(), testing::DeltaTrajectory(0), 8.0);
  const IdentifyResult r = Identify(nominal, rec, IdentifyOptions{});
  EXPECT_EQ(r.termination, Termination::kConverged) << r.termination_message;
  ExpectDeltaCombinations(r, 1e-3);
  EXPECT_NO_THROW(ValidateRobotParams(r.robot, 3));
}

TEST(IdentifyTest, NoisyDeltaLogRecoversItsCombinationsTo2Percent) {
  const RobotParams<double> nominal = Delta<double>::DefaultParams();
  const Recording rec = Record<Delta<double>>(nominal, testing::TrueDelta(), testing::DeltaTrajectory(0), 12.0,
                                              NoiseLevels{2e-4, 2e-3, 5e-3}, 13);
  IdentifyOptions opt;
  opt.preprocess.state_cutoff_hz = 20 * opt.preprocess.cutoff_hz;
  ExpectDeltaCombinations(Identify(nominal, rec, opt), 0.02);
}

TEST(IdentifyTest, NoisyLogRecoversTo2PercentAndPredictsAHeldOutLogNearTheNoiseFloor) {
  const NoiseLevels noise{2e-4, 2e-3, 5e-3};
  const Recording rec = Record<Mech>(kNominal, kTrue, TestTrajectory(0), 12.0, noise, 11);
  IdentifyOptions opt;
  opt.free = kIdentifiable;
  // Noisy velocities: the states are filtered too, 20 times above the torque filter.
  opt.preprocess.state_cutoff_hz = 20 * opt.preprocess.cutoff_hz;
  const IdentifyResult r = Identify(InitialGuess(), rec, opt);
  RobotParams<double> truth = kTrue;
  for (const auto& name : kIdentifiable) {
    EXPECT_LT(RelErr(Param(r, name).value, *FindScalarField(&truth, name)), 0.02)
        << name << ": " << Param(r, name).value << " against " << *FindScalarField(&truth, name);
  }
  // The held-out log: the identified model's torque error is within 20 % of
  // the floor, the error of the true parameters through the same preprocessing.
  const Recording held_out = Record<Mech>(kNominal, kTrue, TestTrajectory(1), 8.0, noise, 12);
  const TorqueFit ident = PredictTorques(r.robot, held_out, opt.preprocess);
  const TorqueFit floor = PredictTorques(kTrue, held_out, opt.preprocess);
  const TorqueFit nominal = PredictTorques(kNominal, held_out, opt.preprocess);
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(ident.rms_error[i], 1.2 * floor.rms_error[i]) << "joint " << i + 1;
    EXPECT_GT(nominal.rms_error[i], 2.0 * floor.rms_error[i]) << "the check must be able to fail";
  }
}

// Output error in 0.1 s windows on `rec`, the six parameters within 0.5 %.
IdentifyResult OutputErrorWithinHalfAPercent(const Recording& rec) {
  IdentifyOptions opt;
  opt.method = Method::kOutputError;
  opt.free = kIdentifiable;
  opt.window_s = 0.1;
  const IdentifyResult r = Identify(InitialGuess(), rec, opt);
  RobotParams<double> truth = kTrue;
  for (const auto& name : kIdentifiable) {
    EXPECT_LT(RelErr(Param(r, name).value, *FindScalarField(&truth, name)), 5e-3)
        << name << ": " << Param(r, name).value << " against " << *FindScalarField(&truth, name);
  }
  return r;
}

TEST(IdentifyTest, OutputErrorByMultipleShootingRecoversTheParameters) {
  const IdentifyResult r = OutputErrorWithinHalfAPercent(Record<Mech>(kNominal, kTrue, TestTrajectory(0), 3.0));
  EXPECT_GT(r.num_windows, 20);
}

// A positions-only log with a 50 ms dropout: output error fits the angles
// alone (initial velocities from differences, then free), with no window
// across the gap (a window stepping over it would miss the angles after it
// by the 50 ms of motion), and still recovers the parameters.
TEST(IdentifyTest, OutputErrorFitsAnglesOnlyAndNeverAcrossAGap) {
  const Recording full = Record<Mech>(kNominal, kTrue, TestTrajectory(0), 3.0);
  Recording rec;
  rec.theta.resize(full.num_samples(), 3);
  rec.tau.resize(full.num_samples(), 3);
  int m = 0;
  for (int k = 0; k < full.num_samples(); ++k) {
    if (full.t[k] > 1.5 && full.t[k] < 1.55) continue;  // the dropout
    rec.t.push_back(full.t[k]);
    rec.lines.push_back(k + 2);
    rec.theta.row(m) = full.theta.row(k);
    rec.tau.row(m) = full.tau.row(k);
    ++m;
  }
  rec.theta.conservativeResize(m, 3);
  rec.tau.conservativeResize(m, 3);
  ASSERT_FALSE(rec.has_velocity());
  const IdentifyResult r = OutputErrorWithinHalfAPercent(rec);
  // 1.5 s and 1.45 s in 0.1 s windows (the second's 50 ms remainder its own).
  EXPECT_EQ(r.num_windows, 15 + 15);
  ASSERT_EQ(r.gaps.size(), 1u);
  EXPECT_TRUE(r.gaps[0].split);
}

TEST(IdentifyTest, ARobustLossResistsTorqueOutliers) {
  // Torque spikes of 2 N m on one sample in fifty, on a clean log.
  Recording rec = Record<Mech>(kNominal, kTrue, TestTrajectory(0), 8.0);
  for (int k = 500; k < rec.num_samples(); k += 50) rec.tau(k, k % 3) += 2.0;
  IdentifyOptions opt;
  opt.free = kIdentifiable;
  opt.preprocess.cutoff_hz = 0;  // unfiltered, so a spike stays on its row
  auto worst = [&](const IdentifyResult& r) {
    double w = 0;
    RobotParams<double> truth = kTrue;
    for (const auto& name : kIdentifiable) w = std::max(w, RelErr(Param(r, name).value, *FindScalarField(&truth, name)));
    return w;
  };
  const double plain = worst(Identify(InitialGuess(), rec, opt));
  opt.loss = Loss::kCauchy;
  opt.loss_scale = 0.01;
  const double robust = worst(Identify(InitialGuess(), rec, opt));
  EXPECT_LT(robust, 0.01);
  EXPECT_LT(robust, 0.2 * plain) << "plain " << plain << ", robust " << robust;
}

TEST(IdentifyTest, APriorPullsAPoorlyDeterminedParameterTowardsTheRobotFile) {
  // A short, noisy log; a tight prior on I_p keeps it near the robot file's value.
  const Recording rec = Record<Mech>(kNominal, kTrue, TestTrajectory(0), 4.0, NoiseLevels{2e-4, 2e-3, 5e-3}, 5);
  IdentifyOptions opt;
  opt.free = kIdentifiable;
  const IdentifyResult free_fit = Identify(InitialGuess(), rec, opt);
  opt.prior_std["I_p"] = 1e-5;
  const IdentifyResult with_prior = Identify(InitialGuess(), rec, opt);
  const double prior = kNominal.I_p;
  EXPECT_LT(std::abs(Param(with_prior, "I_p").value - prior), 0.2 * std::abs(Param(free_fit, "I_p").value - prior));
}

}  // namespace
}  // namespace fassmc::identification
