// The five-bar of models/mechanisms/five_bar.h built as a closed tree: four
// revolute joints and one point closure, for the tests that compare the
// generic mechanism with the hand-written one.
#pragma once

#include <cmath>

#include "models/active_joint_model.h"
#include "models/mechanisms/five_bar.h"
#include "models/tree/closed_tree.h"

namespace fassmc {
namespace testing {

constexpr int kQ = 12;
using Vq = TreeVec<double, kQ>;
using Mq = TreeMat<double, kQ>;

inline TreeBody<double> Link(int parent, const Vec3<double>& origin, double m, double com, double izz) {
  TreeBody<double> b;
  b.parent = parent;
  b.type = TreeJointType::kRevolute;
  b.X_tree = Transform<double>::FromPose(Mat3<double>::Identity(), origin);
  b.axis = Vec3<double>::UnitZ();
  const Mat3<double> I_c = Vec3<double>(izz, izz, izz).asDiagonal();
  b.inertia = SpatialInertia<double>::FromMassCom(m, Vec3<double>(com, 0, 0), I_c);
  return b;
}

inline TreeFrame<double> EndOf(int body, double l2) {
  return {"end", body, Transform<double>::FromPose(Mat3<double>::Identity(), Vec3<double>(l2, 0, 0))};
}

// FiveBar's robot as a tree: chain i is body 2i (theta_i, at A_i) and body
// 2i + 1 (psi_i - theta_i, at B_i); the payload at the end of chain 1,
// where chain 2 closes on it.
inline ClosedTree<double> FiveBarTree(const RobotParams<double>& p) {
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

inline RobotParams<double> FiveBarTreeParams() {
  RobotParams<double> p = FiveBarPlatform::DefaultParams();
  p.gravity = {0.3, -9.81};  // a tilted install, so every term of G shows
  return p;
}

// The tree's coordinates at the hand-written pose: q = (theta1, psi1 - theta1, theta2, psi2 - theta2).
inline Vq TreeCoordinates(const ActiveJointModel<FiveBar<double>>& model, const FiveBar<double>::Pose& pose) {
  const Vec2<double> psi = model.mechanism().CalcPassiveAngles(pose);
  Vq q(4);
  q << pose.theta[0], psi[0] - pose.theta[0], pose.theta[1], psi[1] - pose.theta[1];
  return q;
}

}  // namespace testing
}  // namespace fassmc
