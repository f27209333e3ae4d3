// The rigid-body-tree algorithms (models/tree/tree_dynamics.h) and the
// spatial algebra under them (models/tree/spatial.h): the transforms and
// inertias against Featherstone's 6x6 matrices; a pendulum and a planar 2R
// arm against their closed forms (and a 10 % heavier link failing the
// latter); on a random branching tree, the mass matrix symmetric positive
// definite, RNEA = H q'' + bias, the Coriolis and gravity forces equal to
// the Lagrange terms, the power balance, the Jacobian and bias acceleration
// equal to derivatives of the pose; Jets give the double values and the
// time derivatives.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "models/tree/tree_dynamics.h"
#include "test_util.h"

namespace fassmc {
namespace {

using testing::Jet1;
using testing::MakeJet;

constexpr int kMaxQ = 8;
constexpr double kPi = 3.14159265358979323846;
using Tree = KinematicTree<double>;
using Kin = TreeKinematics<double, kMaxQ>;
using VecQ = TreeVec<double, kMaxQ>;
using MatQ = TreeMat<double, kMaxQ>;
using Vec3d = Vec3<double>;
using Vec6d = Vec6<double>;
using Mat3d = Mat3<double>;
using Mat6d = Mat6<double>;

// ---------------------------------------------------------------------------
// Helpers.

double Uniform(std::mt19937* rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(*rng);
}
template <int N>
Vec<double, N> RandomFixed(std::mt19937* rng, double scale) {
  return testing::RandomVector<N>(rng, scale);
}
VecQ RandomQ(std::mt19937* rng, int n, double scale) {
  VecQ v(n);
  for (int i = 0; i < n; ++i) v[i] = Uniform(rng, -scale, scale);
  return v;
}
Mat3d RandomRotation(std::mt19937* rng) {
  return RotationRpy(Uniform(rng, -kPi, kPi), Uniform(rng, -kPi, kPi), Uniform(rng, -kPi, kPi));
}
Transform<double> RandomTransform(std::mt19937* rng) {
  return Transform<double>::FromPose(RandomRotation(rng), RandomFixed<3>(rng, 0.5));
}
// A physically valid rigid body: positive mass, and principal moments made
// from positive second moments d (J = (d2 + d3, d1 + d3, d1 + d2)), so they
// satisfy the triangle inequality; turned by a random rotation.
SpatialInertia<double> RandomInertia(std::mt19937* rng) {
  const double m = Uniform(rng, 0.5, 3.0);
  Vec3d d;
  for (int k = 0; k < 3; ++k) d[k] = m * Uniform(rng, 0.002, 0.05);
  const Mat3d R = RandomRotation(rng);
  const Mat3d I_c = R * Vec3d(d[1] + d[2], d[0] + d[2], d[0] + d[1]).asDiagonal() * R.transpose();
  return SpatialInertia<double>::FromMassCom(m, RandomFixed<3>(rng, 0.3), I_c);
}

// Featherstone's 6x6 matrix of the motion transform X = [E 0; -E [r]x E].
Mat6d MotionMatrix(const Transform<double>& X) {
  Mat6d M = Mat6d::Zero();
  M.topLeftCorner<3, 3>() = X.E;
  M.bottomLeftCorner<3, 3>() = -X.E * Skew(X.r);
  M.bottomRightCorner<3, 3>() = X.E;
  return M;
}

// The vector of the skew part of W: W = [w]x gives w.
Vec3d Vee(const Mat3d& W) {
  return 0.5 * Vec3d(W(2, 1) - W(1, 2), W(0, 2) - W(2, 0), W(1, 0) - W(0, 1));
}

Kin KinematicsAt(const Tree& tree, const VecQ& q) {
  Kin ws;
  CalcTreeKinematics(tree, q, &ws);
  return ws;
}
Kin KinematicsAt(const Tree& tree, const VecQ& q, const VecQ& qd) {
  Kin ws;
  CalcTreeKinematics(tree, q, qd, &ws);
  return ws;
}

// |a - b| relative to |b| (or absolute below 1).
template <class A, class B>
double RelErr(const A& a, const B& b) {
  return (a - b).norm() / std::max(1.0, b.norm());
}

TreeBody<double> Body(int parent, TreeJointType type, const Transform<double>& X_tree, const Vec3d& axis,
                      const SpatialInertia<double>& inertia) {
  TreeBody<double> b;
  b.parent = parent;
  b.type = type;
  b.X_tree = X_tree;
  b.axis = axis;
  b.inertia = inertia;
  return b;
}

// A branching tree of 7 bodies, revolute and prismatic joints about random
// axes, random joint placements and inertias, gravity off the base's axes:
//   0 - 1 - 2,  1 - 3 - 6,  0 - 4 - 5.
Tree RandomTree(std::mt19937* rng) {
  const int parents[] = {-1, 0, 1, 1, 0, 4, 3};
  const TreeJointType R = TreeJointType::kRevolute, P = TreeJointType::kPrismatic;
  const TreeJointType types[] = {R, P, R, R, P, R, R};
  Tree tree;
  for (int i = 0; i < 7; ++i) {
    tree.bodies.push_back(Body(parents[i], types[i], RandomTransform(rng), RandomFixed<3>(rng, 1.0).normalized(),
                               RandomInertia(rng)));
  }
  tree.gravity = Vec3d(0.4, -0.3, -9.8);
  return tree;
}

// Frames on a leaf, on a middle body, on the root and on the base.
std::vector<TreeFrame<double>> RandomFrames(std::mt19937* rng) {
  return {{"leaf", 6, RandomTransform(rng)},
          {"middle", 3, RandomTransform(rng)},
          {"root", 0, RandomTransform(rng)},
          {"base", -1, RandomTransform(rng)}};
}

// ---------------------------------------------------------------------------
// Spatial algebra.

TEST(SpatialTest, TransformCompositionInverseAndActionsMatchTheir6x6Matrices) {
  std::mt19937 rng(1);
  for (int trial = 0; trial < 20; ++trial) {
    const Transform<double> X1 = RandomTransform(&rng), X2 = RandomTransform(&rng);
    const Mat6d M1 = MotionMatrix(X1), M2 = MotionMatrix(X2);
    EXPECT_LT((MotionMatrix(X2 * X1) - M2 * M1).norm(), 1e-12);
    EXPECT_LT((MotionMatrix(X1.Inverse()) - M1.inverse()).norm(), 1e-12);
    const Vec6d m = RandomFixed<6>(&rng, 1.0), f = RandomFixed<6>(&rng, 1.0);
    EXPECT_LT((X1.ApplyMotion(m) - M1 * m).norm(), 1e-12);
    EXPECT_LT((X1.InverseMotion(m) - M1.inverse() * m).norm(), 1e-12);
    EXPECT_LT((X1.ApplyForce(f) - M1.inverse().transpose() * f).norm(), 1e-12);
    EXPECT_LT((X1.InverseForce(f) - M1.transpose() * f).norm(), 1e-12);
    // FromPose: B's origin p is B's point 0; B's x axis ends at p + R e_x.
    const Mat3d R = RandomRotation(&rng);
    const Vec3d p = RandomFixed<3>(&rng, 1.0);
    const Transform<double> X = Transform<double>::FromPose(R, p);
    EXPECT_LT(X.ApplyPoint(p).norm(), 1e-12);
    EXPECT_LT((X.InversePoint(Vec3d::UnitX()) - (p + R.col(0))).norm(), 1e-12);
    EXPECT_LT((X.Rotation() - R).norm(), 1e-15);
  }
}

TEST(SpatialTest, InertiaMatrixAndInParentMatchFeatherstonesFormulas) {
  std::mt19937 rng(2);
  for (int trial = 0; trial < 20; ++trial) {
    const double m = Uniform(&rng, 0.5, 3.0);
    const Vec3d c = RandomFixed<3>(&rng, 0.5);
    const Mat3d I_c = RandomInertia(&rng).I;  // some symmetric matrix
    const SpatialInertia<double> I = SpatialInertia<double>::FromMassCom(m, c, I_c);
    // I = [I_c + m cx cx^T, m cx; m cx^T, m 1].
    const Mat3d cx = Skew(c);
    Mat6d expected;
    expected << I_c + m * cx * cx.transpose(), m * cx, m * cx.transpose(), m * Mat3d::Identity();
    EXPECT_LT((I.Matrix() - expected).norm(), 1e-12);
    const Vec6d v = RandomFixed<6>(&rng, 1.0);
    EXPECT_LT((I.Apply(v) - expected * v).norm(), 1e-12);
    // In the parent frame A (X from A to B): X^T I X.
    const Transform<double> X = RandomTransform(&rng);
    const Mat6d MX = MotionMatrix(X);
    EXPECT_LT((I.InParent(X).Matrix() - MX.transpose() * expected * MX).norm(), 1e-12);
  }
}

TEST(SpatialTest, CrossForceIsMinusTransposeOfCrossMotion) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    const Vec6d v = RandomFixed<6>(&rng, 1.0);
    Mat6d crm, crf;
    for (int k = 0; k < 6; ++k) {
      crm.col(k) = CrossMotion(v, Vec6d(Vec6d::Unit(k)));
      crf.col(k) = CrossForce(v, Vec6d(Vec6d::Unit(k)));
    }
    // crm(v) = [wx 0; vx wx].
    Mat6d expected = Mat6d::Zero();
    expected.topLeftCorner<3, 3>() = Skew(Vec3d(v.head<3>()));
    expected.bottomRightCorner<3, 3>() = Skew(Vec3d(v.head<3>()));
    expected.bottomLeftCorner<3, 3>() = Skew(Vec3d(v.tail<3>()));
    EXPECT_LT((crm - expected).norm(), 1e-15);
    EXPECT_LT((crf + crm.transpose()).norm(), 1e-15);
  }
}

// ---------------------------------------------------------------------------
// Closed forms.

// A pendulum turning about z, its centre of mass at l along its x axis, in
// gravity g along -y: H = I_zz + m l^2, V = m g l sin q, G = m g l cos q.
TEST(PendulumTest, MassGravityTorqueAndTipKinematicsMatchTheHandDerivation) {
  const double m = 2.0, l = 0.7, g = 9.81, L = 1.1, I_zz = 0.03;
  const Mat3d I_c = Vec3d(0.01, 0.02, I_zz).asDiagonal();
  Tree tree;
  tree.bodies.push_back(Body(-1, TreeJointType::kRevolute, {}, Vec3d::UnitZ(),
                             SpatialInertia<double>::FromMassCom(m, Vec3d(l, 0, 0), I_c)));
  tree.gravity = Vec3d(0, -g, 0);
  const TreeFrame<double> tip{"tip", 0, Transform<double>::FromPose(Mat3d::Identity(), Vec3d(L, 0, 0))};
  std::mt19937 rng(4);
  for (int trial = 0; trial < 10; ++trial) {
    const double q = Uniform(&rng, -kPi, kPi), qd = Uniform(&rng, -2, 2), qdd = Uniform(&rng, -2, 2);
    const Kin ws = KinematicsAt(tree, VecQ::Constant(1, q), VecQ::Constant(1, qd));
    const double H = I_zz + m * l * l, G = m * g * l * std::cos(q);
    EXPECT_NEAR(CalcMassMatrix(tree, ws)(0, 0), H, 1e-12);
    EXPECT_NEAR(CalcGravityForces(tree, ws)[0], G, 1e-12);
    EXPECT_NEAR(CalcBiasForces(tree, ws)[0], G, 1e-12);  // one joint: no Coriolis force
    EXPECT_NEAR(CalcInverseDynamics(tree, ws, VecQ::Constant(1, qdd))[0], H * qdd + G, 1e-12);
    EXPECT_NEAR(CalcPotentialEnergy(tree, ws), m * g * l * std::sin(q), 1e-12);
    EXPECT_NEAR(CalcKineticEnergy(tree, ws), 0.5 * H * qd * qd, 1e-12);
    // The tip on a circle of radius L.
    const double c = std::cos(q), s = std::sin(q);
    EXPECT_LT((CalcFramePose(ws, tip).Origin() - Vec3d(L * c, L * s, 0)).norm(), 1e-12);
    Vec6d J, a;
    J << 0, 0, 1, -L * s, L * c, 0;
    a << 0, 0, 0, -L * c * qd * qd, -L * s * qd * qd, 0;
    EXPECT_LT((CalcFrameJacobian(tree, ws, tip) - J).norm(), 1e-12);
    EXPECT_LT((CalcFrameBiasAcceleration(tree, ws, tip) - a).norm(), 1e-12);
  }
}

// A planar 2R arm: links of lengths l1, l2 turning about z, centres of mass
// at lc1, lc2 along them, gravity -g along y.
struct Arm2R {
  double m1 = 1.3, m2 = 0.8, l1 = 0.6, lc1 = 0.25, lc2 = 0.3, I1 = 0.04, I2 = 0.02, g = 9.81;

  Tree MakeTree() const {
    Tree tree;
    const Mat3d I1_c = Vec3d(0.01, 0.03, I1).asDiagonal(), I2_c = Vec3d(0.005, 0.015, I2).asDiagonal();
    const TreeJointType R = TreeJointType::kRevolute;
    tree.bodies.push_back(
        Body(-1, R, {}, Vec3d::UnitZ(), SpatialInertia<double>::FromMassCom(m1, Vec3d(lc1, 0, 0), I1_c)));
    tree.bodies.push_back(Body(0, R, Transform<double>::FromPose(Mat3d::Identity(), Vec3d(l1, 0, 0)),
                               Vec3d::UnitZ(), SpatialInertia<double>::FromMassCom(m2, Vec3d(lc2, 0, 0), I2_c)));
    tree.gravity = Vec3d(0, -g, 0);
    return tree;
  }
  // The textbook mass matrix (Spong, Hutchinson, Vidyasagar, eq. 7.87).
  Mat<double, 2, 2> MassMatrix(const Vec2<double>& q) const {
    const double c2 = std::cos(q[1]);
    Mat<double, 2, 2> M;
    M(0, 0) = m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2 + 2 * l1 * lc2 * c2) + I1 + I2;
    M(0, 1) = M(1, 0) = m2 * (lc2 * lc2 + l1 * lc2 * c2) + I2;
    M(1, 1) = m2 * lc2 * lc2 + I2;
    return M;
  }
  // C(q, q') q' with h = -m2 l1 lc2 sin q2: (h (2 q1' q2' + q2'^2), -h q1'^2).
  Vec2<double> Coriolis(const Vec2<double>& q, const Vec2<double>& qd) const {
    const double h = -m2 * l1 * lc2 * std::sin(q[1]);
    return Vec2<double>(h * (2 * qd[0] * qd[1] + qd[1] * qd[1]), -h * qd[0] * qd[0]);
  }
  Vec2<double> Gravity(const Vec2<double>& q) const {
    const double c12 = std::cos(q[0] + q[1]);
    return Vec2<double>((m1 * lc1 + m2 * l1) * g * std::cos(q[0]) + m2 * lc2 * g * c12, m2 * lc2 * g * c12);
  }
};

// The largest relative error of the tree's H, C q' and G against the closed form, over random states.
double WorstError2R(const Arm2R& arm, const Tree& tree) {
  std::mt19937 rng(5);
  double worst = 0.0;
  for (int trial = 0; trial < 20; ++trial) {
    const Vec2<double> q = RandomFixed<2>(&rng, kPi), qd = RandomFixed<2>(&rng, 2.0);
    const Kin ws = KinematicsAt(tree, VecQ(q), VecQ(qd));
    worst = std::max(worst, RelErr(CalcMassMatrix(tree, ws), arm.MassMatrix(q)));
    worst = std::max(worst, RelErr(CalcCoriolisForces(tree, ws), arm.Coriolis(q, qd)));
    worst = std::max(worst, RelErr(CalcGravityForces(tree, ws), arm.Gravity(q)));
  }
  return worst;
}

constexpr double kTol2R = 1e-12;

TEST(Planar2RTest, MassMatrixCoriolisAndGravityMatchTheClosedForm) {
  const Arm2R arm;
  EXPECT_LT(WorstError2R(arm, arm.MakeTree()), kTol2R);
}

// Negative control: link 2 10 % heavier in the tree (its whole inertia) than
// in the closed form; the comparison above must catch it.
TEST(Planar2RTest, TenPercentHeavierLinkFailsTheClosedForm) {
  const Arm2R arm;
  Tree tree = arm.MakeTree();
  SpatialInertia<double>& I = tree.bodies[1].inertia;
  I = {1.1 * I.m, 1.1 * I.h, 1.1 * I.I};
  EXPECT_GT(WorstError2R(arm, tree), 100 * kTol2R);
}

// ---------------------------------------------------------------------------
// A random branching tree.

TEST(RandomTreeTest, MassMatrixIsSymmetricPositiveDefinite) {
  std::mt19937 rng(6);
  const Tree tree = RandomTree(&rng);
  for (int trial = 0; trial < 20; ++trial) {
    const MatQ H = CalcMassMatrix(tree, KinematicsAt(tree, RandomQ(&rng, 7, kPi)));
    EXPECT_LE((H - H.transpose()).norm(), 1e-14 * H.norm());
    Eigen::SelfAdjointEigenSolver<MatQ> eig(H);
    EXPECT_GT(eig.eigenvalues().minCoeff(), 1e-6);
  }
}

TEST(RandomTreeTest, InverseDynamicsIsMassMatrixTimesAccelerationPlusBias) {
  std::mt19937 rng(7);
  const Tree tree = RandomTree(&rng);
  for (int trial = 0; trial < 20; ++trial) {
    const VecQ q = RandomQ(&rng, 7, kPi), qd = RandomQ(&rng, 7, 2.0), qdd = RandomQ(&rng, 7, 3.0);
    const Kin ws = KinematicsAt(tree, q, qd);
    const VecQ bias = CalcBiasForces(tree, ws);
    EXPECT_LT(RelErr(CalcInverseDynamics(tree, ws, qdd), CalcMassMatrix(tree, ws) * qdd + bias), 1e-12);
    EXPECT_LT(RelErr(bias, CalcCoriolisForces(tree, ws) + CalcGravityForces(tree, ws)), 1e-12);
    // The position pass alone gives the same G.
    EXPECT_LT(RelErr(CalcGravityForces(tree, KinematicsAt(tree, q)), CalcGravityForces(tree, ws)), 1e-15);
  }
}

// Lagrange's equations: C q' = (dH/dt) q' - d/dq (1/2 q'^T H q') and
// G = dV/dq, the derivatives by central differences.
TEST(RandomTreeTest, CoriolisAndGravityForcesAreTheLagrangeTerms) {
  std::mt19937 rng(8);
  const Tree tree = RandomTree(&rng);
  const double h = 1e-5;
  for (int trial = 0; trial < 10; ++trial) {
    const VecQ q = RandomQ(&rng, 7, kPi), qd = RandomQ(&rng, 7, 2.0);
    const auto H_at = [&](const VecQ& x) { return MatQ(CalcMassMatrix(tree, KinematicsAt(tree, x))); };
    const MatQ dH = (H_at(q + h * qd) - H_at(q - h * qd)) / (2 * h);
    VecQ dT(7), dV(7);
    for (int k = 0; k < 7; ++k) {
      const VecQ e = h * VecQ::Unit(7, k);
      dT[k] = 0.5 * qd.dot((H_at(q + e) - H_at(q - e)) * qd) / (2 * h);
      dV[k] = (CalcPotentialEnergy(tree, KinematicsAt(tree, q + e)) -
               CalcPotentialEnergy(tree, KinematicsAt(tree, q - e))) / (2 * h);
    }
    const Kin ws = KinematicsAt(tree, q, qd);
    EXPECT_LT(RelErr(CalcCoriolisForces(tree, ws), VecQ(dH * qd - dT)), 1e-6);
    EXPECT_LT(RelErr(CalcGravityForces(tree, ws), dV), 1e-6);
  }
}

// Along the motion q'' = H^-1 (tau - C q' - G), d(T + V)/dt = q' . tau
// (the time derivative by central differences of the second-order Taylor
// motion, which agrees with the true one to O(t^3)).
TEST(RandomTreeTest, PowerBalanceHoldsAlongTheMotion) {
  std::mt19937 rng(9);
  const Tree tree = RandomTree(&rng);
  const double h = 1e-5;
  for (int trial = 0; trial < 10; ++trial) {
    const VecQ q = RandomQ(&rng, 7, kPi), qd = RandomQ(&rng, 7, 2.0), tau = RandomQ(&rng, 7, 20.0);
    const Kin ws = KinematicsAt(tree, q, qd);
    const VecQ qdd = CalcMassMatrix(tree, ws).llt().solve(tau - CalcBiasForces(tree, ws));
    const auto energy = [&](double t) {
      const Kin w = KinematicsAt(tree, VecQ(q + t * qd + 0.5 * t * t * qdd), VecQ(qd + t * qdd));
      return CalcKineticEnergy(tree, w) + CalcPotentialEnergy(tree, w);
    };
    const double power = (energy(h) - energy(-h)) / (2 * h);
    EXPECT_NEAR(power, qd.dot(tau), 1e-6 * qd.norm() * tau.norm());
  }
}

TEST(RandomTreeTest, KineticEnergyIsHalfQdHQd) {
  std::mt19937 rng(10);
  const Tree tree = RandomTree(&rng);
  for (int trial = 0; trial < 20; ++trial) {
    const VecQ q = RandomQ(&rng, 7, kPi), qd = RandomQ(&rng, 7, 2.0);
    const Kin ws = KinematicsAt(tree, q, qd);
    const double expected = 0.5 * qd.dot(CalcMassMatrix(tree, ws) * qd);
    EXPECT_NEAR(CalcKineticEnergy(tree, ws), expected, 1e-12 * expected);
  }
}

// [omega; v_o] = J q' against the pose along q + q' t by central differences
// (omega from dR/dt R^T = [omega]x); joints off the frame's path give zero columns.
TEST(RandomTreeTest, FrameJacobianIsTheDerivativeOfThePose) {
  std::mt19937 rng(11);
  const Tree tree = RandomTree(&rng);
  const auto frames = RandomFrames(&rng);
  const double h = 1e-6;
  for (int trial = 0; trial < 10; ++trial) {
    const VecQ q = RandomQ(&rng, 7, kPi), qd = RandomQ(&rng, 7, 2.0);
    for (const auto& frame : frames) {
      const Transform<double> pose = CalcFramePose(KinematicsAt(tree, q), frame);
      const Transform<double> ahead = CalcFramePose(KinematicsAt(tree, VecQ(q + h * qd)), frame);
      const Transform<double> behind = CalcFramePose(KinematicsAt(tree, VecQ(q - h * qd)), frame);
      Vec6d expected;
      expected << Vee((ahead.Rotation() - behind.Rotation()) / (2 * h) * pose.Rotation().transpose()),
          (ahead.Origin() - behind.Origin()) / (2 * h);
      const FrameJacobian<double, kMaxQ> J = CalcFrameJacobian(tree, KinematicsAt(tree, q), frame);
      EXPECT_LT(RelErr(J * qd, expected), 1e-7) << frame.name;
    }
  }
  // The leaf (body 6: path 6, 3, 1, 0) does not move with joints 2, 4, 5.
  const auto J = CalcFrameJacobian(tree, KinematicsAt(tree, RandomQ(&rng, 7, kPi)), frames[0]);
  for (int j : {2, 4, 5}) EXPECT_EQ(J.col(j).norm(), 0.0);
  for (int j : {0, 1, 3, 6}) EXPECT_GT(J.col(j).norm(), 0.0);
}

// J' q' = d/dt (J(q(t)) q') along q(t) = q + q' t, by central differences;
// and at q'' != 0 the frame's classical acceleration J q'' + J' q' equals the
// second difference of its origin along q + q' t + q'' t^2 / 2.
TEST(RandomTreeTest, FrameBiasAccelerationIsTheDerivativeOfJQd) {
  std::mt19937 rng(12);
  const Tree tree = RandomTree(&rng);
  const auto frames = RandomFrames(&rng);
  for (int trial = 0; trial < 10; ++trial) {
    const VecQ q = RandomQ(&rng, 7, kPi), qd = RandomQ(&rng, 7, 2.0), qdd = RandomQ(&rng, 7, 2.0);
    for (const auto& frame : frames) {
      const double h = 1e-5;
      const auto Jqd = [&](double t) {
        return Vec6d(CalcFrameJacobian(tree, KinematicsAt(tree, VecQ(q + t * qd)), frame) * qd);
      };
      const Kin ws = KinematicsAt(tree, q, qd);
      const Vec6d bias = CalcFrameBiasAcceleration(tree, ws, frame);
      EXPECT_LT(RelErr(bias, Vec6d((Jqd(h) - Jqd(-h)) / (2 * h))), 1e-6) << frame.name;
      const double k = 1e-4;
      const auto origin = [&](double t) {
        return CalcFramePose(KinematicsAt(tree, VecQ(q + t * qd + 0.5 * t * t * qdd)), frame).Origin();
      };
      const Vec3d accel = (origin(k) - 2 * origin(0) + origin(-k)) / (k * k);
      const Vec6d total = CalcFrameJacobian(tree, ws, frame) * qdd + bias;
      EXPECT_LT(RelErr(Vec3d(total.tail<3>()), accel), 1e-5) << frame.name;
    }
  }
}

// ---------------------------------------------------------------------------
// Jets.

// A few roundings of a double, relative.
constexpr double kRounding = 1e-14;

// With q(t) = q + q' t as Jets, the derivatives of V and of RNEA (q', q''
// fixed) equal central differences, and the values equal the double ones
// to rounding; so do those of H, J, the frame's bias acceleration and T.
TEST(RandomTreeTest, JetsGiveTheDoubleValuesAndTheTimeDerivatives) {
  std::mt19937 rng(13);
  const Tree tree = RandomTree(&rng);
  const KinematicTree<Jet1> jet_tree = tree.Cast<Jet1>();
  const TreeFrame<double> frame = RandomFrames(&rng)[0];
  const TreeFrame<Jet1> jet_frame = frame.Cast<Jet1>();
  const double h = 1e-6;
  for (int trial = 0; trial < 10; ++trial) {
    const VecQ q = RandomQ(&rng, 7, kPi), qd = RandomQ(&rng, 7, 2.0), qdd = RandomQ(&rng, 7, 3.0);
    TreeVec<Jet1, kMaxQ> qj(7), qdj(7), qddj(7);
    for (int i = 0; i < 7; ++i) qj[i] = MakeJet(q[i], qd[i]), qdj[i] = Jet1(qd[i]), qddj[i] = Jet1(qdd[i]);
    TreeKinematics<Jet1, kMaxQ> wj;
    CalcTreeKinematics(jet_tree, qj, qdj, &wj);
    const Kin ws = KinematicsAt(tree, q, qd);
    const auto V_at = [&](double t) { return CalcPotentialEnergy(tree, KinematicsAt(tree, VecQ(q + t * qd))); };
    const auto tau_at = [&](double t) {
      return VecQ(CalcInverseDynamics(tree, KinematicsAt(tree, VecQ(q + t * qd), qd), qdd));
    };
    // Derivatives.
    const Jet1 V = CalcPotentialEnergy(jet_tree, wj);
    EXPECT_NEAR(V.v[0], (V_at(h) - V_at(-h)) / (2 * h), 1e-7 * std::max(1.0, std::abs(V.v[0])));
    const TreeVec<Jet1, kMaxQ> tau = CalcInverseDynamics(jet_tree, wj, qddj);
    VecQ dtau(7), tau_value(7);
    for (int i = 0; i < 7; ++i) dtau[i] = tau[i].v[0], tau_value[i] = tau[i].a;
    EXPECT_LT(RelErr(dtau, VecQ((tau_at(h) - tau_at(-h)) / (2 * h))), 1e-7);
    // Values: the same operations on the same numbers; only Eigen's
    // vectorized sums of doubles (SSE2) may add in another order than the
    // Jets' scalar ones, a rounding apart (exactly equal without SIMD).
    EXPECT_NEAR(V.a, CalcPotentialEnergy(tree, ws), kRounding * std::abs(V.a));
    EXPECT_LT(RelErr(tau_value, CalcInverseDynamics(tree, ws, qdd)), kRounding);
    const auto value = [](const Jet1& x) { return x.a; };
    EXPECT_LT(RelErr(MatQ(CalcMassMatrix(jet_tree, wj).unaryExpr(value)), CalcMassMatrix(tree, ws)), kRounding);
    EXPECT_LT(RelErr(FrameJacobian<double, kMaxQ>(CalcFrameJacobian(jet_tree, wj, jet_frame).unaryExpr(value)),
                     CalcFrameJacobian(tree, ws, frame)),
              kRounding);
    EXPECT_LT(RelErr(Vec6d(CalcFrameBiasAcceleration(jet_tree, wj, jet_frame).unaryExpr(value)),
                     CalcFrameBiasAcceleration(tree, ws, frame)),
              kRounding);
    const double kinetic = CalcKineticEnergy(tree, ws);
    EXPECT_NEAR(CalcKineticEnergy(jet_tree, wj).a, kinetic, kRounding * kinetic);
  }
}

}  // namespace
}  // namespace fassmc
