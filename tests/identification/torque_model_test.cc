// The model side of the equation error: the dynamic parameters' slots, the
// torque Jacobian, and the filtered model torques with their Jets.
#include "identification/torque_model.h"

#include <gtest/gtest.h>

#include <ceres/jet.h>

#include <cmath>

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

template <typename T>
void ExpectMembersFollowTheNames() {
  RobotParams<T> robot;
  const auto& members = internal::DynamicParamMembers<T>();
  for (int k = 0; k < kNumMechanismParams; ++k) {
    EXPECT_EQ(&(robot.*members[k]), FindScalarField(&robot, DynamicParamNames()[k])) << DynamicParamNames()[k];
  }
}

TEST(TorqueModelTest, DynamicParamMembersFollowDynamicParamNames) {
  ASSERT_EQ(DynamicParamNames().size(), static_cast<size_t>(kNumMechanismParams));
  ExpectMembersFollowTheNames<double>();
  ExpectMembersFollowTheNames<ceres::Jet<double, kNumMechanismParams>>();
}

TEST(TorqueModelTest, SetDynamicParamsWritesThemAndNothingElse) {
  ParamVector p(kNumMechanismParams);
  for (int k = 0; k < kNumMechanismParams; ++k) p[k] = 0.1 * (k + 1);
  RobotParams<double> robot = kNominal;
  internal::SetDynamicParams(p.data(), &robot);
  EXPECT_EQ(internal::GetDynamicParams(robot), p);
  EXPECT_EQ(robot.I_p, p[internal::ParamIndex("I_p")]);
  EXPECT_EQ(robot.l1, kNominal.l1);
  EXPECT_EQ(robot.v_s, kNominal.v_s);
  EXPECT_THROW(internal::ParamIndex("l1"), std::invalid_argument);
}

TEST(TorqueModelTest, TorqueJacobianMatchesFiniteDifferences) {
  const Recording rec = Record<Mech>(kNominal, kTrue, TestTrajectory(0), 1.5);
  const ActiveJointModel<Mech> model(kTrue);
  StateSamples st;
  const int n = 40;
  st.theta = rec.theta.topRows(n);
  st.dtheta = rec.dtheta.topRows(n);
  st.ddtheta = Eigen::MatrixXd::Constant(n, 3, 0.7);
  st.X.resize(n, 3);
  Vec<double, 3> x = Mech::HomePose();
  for (int k = 0; k < n; ++k) {
    ASSERT_EQ(model.ForwardKinematics(st.theta.row(k).transpose(), &x), FkStatus::kOk);
    st.X.row(k) = x.transpose();
  }
  const Eigen::MatrixXd J = CalcTorqueJacobian(kTrue, st);
  auto torques = [&](const RobotParams<double>& p) {
    const ActiveJointModel<Mech> m(p);
    Eigen::VectorXd tau(3 * n);
    for (int k = 0; k < n; ++k) {
      typename ActiveJointModel<Mech>::Pose q;
      m.CalcPose(st.theta.row(k).transpose(), st.X.row(k).transpose(), &q);
      tau.segment<3>(3 * k) = m.CalcInverseDynamics(q, st.dtheta.row(k).transpose(), st.ddtheta.row(k).transpose());
    }
    return tau;
  };
  const auto& names = DynamicParamNames();
  for (size_t c = 0; c < names.size(); ++c) {
    RobotParams<double> hi = kTrue, lo = kTrue;
    const double h = 1e-6 * std::max(1.0, std::abs(*FindScalarField(&hi, names[c])));
    *FindScalarField(&hi, names[c]) += h;
    *FindScalarField(&lo, names[c]) -= h;
    const Eigen::VectorXd fd = (torques(hi) - torques(lo)) / (2 * h);
    EXPECT_LT((J.col(c) - fd).norm(), 1e-6 * std::max(1.0, fd.norm())) << names[c];
  }
}

// A 2 s log of the true plant, prepared with the default filter.
struct Prepared {
  Recording rec = Record<Mech>(kNominal, kTrue, TestTrajectory(0), 2.0);
  internal::ModelData data = internal::MakeData(kTrue, rec, PreprocessOptions{});
};

// The largest column mismatch of J against central differences of r, relative to the column.
double WorstColumnMismatch(const internal::FilteredModel& fm, const Eigen::MatrixXd& J, const ParamVector& p) {
  double worst = 0;
  for (int c = 0; c < kNumMechanismParams; ++c) {
    ParamVector hi = p, lo = p;
    const double h = 1e-6 * std::max(1.0, std::abs(p[c]));
    hi[c] += h;
    lo[c] -= h;
    Eigen::VectorXd r_hi, r_lo;
    fm.Evaluate(hi.data(), &r_hi, nullptr);
    fm.Evaluate(lo.data(), &r_lo, nullptr);
    const Eigen::VectorXd fd = (r_hi - r_lo) / (2 * h);
    worst = std::max(worst, (J.col(c) - fd).norm() / std::max(1e-3, fd.norm()));
  }
  return worst;
}

TEST(TorqueModelTest, FilteredModelJetsCarryTheDoubleValuesAndTheirDerivatives) {
  const Prepared d;
  const internal::FilteredModel fm(kTrue, d.data, 2);
  ASSERT_EQ(fm.num_joints(), 3);
  ASSERT_GT(fm.num_rows(), 20);
  const ParamVector p = internal::GetDynamicParams(kNominal);
  Eigen::VectorXd r, r_jet;
  Eigen::MatrixXd J;
  fm.Evaluate(p.data(), &r, nullptr);
  fm.Evaluate(p.data(), &r_jet, &J);
  ASSERT_EQ(r.size(), fm.num_residuals());
  ASSERT_EQ(J.rows(), fm.num_residuals());
  // The Jets' values are the double torques to rounding.
  EXPECT_LT((r - r_jet).cwiseAbs().maxCoeff(), 1e-12 * std::max(1.0, r.cwiseAbs().maxCoeff()));
  EXPECT_GT(r.norm(), 1e-3) << "the nominal robot must not fit the true plant's log";
  // Their derivatives are the central differences of the double residual.
  EXPECT_LT(WorstColumnMismatch(fm, J, p), 1e-6);
  // Negative control: the Jacobian of a model with another Stribeck velocity
  // (the shape of the Coulomb friction) does not pass the same check.
  RobotParams<double> other = kTrue;
  other.v_s *= 3;
  const internal::FilteredModel altered(other, d.data, 2);
  Eigen::MatrixXd J_other;
  altered.Evaluate(p.data(), &r, &J_other);
  EXPECT_GT(WorstColumnMismatch(fm, J_other, p), 1e-3);
}

TEST(TorqueModelTest, FilteredModelIsTheSameOnAnyNumberOfThreads) {
  const Prepared d;
  const ParamVector p = internal::GetDynamicParams(kNominal);
  Eigen::VectorXd r1, r3;
  Eigen::MatrixXd J1, J3;
  internal::FilteredModel(kTrue, d.data, 1).Evaluate(p.data(), &r1, &J1);
  internal::FilteredModel(kTrue, d.data, 3).Evaluate(p.data(), &r3, &J3);
  EXPECT_TRUE((r1.array() == r3.array()).all());
  EXPECT_TRUE((J1.array() == J3.array()).all());
}

TEST(TorqueModelTest, TorquesAreTheMeasuredMinusTheResidual) {
  const Prepared d;
  const internal::FilteredModel fm(kTrue, d.data, 2);
  const ParamVector p = internal::GetDynamicParams(kTrue);
  Eigen::MatrixXd model, measured;
  fm.Torques(p.data(), &model, &measured);
  ASSERT_EQ(model.rows(), fm.num_rows());
  ASSERT_EQ(model.cols(), 3);
  // On the true parameters the filtered model reproduces the filtered
  // torques of a noise-free log, far below their size.
  EXPECT_LT((model - measured).cwiseAbs().maxCoeff(), 1e-3 * measured.cwiseAbs().maxCoeff());
  EXPECT_EQ(measured(0, 0), d.data.prepared.tau_filtered(d.data.prepared.rows[0], 0));
}

TEST(TorqueModelTest, MakeDataRejectsALogOfAnotherJointCount) {
  Recording rec = Record<Mech>(kNominal, kTrue, TestTrajectory(0), 2.0);
  rec.theta = rec.theta.leftCols(2).eval();
  rec.dtheta = rec.dtheta.leftCols(2).eval();
  rec.tau = rec.tau.leftCols(2).eval();
  try {
    internal::MakeData(kTrue, rec, PreprocessOptions{});
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("theta: the log has 2 joints", 0), 0u) << e.what();
  }
}

}  // namespace
}  // namespace fassmc::identification
