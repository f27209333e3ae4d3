// The identifiability stage: rank and condition by an SVD, the greedy choice
// of the base parameters, the choice redone around bounds, the combinations
// of the dependent parameters.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <random>

#include "identification/identification_fixture.h"
#include "identification/identify.h"
#include "identification/internal.h"
#include "models/mechanisms/three_rrr.h"

namespace fassmc::identification {
namespace {

using fassmc::testing::RelErr;
using internal::ParamIndex;


// Orthonormal columns, n x m, from a seeded random matrix.
Eigen::MatrixXd RandomOrthonormal(int n, int m, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::MatrixXd X(n, m);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < m; ++j) X(i, j) = g(rng);
  }
  return Eigen::HouseholderQR<Eigen::MatrixXd>(X).householderQ() * Eigen::MatrixXd::Identity(n, m);
}

// A torque Jacobian whose free columns I1, I2, m_p, once scaled to unit
// norm, are q1, cos(phi) q1 + sin(phi) q2 and q3 (q orthonormal), each
// given some other norm. The scaled columns' singular values are
// sqrt(2) cos(phi / 2), 1 and sqrt(2) sin(phi / 2): the condition number is
// cot(phi / 2) and the smallest relative singular value tan(phi / 2).
Eigen::MatrixXd NearlyParallelColumns(double phi) {
  const Eigen::MatrixXd q = RandomOrthonormal(60, 3, 7);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(60, internal::kNumMechanismParams);
  J.col(ParamIndex("I1")) = 3.0 * q.col(0);
  J.col(ParamIndex("I2")) = 0.02 * (std::cos(phi) * q.col(0) + std::sin(phi) * q.col(1));
  J.col(ParamIndex("m_p")) = 40.0 * q.col(2);
  return J;
}

// What the Gram matrix A^T A of the scaled columns gives for the smallest
// relative singular value (the analysis before it used an SVD).
double GramSmallestRelative(const Eigen::MatrixXd& J, const std::vector<std::string>& free) {
  Eigen::MatrixXd A(J.rows(), free.size());
  for (size_t c = 0; c < free.size(); ++c) A.col(c) = J.col(ParamIndex(free[c])).normalized();
  const Eigen::VectorXd ev =
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(A.transpose() * A).eigenvalues().cwiseMax(0.0);
  return std::sqrt(ev[0] / ev[ev.size() - 1]);
}

TEST(IdentifiabilityTest, SvdResolvesAConditionNumberOf1e9) {
  const double phi = 2e-9;  // condition cot(1e-9) = 1e9; the Gram matrix's would be 1e18
  const Eigen::MatrixXd J = NearlyParallelColumns(phi);
  const std::vector<std::string> free{"I1", "I2", "m_p"};
  const Identifiability id = AnalyzeIdentifiability(J, free, {}, 1e-10);
  EXPECT_EQ(id.rank, 3);
  ASSERT_EQ(id.singular_values.size(), 3u);
  EXPECT_EQ(id.singular_values[0], 1.0);
  EXPECT_LT(RelErr(id.singular_values[1], 1.0 / (std::sqrt(2.0) * std::cos(phi / 2))), 1e-12);
  EXPECT_LT(RelErr(id.singular_values[2], std::tan(phi / 2)), 1e-5) << id.singular_values[2];
  EXPECT_EQ(id.base, free);
  EXPECT_LT(RelErr(id.condition, 1.0 / std::tan(phi / 2)), 1e-5) << id.condition;
  // Negative control: the Gram matrix loses the smallest singular value.
  const double gram = GramSmallestRelative(J, free);
  EXPECT_GT(std::abs(gram - std::tan(phi / 2)), 0.5 * std::tan(phi / 2)) << "the Gram matrix resolved " << gram;
}

TEST(IdentifiabilityTest, TheToleranceDecidesTheRankOfAnIllConditionedPair) {
  // The same columns, with a tolerance above their smallest relative
  // singular value: rank 2, and I2 (later in the order) is dependent.
  const Eigen::MatrixXd J = NearlyParallelColumns(2e-9);
  const Identifiability id = AnalyzeIdentifiability(J, {"I1", "I2", "m_p"}, {}, 1e-8);
  EXPECT_EQ(id.rank, 2);
  EXPECT_EQ(id.base, (std::vector<std::string>{"I1", "m_p"}));
  EXPECT_EQ(id.dependent, (std::vector<std::string>{"I2"}));
  EXPECT_LT(RelErr(id.condition, 1.0), 1e-12);  // q1 and q3 are orthonormal
}

TEST(IdentifiabilityTest, AnalysisPutsDependentColumnsAside) {
  // Columns a, b, a + 2b, 0: rank 2; the third and the zero column are dependent.
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(6, 10);
  J.col(2) << 1, 0, 1, 0, 2, 0;   // I1
  J.col(5) << 0, 1, 0, 3, 0, 1;   // I2
  J.col(0) = J.col(2) + 2 * J.col(5);  // m1
  const Identifiability id = AnalyzeIdentifiability(J, {"m1", "I1", "I2", "m_p"}, {}, 1e-6);
  EXPECT_EQ(id.free, (std::vector<std::string>{"m1", "I1", "I2", "m_p"}));
  EXPECT_EQ(id.rank, 2);
  EXPECT_EQ(id.base, (std::vector<std::string>{"I1", "I2"}));
  EXPECT_EQ(id.dependent, (std::vector<std::string>{"m_p", "m1"}));
  // Two zero singular values: the dependent column and the zero one.
  ASSERT_EQ(id.singular_values.size(), 4u);
  EXPECT_LT(id.singular_values[2], 1e-15);
  EXPECT_LT(id.singular_values[3], 1e-15);
  // With m1 first in the order, m1 joins the base and I2 becomes dependent.
  const Identifiability other = AnalyzeIdentifiability(J, {"m1", "I1", "I2", "m_p"}, {"m1", "I1", "I2"}, 1e-6);
  EXPECT_EQ(other.base, (std::vector<std::string>{"m1", "I1"}));
  EXPECT_EQ(other.dependent, (std::vector<std::string>{"I2", "m_p"}));
}

TEST(IdentifiabilityTest, CombinationsRecoverHowADependentColumnReachesTheTorques) {
  Eigen::MatrixXd dtau = Eigen::MatrixXd::Zero(5, 10);
  dtau.col(2) << 1, 0, 1, 0, 2;   // I1
  dtau.col(5) << 0, 1, 0, 3, 0;   // I2
  dtau.col(0) = 0.5 * dtau.col(2) - 2.0 * dtau.col(5);  // m1 through both
  dtau.col(1) = 4.0 * dtau.col(5);                      // r1 through I2 alone
  const std::vector<internal::Combination> c =
      internal::CalcCombinations(dtau, {2, 5}, {0, 1, 3}, std::vector<bool>(dtau.cols(), false));
  ASSERT_EQ(c.size(), 3u);
  EXPECT_EQ(c[0].dependent, 0);
  ASSERT_EQ(c[0].terms.size(), 2u);
  EXPECT_EQ(c[0].terms[0].first, 0);
  EXPECT_NEAR(c[0].terms[0].second, 0.5, 1e-12);
  EXPECT_EQ(c[0].terms[1].first, 1);
  EXPECT_NEAR(c[0].terms[1].second, -2.0, 1e-12);
  ASSERT_EQ(c[1].terms.size(), 1u);  // the negligible I1 term is left out
  EXPECT_EQ(c[1].terms[0].first, 1);
  EXPECT_NEAR(c[1].terms[0].second, 4.0, 1e-12);
  EXPECT_TRUE(c[1].reaches);
  EXPECT_FALSE(c[2].reaches);  // m2: a zero column
}

// A link's parameter whose torque column is rounding (the first moment of
// a link turning about a fixed axis, say, whose terms cancel to 1e-17 of
// the others): a zero column for the analysis, not a base parameter scaled
// up to unit norm; the same column for a parameter of no link's kind, or of
// a unit whose largest column it is, is data.
TEST(IdentifiabilityTest, ALinkParameterOfRoundingOnlyCountsAsNotReachingTheTorques) {
  const std::vector<std::string> names = {"a.m", "a.mx", "b.mx", "b.izz", "b_v"};
  Eigen::MatrixXd dtau(6, 5);
  dtau.col(0) << 1, 2, 0, 1, 0, 1;
  dtau.col(1) << 3e-17, -1e-17, 2e-17, 0, 1e-17, -2e-17;  // a.mx: rounding beside b.mx
  dtau.col(2) << 0, 1, 1, 0, 2, 0;
  dtau.col(3) << 1, 0, 0, 2, 0, 1;
  dtau.col(4) = dtau.col(1);  // friction: no link's unit, kept as data
  const std::vector<bool> rounding = internal::RoundingColumns(dtau, names);
  EXPECT_EQ(rounding, (std::vector<bool>{false, true, false, false, false}));
  const Identifiability id = AnalyzeIdentifiability(dtau, {"a.m", "a.mx", "b.mx", "b.izz"}, {}, 1e-6, names);
  EXPECT_EQ(id.rank, 3);
  EXPECT_EQ(std::count(id.base.begin(), id.base.end(), "a.mx"), 0);
  const std::vector<internal::Combination> c = internal::CalcCombinations(dtau, {0, 2, 3}, {1}, rounding);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_FALSE(c[0].reaches);
  // Without b.mx, a.mx is the largest first moment: its column is data.
  Eigen::MatrixXd alone = dtau;
  alone.col(2).setZero();
  EXPECT_FALSE(internal::RoundingColumns(alone, names)[1]);
}

// I1 and m1 share a column (m1 = 3 I1), I2 has its own: the base is I1, I2.
struct SharedColumn {
  Eigen::MatrixXd dtau = Eigen::MatrixXd::Zero(4, 10);
  IdentifyOptions opt;
  internal::Selection sel;
  internal::SolveSetup setup;

  SharedColumn() {
    dtau.col(ParamIndex("I1")) << 1, 2, 0, 1;
    dtau.col(ParamIndex("m1")) = 3.0 * dtau.col(ParamIndex("I1"));
    dtau.col(ParamIndex("I2")) << 0, 1, 1, -1;
    opt.free = {"I1", "I2", "m1"};
    opt.prior_std = {{"I1", 1e-3}, {"I2", 1e-3}};
    sel.free = internal::FreeParameters(opt, DynamicParamNames());
    sel.analysis = AnalyzeIdentifiability(dtau, sel.free, {}, opt.rank_tolerance);
    setup = internal::MakeSolveSetup(ThreeRrr<double>::DefaultParams(), opt, sel.analysis.base, nullptr);
  }
};

TEST(IdentifiabilityTest, ABlockedBaseParameterHandsItsCombinationToTheNextIndependentOne) {
  SharedColumn s;
  ASSERT_EQ(s.sel.analysis.base, (std::vector<std::string>{"I1", "I2"}));
  ASSERT_EQ(s.setup.priors.size(), 2u);
  std::vector<std::string> warnings;
  // m1 is dependent already: holding it changes nothing.
  EXPECT_FALSE(internal::Reselect(s.dtau, s.opt, {"m1"}, &s.sel, &s.setup, &warnings));
  EXPECT_TRUE(warnings.empty());
  EXPECT_TRUE(s.sel.demoted.empty());
  // I1 blocked: m1 carries the shared column, I1 is held and loses its prior.
  EXPECT_TRUE(internal::Reselect(s.dtau, s.opt, {"I1"}, &s.sel, &s.setup, &warnings));
  EXPECT_EQ(s.sel.analysis.base, (std::vector<std::string>{"I2", "m1"}));
  EXPECT_EQ(s.sel.analysis.dependent, (std::vector<std::string>{"I1"}));
  EXPECT_EQ(s.sel.demoted, (std::vector<std::string>{"I1"}));
  EXPECT_EQ(s.setup.vary, (std::vector<int>{ParamIndex("I2"), ParamIndex("m1")}));
  ASSERT_EQ(s.setup.priors.size(), 1u);
  EXPECT_EQ(s.setup.priors[0].first, ParamIndex("I2"));
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_EQ(warnings[0].rfind("I1 would leave its bounds", 0), 0u) << warnings[0];
}

TEST(IdentifiabilityTest, AGaussNewtonStepBelowABoundDemotesTheParameter) {
  SharedColumn s;
  // The residual r0 = -J0 delta of a step delta that takes I1 from its
  // 0.0033 to -0.0067, below its bound 0, and I2 up by 0.001.
  const Eigen::MatrixXd J0 = -s.dtau;
  const Eigen::VectorXd r0 = -(J0.col(ParamIndex("I1")) * -0.01 + J0.col(ParamIndex("I2")) * 0.001);
  std::vector<std::string> warnings;
  internal::ReselectByStep(J0, r0, s.opt, &s.sel, &s.setup, &warnings);
  EXPECT_EQ(s.sel.analysis.base, (std::vector<std::string>{"I2", "m1"}));
  EXPECT_EQ(warnings.size(), 1u);
  // Negative control: a step that keeps I1 within its bounds demotes nothing.
  SharedColumn t;
  const Eigen::VectorXd inside = -(J0.col(ParamIndex("I1")) * 0.01);
  warnings.clear();
  internal::ReselectByStep(J0, inside, t.opt, &t.sel, &t.setup, &warnings);
  EXPECT_EQ(t.sel.analysis.base, (std::vector<std::string>{"I1", "I2"}));
  EXPECT_TRUE(warnings.empty());
}

}  // namespace
}  // namespace fassmc::identification
