// The equation-error problem: its residual blocks deliver, at every point
// Ceres evaluates, the filtered model's residual and Jacobian there.
#include <gtest/gtest.h>

#include <ceres/ceres.h>

#include "identification/internal.h"
#include "identification/torque_model.h"
#include "identification_fixture.h"
#include "models/mechanisms/three_rrr.h"

namespace fassmc::identification {
namespace {

using fassmc::testing::kNominal;
using fassmc::testing::kTrue;
using fassmc::testing::Record;
using fassmc::testing::TestTrajectory;
using fassmc::testing::TruePlant;
using internal::kNumMechanismParams;
using internal::ParamVector;
using Mech = ThreeRrr<double>;

// The problem's residuals and, if J is given, its Jacobian (dense) at the
// parameter block's current values.
void EvaluateProblem(ceres::Problem* problem, Eigen::VectorXd* r, Eigen::MatrixXd* J) {
  std::vector<double> residuals;
  ceres::CRSMatrix crs;
  ASSERT_TRUE(problem->Evaluate(ceres::Problem::EvaluateOptions(), nullptr, &residuals, nullptr, J ? &crs : nullptr));
  *r = Eigen::Map<const Eigen::VectorXd>(residuals.data(), residuals.size());
  if (!J) return;
  *J = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int i = 0; i < crs.num_rows; ++i) {
    for (int k = crs.rows[i]; k < crs.rows[i + 1]; ++k) (*J)(i, crs.cols[k]) = crs.values[k];
  }
}

bool Same(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() && (a.array() == b.array()).all();
}

TEST(EquationErrorTest, TheResidualBlocksReadTheModelAtEveryPointCeresEvaluates) {
  const Recording rec = Record<Mech>(kNominal, kTrue, TestTrajectory(0), 2.0);
  const internal::ModelData data = internal::MakeData(kTrue, rec, PreprocessOptions{});
  const internal::FilteredModel fm(kTrue, data, 2);
  IdentifyOptions opt;
  // Every parameter varied, so the Jacobian has all ten columns.
  const internal::SolveSetup setup = internal::MakeSolveSetup(kNominal, opt, DynamicParamNames(), nullptr);
  ParamVector p = setup.initial;
  internal::EquationErrorProblem eq(fm, opt, setup, p.data());
  ASSERT_EQ(eq.problem()->NumResidualBlocks(), fm.num_rows());

  // With the Jacobian: the model's residual and Jacobian, to the bit.
  Eigen::VectorXd r, r_model;
  Eigen::MatrixXd J, J_model;
  EvaluateProblem(eq.problem(), &r, &J);
  fm.Evaluate(p.data(), &r_model, &J_model);
  EXPECT_TRUE(Same(r, r_model));
  EXPECT_TRUE(Same(J, J_model));
  // The same point without the Jacobian: the same evaluation serves.
  Eigen::VectorXd again;
  EvaluateProblem(eq.problem(), &again, nullptr);
  EXPECT_TRUE(Same(again, r_model));

  // Another point: evaluated anew, without Jets, then with them.
  p[internal::ParamIndex("I_p")] *= 1.2;
  Eigen::VectorXd r2, r2_model;
  EvaluateProblem(eq.problem(), &r2, nullptr);
  fm.Evaluate(p.data(), &r2_model, nullptr);
  EXPECT_TRUE(Same(r2, r2_model));
  EXPECT_FALSE(Same(r2, r_model)) << "the check must be able to fail";
  Eigen::MatrixXd J2;
  EvaluateProblem(eq.problem(), &r2, &J2);
  fm.Evaluate(p.data(), &r2_model, &J_model);
  EXPECT_TRUE(Same(r2, r2_model));
  EXPECT_TRUE(Same(J2, J_model));
}

TEST(EquationErrorTest, TheFitRecoversTheTruePlantFromANoiseFreeLog) {
  const Recording rec = Record<Mech>(kNominal, kTrue, TestTrajectory(0), 4.0);
  const internal::ModelData data = internal::MakeData(kTrue, rec, PreprocessOptions{});
  const internal::FilteredModel fm(kTrue, data, 2);
  IdentifyOptions opt;
  // The true robot with I_p and b_v moved: the fit brings them back.
  RobotParams<double> guess = kTrue;
  guess.I_p = kNominal.I_p;
  guess.b_v = 0.0;
  const internal::SolveSetup setup = internal::MakeSolveSetup(guess, opt, {"I_p", "b_v"}, nullptr);
  ParamVector p = setup.initial;
  internal::SolveReport report;
  internal::FitEquationError(fm, opt, setup, &p, &report, {});
  EXPECT_NEAR(p[internal::ParamIndex("I_p")], kTrue.I_p, 1e-3 * kTrue.I_p);
  EXPECT_NEAR(p[internal::ParamIndex("b_v")], kTrue.b_v, 1e-3 * kTrue.b_v);
  EXPECT_EQ(p[internal::ParamIndex("m1")], kTrue.m1);  // not varied
  EXPECT_LT(report.final_cost, 1e-5 * report.initial_cost);
  EXPECT_EQ(report.covariance.rows(), kNumMechanismParams);
}

}  // namespace
}  // namespace fassmc::identification
