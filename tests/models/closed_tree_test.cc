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

namespace fassmc {
namespace {

constexpr int kQ = 12;
using Vq = TreeVec<double, kQ>;
using Mq = TreeMat<double, kQ>;

TreeBody<double> Link(int parent, const Vec3<double>& origin, double m, double com, double izz) {
  TreeBody<double> b;
  b.parent = parent;
  b.type = TreeJointType::kRevolute;
  b.X_tree = Transform<double>::FromPose(Mat3<double>::Identity(), origin);
  b.axis = Vec3<double>::UnitZ();
  const Mat3<double> I_c = Vec3<double>(izz, izz, izz).asDiagonal();
  b.inertia = SpatialInertia<double>::FromMassCom(m, Vec3<double>(com, 0, 0), I_c);
  return b;
}

TreeFrame<double> EndOf(int body, double l2) {
  return {"end", body, Transform<double>::FromPose(Mat3<double>::Identity(), Vec3<double>(l2, 0, 0))};
}

// FiveBar's robot as a tree: chain i is body 2i (theta_i, at A_i) and body
// 2i + 1 (psi_i - theta_i, at B_i); the payload at the end of chain 1,
// where chain 2 closes on it.
ClosedTree<double> FiveBarTree(const RobotParams<double>& p) {
  ClosedTree<double> ct;
  for (int i = 0; i < 2; ++i) {
    const double a = p.alpha_deg[i] * M_PI / 180;
    ct.tree.bodies.push_back(Link(-1, Vec3<double>(p.R_b * std::cos(a), p.R_b * std::sin(a), 0), p.m1, p.r1, p.I1));
    ct.tree.bodies.push_back(Link(2 * i, Vec3<double>(p.l1, 0, 0), p.m2, p.r2, p.I2));
  }
  SpatialInertia<double>& distal = ct.tree.bodies[1].inertia;
  distal = distal + SpatialInertia<double>::FromMassCom(p.m_p, Vec3<double>(p.l2, 0, 0), Mat3<double>::Zero());
  ct.tree.gravity = Vec3<double>(p.gravity[0], p.gravity[1], 0);
  ct.closures.push_back({EndOf(1, p.l2), EndOf(3, p.l2)});
  ct.actuated = {0, 2};
  ct.passive = {1, 3};
  ct.task = EndOf(1, p.l2);
  ct.coordinates = {TaskCoordinate::kX, TaskCoordinate::kY};
  return ct;
}

RobotParams<double> Params() {
  RobotParams<double> p = FiveBarPlatform::DefaultParams();
  p.gravity = {0.3, -9.81};  // a tilted install, so every term of G shows
  return p;
}

// The tree's coordinates at the hand-written pose: q = (theta1, psi1 - theta1, theta2, psi2 - theta2).
Vq TreeCoordinates(const ActiveJointModel<FiveBar<double>>& model, const FiveBar<double>::Pose& pose) {
  const Vec2<double> psi = model.mechanism().CalcPassiveAngles(pose);
  Vq q(4);
  q << pose.theta[0], psi[0] - pose.theta[0], pose.theta[1], psi[1] - pose.theta[1];
  return q;
}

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
  RobotParams<double> params_ = Params();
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
  ClosedTree<double> ct = FiveBarTree(Params());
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
  ct = FiveBarTree(Params());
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
