// The Ceres plumbing both methods share: the setup's bounds and priors, the
// parameter block's fixed coordinates, bounds and priors in a solve, and the
// covariance.
#include <gtest/gtest.h>

#include <ceres/ceres.h>

#include <cmath>
#include <limits>

#include "identification/internal.h"
#include "models/mechanisms/three_rrr.h"

namespace fassmc::identification {
namespace {

using internal::kNumMechanismParams;
using internal::ParamIndex;
using internal::ParamVector;

const RobotParams<double> kRobot = ThreeRrr<double>::DefaultParams();

TEST(SolveTest, SetupTakesTheDefaultBoundsOrTheOptionsAndPriorsOnVariedParametersOnly) {
  IdentifyOptions opt;
  opt.bounds["I1"] = {0.001, 0.01};
  opt.prior_std = {{"I1", 1e-3}, {"m2", 0.1}};
  const internal::SolveSetup s = internal::MakeSolveSetup(kRobot, opt, {"I1", "I2"}, nullptr);
  EXPECT_EQ(s.initial, internal::GetDynamicParams(kRobot));
  EXPECT_EQ(s.lower[ParamIndex("m1")], 1e-6);
  EXPECT_EQ(s.lower[ParamIndex("I2")], 0.0);
  EXPECT_EQ(s.upper[ParamIndex("I2")], std::numeric_limits<double>::infinity());
  EXPECT_EQ(s.lower[ParamIndex("I1")], 0.001);
  EXPECT_EQ(s.upper[ParamIndex("I1")], 0.01);
  EXPECT_EQ(s.vary, (std::vector<int>{ParamIndex("I1"), ParamIndex("I2")}));
  ASSERT_EQ(s.priors.size(), 1u);  // m2 is not varied
  EXPECT_EQ(s.priors[0].first, ParamIndex("I1"));
  // The robot file's value must lie within its bounds.
  opt.bounds["I1"] = {0.004, 0.01};
  EXPECT_THROW(internal::MakeSolveSetup(kRobot, opt, {"I1"}, nullptr), std::invalid_argument);
}

// r = p - target, every coordinate.
struct Distance {
  ParamVector target;
  template <typename T>
  bool operator()(const T* p, T* r) const {
    for (int k = 0; k < kNumMechanismParams; ++k) r[k] = p[k] - T(target[k]);
    return true;
  }
};

TEST(SolveTest, TheParameterBlockHoldsTheFixedCoordinatesAndKeepsTheBounds) {
  internal::SolveSetup setup;
  setup.initial.resize(kNumMechanismParams);
  setup.lower.resize(kNumMechanismParams);
  setup.upper.resize(kNumMechanismParams);
  for (int k = 0; k < kNumMechanismParams; ++k) {
    setup.initial[k] = 1.0 + k;
    setup.lower[k] = -std::numeric_limits<double>::infinity();
    setup.upper[k] = std::numeric_limits<double>::infinity();
  }
  setup.vary = {0, 2, 7};
  setup.initial[2] = 6.0;
  setup.lower[2] = 5.0;                     // the target 2.5 lies below
  setup.priors = {{7, 0.5}};                // pulls p7 towards its initial 8
  setup.prior_scale = 1.0;
  ParamVector target(kNumMechanismParams);
  for (int k = 0; k < kNumMechanismParams; ++k) target[k] = 0.5 + k;
  ParamVector p = setup.initial;
  ceres::Problem problem;
  internal::AddParameterBlock(setup, p.data(), &problem);
  problem.AddResidualBlock(new ceres::AutoDiffCostFunction<Distance, kNumMechanismParams, kNumMechanismParams>(new Distance{target}),
                           nullptr, p.data());
  internal::SolveReport report;
  internal::Solve(IdentifyOptions{}, ceres::DENSE_QR, {}, nullptr, &problem, &report);
  // Levenberg-Marquardt stops by its tolerances, near the minimum.
  EXPECT_NEAR(p[0], target[0], 1e-3);
  EXPECT_NEAR(p[2], 5.0, 1e-9);
  // (p7 - 7.5)^2 + ((p7 - 8) / 0.5)^2 is least at (7.5 + 4 * 8) / 5.
  EXPECT_NEAR(p[7], (7.5 + 4 * 8.0) / 5, 1e-3);
  for (int k : {1, 3, 4, 5, 6, 8, 9}) EXPECT_EQ(p[k], setup.initial[k]) << k;
  EXPECT_TRUE(internal::AtBound(setup, p, 2));
  EXPECT_FALSE(internal::AtBound(setup, p, 0));
  EXPECT_GT(report.iterations, 0);
  EXPECT_LT(report.final_cost, report.initial_cost);
}

// r = A p - b.
struct Linear {
  Eigen::MatrixXd A;
  Eigen::VectorXd b;
  template <typename T>
  bool operator()(const T* p, T* r) const {
    for (Eigen::Index i = 0; i < A.rows(); ++i) {
      r[i] = T(-b[i]);
      for (int k = 0; k < kNumMechanismParams; ++k) r[i] += T(A(i, k)) * p[k];
    }
    return true;
  }
};

TEST(SolveTest, TheCovarianceOfALinearProblemIsTheInverseNormalMatrix) {
  const int m = 30;
  Linear f{Eigen::MatrixXd(m, kNumMechanismParams), Eigen::VectorXd(m)};
  for (int i = 0; i < m; ++i) {
    f.b[i] = std::cos(0.3 * i);
    for (int k = 0; k < kNumMechanismParams; ++k) f.A(i, k) = std::sin(0.7 * i * (k + 1) + k);
  }
  ParamVector p(kNumMechanismParams);
  ceres::Problem problem;
  problem.AddResidualBlock(new ceres::AutoDiffCostFunction<Linear, m, kNumMechanismParams>(new Linear(f)), nullptr, p.data());
  internal::SolveReport report;
  ASSERT_TRUE(internal::ComputeCovariance(p.data(), &problem, /*sparse=*/false, 1, &report));
  const Eigen::MatrixXd want = (f.A.transpose() * f.A).inverse();
  EXPECT_LT((report.covariance - want).norm(), 1e-9 * want.norm());
}

}  // namespace
}  // namespace fassmc::identification
