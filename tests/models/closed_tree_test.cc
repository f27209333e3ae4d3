// A closed tree (models/tree/closed_tree.h) against a hand-written
// mechanism: the five-bar built as a tree of four revolute joints with one
// point closure gives the same forward and inverse kinematics, Psi and
// active-joint dynamics as FiveBar (models/mechanisms/five_bar.h), and the
// check of the mobility names what does not add up.
#include "models/tree/closed_tree.h"

#include <gtest/gtest.h>

#include <random>

#include "models/active_joint_model.h"
#include "models/mechanisms/five_bar.h"
#include "models/tree/closed_tree_check.h"
#include "models/five_bar_tree.h"

namespace fassmc {
namespace {

using testing::FiveBarTree;
using testing::kQ;
using testing::Mq;
using testing::TreeCoordinates;
using testing::Vq;


class ClosedTreeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ct_ = FiveBarTree(params_);
    Eigen::VectorXd home = Eigen::VectorXd::Map(FiveBarPlatform::HomePose().data(), 2);
    FiveBar<double>::Pose pose;
    Vec2<double> theta;
    ASSERT_TRUE(model_.InverseKinematics(FiveBarPlatform::HomePose(), &theta));
    model_.CalcPose(theta, FiveBarPlatform::HomePose(), &pose);
    const Vq start = TreeCoordinates(model_, pose) + Vq::Constant(4, 0.05);
    q_home_ = AssembleClosedTree(&ct_, home, Eigen::VectorXd(start));
  }
  // A pose of the hand-written model near home, and its tree coordinates.
  FiveBar<double>::Pose PoseAt(const Vec2<double>& X) {
    FiveBar<double>::Pose pose;
    Vec2<double> theta;
    EXPECT_TRUE(model_.InverseKinematics(X, &theta));
    model_.CalcPose(theta, X, &pose);
    return pose;
  }
  RobotParams<double> params_ = testing::FiveBarTreeParams();
  ActiveJointModel<FiveBar<double>> model_{params_};
  ClosedTree<double> ct_;
  Eigen::VectorXd q_home_;
};

TEST_F(ClosedTreeTest, APlanarLoopKeepsTwoOfItsThreeRowsAndHasMobilityTwo) {
  EXPECT_EQ(ct_.rows, (std::vector<int>{0, 1})) << "the z row of a planar closure is zero everywhere";
}

TEST_F(ClosedTreeTest, KinematicsAgreeWithTheHandWrittenFiveBar) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.04, 0.04);
  for (int trial = 0; trial < 50; ++trial) {
    const Vec2<double> X = FiveBarPlatform::HomePose() + Vec2<double>(u(rng), u(rng));
    const FiveBar<double>::Pose pose = PoseAt(X);
    const Vq expected = TreeCoordinates(model_, pose);
    // Inverse kinematics from home, forward kinematics from a nearby guess.
    Vq q = q_home_;
    ASSERT_TRUE(SolveTask(ct_, X, &q));
    EXPECT_LT((q - expected).lpNorm<Eigen::Infinity>(), 1e-12) << trial;
    Vq q_fk = expected + Vq::Constant(4, 0.02);
    ASSERT_TRUE(SolveClosure(ct_, pose.theta, &q_fk));
    EXPECT_LT((q_fk - expected).lpNorm<Eigen::Infinity>(), 1e-12) << trial;
    TreeKinematics<double, kQ> kin;
    CalcTreeKinematics(ct_.tree, q, &kin);
    EXPECT_LT((CalcTaskPose(ct_, kin) - Vq(X)).norm(), 1e-12);
    // Psi: the task rows equal the hand-written model's (its last two rows).
    const Mq Psi = CalcPsiTree(ct_, CalcClosureJacobian(ct_, kin));
    const Mq Psi_X = CalcTaskJacobian(ct_, kin) * Psi;
    EXPECT_LT((Psi_X - pose.Psi.bottomRows<2>()).norm(), 1e-12 * (1 + Psi_X.norm())) << trial;
  }
}

// M_a = Psi^T H Psi, G_a = Psi^T G, C_a theta' = Psi^T (H q''_loops + C q') on the tree.
struct ActiveTerms {
  Mat<double, 2, 2> M;
  Vec2<double> G, C_dq;
};
ActiveTerms TreeTerms(const ClosedTree<double>& ct, const Vq& q, const Vec2<double>& dtheta) {
  TreeKinematics<double, kQ> kin;
  CalcTreeKinematics(ct.tree, q, &kin);
  const Mq Phi_q = CalcClosureJacobian(ct, kin);
  const Mq Psi = CalcPsiTree(ct, Phi_q);
  const Vq dq = Psi * dtheta;
  CalcTreeKinematics(ct.tree, q, dq, &kin);
  const Mq H = CalcMassMatrix(ct.tree, kin);
  ActiveTerms t;
  t.M = Psi.transpose() * H * Psi;
  t.G = Psi.transpose() * CalcGravityForces(ct.tree, kin);
  t.C_dq = Psi.transpose() * (H * CalcClosureAcceleration(ct, Phi_q, kin) + CalcCoriolisForces(ct.tree, kin));
  return t;
}

TEST_F(ClosedTreeTest, ActiveJointDynamicsAgreeWithTheHandWrittenFiveBar) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.04, 0.04), w(-2, 2);
  for (int trial = 0; trial < 50; ++trial) {
    const FiveBar<double>::Pose pose = PoseAt(FiveBarPlatform::HomePose() + Vec2<double>(u(rng), u(rng)));
    const Vec2<double> dtheta(w(rng), w(rng));
    const ActiveTerms t = TreeTerms(ct_, TreeCoordinates(model_, pose), dtheta);
    const Mat<double, 2, 2> M = model_.CalcMassMatrix(pose);
    EXPECT_LT((t.M - M).norm(), 1e-10 * M.norm()) << trial;
    const Vec2<double> G = model_.CalcGravity(pose);
    EXPECT_LT((t.G - G).norm(), 1e-10 * G.norm()) << trial;
    const Vec2<double> C_dq = model_.CalcCoriolisMatrix(pose, dtheta) * dtheta;
    EXPECT_LT((t.C_dq - C_dq).norm(), 1e-10 * (1 + C_dq.norm())) << trial;
  }
}

TEST_F(ClosedTreeTest, ALinkTenPercentHeavierFailsTheAgreement) {
  ClosedTree<double> off = ct_;
  off.tree.bodies[2].inertia.m *= 1.1;
  off.tree.bodies[2].inertia.h *= 1.1;
  off.tree.bodies[2].inertia.I *= 1.1;
  const FiveBar<double>::Pose pose = PoseAt(FiveBarPlatform::HomePose());
  const Mat<double, 2, 2> M = model_.CalcMassMatrix(pose);
  EXPECT_GT((TreeTerms(off, TreeCoordinates(model_, pose), Vec2<double>::Zero()).M - M).norm(), 1e-3 * M.norm());
}

TEST(ClosedTreeCheckTest, AMobilityThatIsNotTheActuatedCountNamesBothNumbers) {
  ClosedTree<double> ct = FiveBarTree(testing::FiveBarTreeParams());
  ct.actuated = {0};
  ct.passive = {1, 2, 3};
  const Eigen::VectorXd home = Eigen::VectorXd::Map(FiveBarPlatform::HomePose().data(), 2);
  Eigen::VectorXd q0(4);
  q0 << 1.9, 1.0, 1.2, -1.0;
  try {
    AssembleClosedTree(&ct, home, q0);
    FAIL() << "no error";
  } catch (const FieldError& e) {
    EXPECT_EQ(e.field(), "actuated");
    EXPECT_EQ(e.message(), "the mechanism's mobility is 2 (4 joint coordinates, closures of rank 2), but 1 joints are "
                           "actuated");
  }
  // A home the loops cannot reach: farther than the two links.
  ct = FiveBarTree(testing::FiveBarTreeParams());
  const Eigen::VectorXd far = Eigen::Vector2d(0.0, 0.7);
  try {
    AssembleClosedTree(&ct, far, q0);
    FAIL() << "no error";
  } catch (const FieldError& e) {
    EXPECT_EQ(e.field(), "home");
  }
}

}  // namespace
}  // namespace fassmc
