// The generic mechanism (models/tree/tree_mechanism.h) behind the
// active-joint model, against the hand-written five-bar: the same inverse
// and forward kinematics, Psi, M_a, C_a theta', G_a and torques; M_a's
// derivative and C_a keep dM_a/dt - 2 C_a skew; Jets give the double values
// and the derivatives of forward kinematics.
#include "models/tree/tree_mechanism.h"
#include "models/registry.h"
#include "models/tree/tree_shapes.h"

#include <gtest/gtest.h>

#include <memory>
#include <random>

#include "models/five_bar_tree.h"
#include "models/tree/closed_tree_check.h"
#include "test_util.h"

namespace fassmc {
namespace {

using Shape = TreeShape<2, 3, kMaxUrdfTreeQ>;  // Urdf2, which the library instantiates
using TreeFiveBar = TreeMechanism<double, Shape>;
using Hand = ActiveJointModel<FiveBar<double>>;
using Generic = ActiveJointModel<TreeFiveBar>;

// The five-bar's parameters with its tree, assembled at home.
RobotParams<double> TreeParams() {
  RobotParams<double> p = testing::FiveBarTreeParams();
  ClosedTree<double> ct = testing::FiveBarTree(p);
  const Hand hand(p);
  Vec2<double> theta;
  EXPECT_TRUE(hand.InverseKinematics(FiveBarPlatform::HomePose(), &theta));
  FiveBar<double>::Pose pose;
  hand.CalcPose(theta, FiveBarPlatform::HomePose(), &pose);
  const Eigen::VectorXd home = Eigen::Vector2d(FiveBarPlatform::HomePose());
  ct.home = {home[0], home[1]};
  const Eigen::VectorXd q = AssembleClosedTree(&ct, home, Eigen::VectorXd(testing::TreeCoordinates(hand, pose)));
  ct.home_q.assign(q.data(), q.data() + q.size());
  p.tree_values = std::make_shared<const ClosedTree<double>>(ct);
  p.tree = p.tree_values;
  return p;
}

class TreeMechanismTest : public ::testing::Test {
 protected:
  FiveBar<double>::Pose HandPose(const Vec2<double>& X) {
    Vec2<double> theta;
    EXPECT_TRUE(hand_.InverseKinematics(X, &theta));
    FiveBar<double>::Pose pose;
    hand_.CalcPose(theta, X, &pose);
    return pose;
  }
  const RobotParams<double> params_ = TreeParams();
  const Hand hand_{params_};
  const Generic generic_{params_};
};

TEST_F(TreeMechanismTest, TheActiveJointModelAgreesWithTheHandWrittenFiveBar) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-0.05, 0.05), w(-2, 2);
  Generic::Pose q;  // kept from sample to sample, as the simulator does
  for (int trial = 0; trial < 100; ++trial) {
    const Vec2<double> X = FiveBarPlatform::HomePose() + Vec2<double>(u(rng), u(rng));
    const FiveBar<double>::Pose hp = HandPose(X);
    ASSERT_TRUE(generic_.PoseAtTask(X, &hp.theta, &q)) << trial;
    EXPECT_LT((q.theta - hp.theta).norm(), 1e-12) << trial;
    EXPECT_LT((q.Psi.bottomRows<2>() - hp.Psi.bottomRows<2>()).norm(), 1e-11 * hp.Psi.norm()) << trial;
    const Vec2<double> dtheta(w(rng), w(rng)), ddtheta(w(rng), w(rng));
    const Hand::Terms th = hand_.CalcTerms(hp, dtheta);
    const Generic::Terms tg = generic_.CalcTerms(q, dtheta);
    EXPECT_LT((tg.M - th.M).norm(), 1e-10 * th.M.norm()) << trial;
    EXPECT_LT((tg.C_dq - th.C_dq).norm(), 1e-10 * (1 + th.C_dq.norm())) << trial;
    EXPECT_LT((tg.G - th.G).norm(), 1e-10 * th.G.norm()) << trial;
    const Vec2<double> tau = hand_.CalcInverseDynamics(hp, dtheta, ddtheta);
    EXPECT_LT((generic_.CalcInverseDynamics(q, dtheta, ddtheta) - tau).norm(), 1e-10 * tau.norm()) << trial;
    EXPECT_LT((generic_.CalcTaskAcceleration(q, tg, ddtheta) - hand_.CalcTaskAcceleration(hp, th, ddtheta)).norm(),
              1e-10 * (1 + ddtheta.norm()))
        << trial;
  }
}

TEST_F(TreeMechanismTest, ForwardAndInverseKinematicsAgreeWithTheHandWrittenFiveBar) {
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  for (int trial = 0; trial < 50; ++trial) {
    const Vec2<double> X = FiveBarPlatform::HomePose() + Vec2<double>(u(rng), u(rng));
    const FiveBar<double>::Pose hp = HandPose(X);
    Vec2<double> theta;
    ASSERT_TRUE(generic_.InverseKinematics(X, &theta));
    EXPECT_LT((theta - hp.theta).norm(), 1e-12);
    Vec2<double> guess = X + Vec2<double>(0.01, -0.01);
    Generic::Pose q;
    ASSERT_EQ(generic_.ForwardKinematics(hp.theta, &guess, FkOptions(), &q), FkStatus::kOk) << trial;
    EXPECT_LT((guess - X).norm(), 1e-12) << trial;
    // Inverse kinematics with its derivatives, as the simulator's reference.
    const Vec2<double> dX(0.1, -0.2), ddX(0.5, 0.3);
    Vec2<double> th_h, dth_h, ddth_h, th_g, dth_g, ddth_g;
    ASSERT_TRUE(hand_.InverseKinematics(X, dX, ddX, &th_h, &dth_h, &ddth_h));
    ASSERT_TRUE(generic_.InverseKinematics(X, dX, ddX, &th_g, &dth_g, &ddth_g));
    EXPECT_LT((dth_g - dth_h).norm(), 1e-11) << trial;
    EXPECT_LT((ddth_g - ddth_h).norm(), 1e-10) << trial;
  }
}

// dM_a/dt - 2 C_a is skew (its quadratic form vanishes) with C_a the generic
// mechanism's own matrix, and M_a's derivative by central differences in time.
TEST_F(TreeMechanismTest, TheTimeDerivativeOfMMinusTwiceCIsSkew) {
  const Vec2<double> X = FiveBarPlatform::HomePose() + Vec2<double>(0.02, -0.01);
  Generic::Pose q;
  ASSERT_TRUE(generic_.PoseAtTask(X, nullptr, &q));
  const Vec2<double> theta = q.theta, dtheta(0.7, -1.3);
  const double h = 1e-6;
  Generic::Pose qp = q, qm = q;
  Vec2<double> Xp = X, Xm = X;
  ASSERT_EQ(generic_.ForwardKinematics(theta + h * dtheta, &Xp, FkOptions(), &qp), FkStatus::kOk);
  ASSERT_EQ(generic_.ForwardKinematics(theta - h * dtheta, &Xm, FkOptions(), &qm), FkStatus::kOk);
  const Mat<double, 2, 2> dM = (generic_.CalcMassMatrix(qp) - generic_.CalcMassMatrix(qm)) / (2 * h);
  const Mat<double, 2, 2> N = dM - 2 * generic_.CalcCoriolisMatrix(q, dtheta);
  EXPECT_LT((N + N.transpose()).norm(), 1e-6 * (1 + dM.norm()));
}

TEST_F(TreeMechanismTest, JetsGiveTheDoubleValuesAndTheDerivativesOfForwardKinematics) {
  using J = testing::Jet1;
  const ActiveJointModel<TreeMechanism<J, Shape>> jet(params_.Cast<J>());
  const Vec2<double> X = FiveBarPlatform::HomePose() + Vec2<double>(0.01, 0.02);
  const FiveBar<double>::Pose hp = HandPose(X);
  // theta(t) = theta + e_0 t: dX/dt at t = 0 is Psi_X's first column.
  Vec<J, 2> theta(J(hp.theta[0], 0), J(hp.theta[1]));
  Vec<J, 2> Xj(J(X[0] + 0.01), J(X[1] - 0.01));
  TreeMechanism<J, Shape>::Pose qj;
  ASSERT_EQ(jet.ForwardKinematics(theta, &Xj, FkOptions(), &qj), FkStatus::kOk);
  for (int k = 0; k < 2; ++k) {
    EXPECT_NEAR(Xj[k].a, X[k], 1e-12);
    EXPECT_NEAR(Xj[k].v[0], hp.Psi(4 + k, 0), 1e-10) << k;
  }
  const Vec<J, 2> dtheta(J(0.3), J(-0.4)), ddtheta(J(1.0), J(0.5));
  const Vec<J, 2> tau = jet.CalcInverseDynamics(qj, dtheta, ddtheta);
  const Vec2<double> tau_d = hand_.CalcInverseDynamics(hp, Vec2<double>(0.3, -0.4), Vec2<double>(1.0, 0.5));
  for (int k = 0; k < 2; ++k) EXPECT_NEAR(tau[k].a, tau_d[k], 1e-10 * tau_d.norm()) << k;
}

}  // namespace
}  // namespace fassmc
