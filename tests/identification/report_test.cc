// The report: every parameter's status and standard error, the base
// parameters with their formulas, the torque fit and its warnings.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "identification/internal.h"

namespace fassmc::identification {
namespace {

using internal::kNumMechanismParams;
using internal::ParamIndex;
using internal::ParamVector;

bool Warned(const std::vector<std::string>& warnings, const std::string& start) {
  for (const auto& w : warnings) {
    if (w.rfind(start, 0) == 0) return true;
  }
  return false;
}

// Free: I1, I2, m1, r1, f_c; I1, I2 and f_c varied, m1 and r1 held (r1
// demoted to stay within its bounds); f_c ends at its lower bound 0.
struct Solved {
  internal::Selection sel;
  internal::SolveSetup setup;
  ParamVector p = ParamVector(kNumMechanismParams);
  internal::SolveReport report;

  Solved() {
    setup.names = DynamicParamNames();
    setup.initial.resize(kNumMechanismParams);
    setup.lower.resize(kNumMechanismParams);
    setup.upper.resize(kNumMechanismParams);
    sel.free = {"m1", "r1", "I1", "I2", "f_c"};
    sel.analysis.dependent = {"m1", "r1"};
    sel.demoted = {"r1"};
    for (int k = 0; k < kNumMechanismParams; ++k) {
      setup.initial[k] = p[k] = 0.1 * (k + 1);
      setup.upper[k] = std::numeric_limits<double>::infinity();
    }
    setup.vary = {ParamIndex("I1"), ParamIndex("I2"), ParamIndex("f_c")};
    p[ParamIndex("I1")] = 0.5;
    p[ParamIndex("I2")] = 0.01;
    p[ParamIndex("f_c")] = 0.0;
    report.num_residuals = 103;
    report.final_cost = 2.0;  // sigma^2 = 2 cost / (103 - 3) = 0.04
    report.covariance = Eigen::MatrixXd::Identity(kNumMechanismParams, kNumMechanismParams);
    report.covariance(ParamIndex("I1"), ParamIndex("I1")) = 0.01;
  }
};

TEST(ReportTest, EveryParameterGetsItsStatusAndStandardError) {
  const Solved s;
  std::vector<std::string> warnings;
  const std::vector<ParameterResult> r = internal::ParameterResults(s.sel, s.setup, s.p, s.report, &warnings);
  ASSERT_EQ(r.size(), static_cast<size_t>(kNumMechanismParams));
  const ParameterResult& i1 = r[ParamIndex("I1")];
  EXPECT_EQ(i1.status, ParamStatus::kIdentified);
  EXPECT_DOUBLE_EQ(i1.std_error, std::sqrt(0.04 * 0.01));
  EXPECT_EQ(i1.value, 0.5);
  EXPECT_EQ(i1.initial, s.setup.initial[ParamIndex("I1")]);
  // I2's standard error 0.2 exceeds a tenth of its value.
  EXPECT_EQ(r[ParamIndex("I2")].status, ParamStatus::kIdentified);
  EXPECT_TRUE(Warned(warnings, "I2 is poorly determined"));
  EXPECT_FALSE(Warned(warnings, "I1 is poorly determined"));
  EXPECT_EQ(r[ParamIndex("f_c")].status, ParamStatus::kAtBound);
  EXPECT_LT(r[ParamIndex("f_c")].std_error, 0.0);
  EXPECT_TRUE(Warned(warnings, "f_c ended at its bound"));
  EXPECT_EQ(r[ParamIndex("m1")].status, ParamStatus::kNotIdentifiable);
  EXPECT_EQ(r[ParamIndex("m1")].note.rfind("the data do not determine it", 0), 0u);
  EXPECT_EQ(r[ParamIndex("r1")].status, ParamStatus::kNotIdentifiable);
  EXPECT_EQ(r[ParamIndex("r1")].note.rfind("could carry a combination", 0), 0u);
  EXPECT_LT(r[ParamIndex("r1")].std_error, 0.0);
  EXPECT_EQ(r[ParamIndex("m2")].status, ParamStatus::kFixed);
  EXPECT_EQ(warnings.size(), 2u);
}

TEST(ReportTest, BaseParametersAddWhatTheDependentOnesCarry) {
  const Solved s;
  // m1 reaches the torques as 0.5 I1 - 2 I2, r1 not at all.
  Eigen::MatrixXd dtau = Eigen::MatrixXd::Zero(4, kNumMechanismParams);
  dtau.col(ParamIndex("I1")) << 1, 0, 2, 1;
  dtau.col(ParamIndex("I2")) << 0, 1, 1, -1;
  dtau.col(ParamIndex("f_c")) << 1, 1, 0, 0;
  dtau.col(ParamIndex("m1")) = 0.5 * dtau.col(ParamIndex("I1")) - 2.0 * dtau.col(ParamIndex("I2"));
  std::vector<std::string> warnings;
  const std::vector<ParameterResult> params = internal::ParameterResults(s.sel, s.setup, s.p, s.report, &warnings);
  warnings.clear();
  const std::vector<BaseParameter> base = internal::BaseParameters(dtau, s.sel, s.setup, s.p, params, &warnings);
  ASSERT_EQ(base.size(), 3u);
  EXPECT_EQ(base[0].name, "I1");
  EXPECT_EQ(base[0].Formula(), "I1 + 0.5 m1");
  EXPECT_NEAR(base[0].value, 0.5 + 0.5 * s.p[ParamIndex("m1")], 1e-12);
  EXPECT_EQ(base[0].std_error, params[ParamIndex("I1")].std_error);
  EXPECT_EQ(base[1].Formula(), "I2 - 2 m1");
  EXPECT_EQ(base[2].Formula(), "f_c");
  EXPECT_EQ(base[2].value, 0.0);
  ASSERT_EQ(warnings.size(), 2u);
  EXPECT_EQ(warnings[0].rfind("m1 is not identifiable from this log (it reaches the torques only through I1, I2)", 0),
            0u)
      << warnings[0];
  EXPECT_EQ(warnings[1].rfind("r1 does not reach the torques at all", 0), 0u) << warnings[1];
}

TEST(ReportTest, TheTorqueFitAndItsWarnings) {
  PreparedData prepared;
  prepared.t = {0.0, 0.1, 0.2, 0.3};
  prepared.rows = {1, 3};
  Eigen::MatrixXd measured(2, 2), model(2, 2);
  measured << 1, 2, -1, 4;
  model << 1, 3, -1, 3;
  IdentifyResult res;
  res.fit = internal::CompareTorques(measured, model, prepared);
  EXPECT_EQ(res.fit.t, (std::vector<double>{0.1, 0.3}));
  EXPECT_EQ(res.fit.num_samples, 2);
  EXPECT_EQ(res.fit.rms_error[0], 0.0);
  EXPECT_EQ(res.fit.r_squared[0], 1.0);
  EXPECT_DOUBLE_EQ(res.fit.rms_error[1], 1.0);
  EXPECT_DOUBLE_EQ(res.fit.rms_torque[1], std::sqrt(10.0));
  EXPECT_DOUBLE_EQ(res.fit.r_squared[1], 0.0);  // SSE 2 against SST 2
  res.before.rank = 6;
  res.after.rank = 6;
  internal::AddFitWarnings(&res);
  ASSERT_EQ(res.warnings.size(), 1u);
  EXPECT_EQ(res.warnings[0].rfind("joint 2: the model explains only", 0), 0u) << res.warnings[0];
  res.after.rank = 5;
  res.warnings.clear();
  internal::AddFitWarnings(&res);
  EXPECT_TRUE(Warned(res.warnings, "the rank changed from 6 at the initial guess to 5"));
}

}  // namespace
}  // namespace fassmc::identification
