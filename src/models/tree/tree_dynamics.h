// The rigid-body-tree algorithms of Featherstone (Rigid Body Dynamics
// Algorithms, 2008) on a KinematicTree: kinematics, the recursive
// Newton-Euler inverse dynamics (RNEA, table 5.1), the composite-rigid-body
// mass matrix (CRBA, table 6.2), frame poses, Jacobians and bias
// accelerations, and the energies. Together they give the joint-space model
//   H(q) q'' + C(q, q') q' + G(q) = tau.
// The dynamics run in base coordinates (docs/urdf.md#the-tree): every
// velocity, acceleration, force and inertia is expressed in the base frame,
// so the passes add and never transform, and each body's inertia is turned
// into base coordinates once per configuration.
//
// Templated on the scalar T (double, Jets, the reverse-mode scalar) and on a
// capacity kMaxQ: every vector and array has a fixed maximum size and the
// tree's size at run time, so nothing allocates on the heap. A
// TreeKinematics workspace holds what the position (and velocity) pass
// computed at one state; the other functions read it and never change it.
#pragma once

#include <Eigen/Geometry>

#include <array>
#include <cassert>
#include <cmath>
#include <type_traits>

#include "common/eigen_types.h"
#include "models/tree/kinematic_tree.h"
#include "models/tree/spatial.h"

namespace fassmc {

// A joint-space vector (q, q', q'', tau) of at most kMaxQ coordinates.
template <typename T, int kMaxQ>
using TreeVec = Eigen::Matrix<T, Eigen::Dynamic, 1, 0, kMaxQ, 1>;
// A joint-space matrix (the mass matrix H) of at most kMaxQ x kMaxQ.
template <typename T, int kMaxQ>
using TreeMat = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxQ, kMaxQ>;
// A frame's Jacobian: 6 rows (angular, then linear velocity), one column per joint.
template <typename T, int kMaxQ>
using FrameJacobian = Eigen::Matrix<T, 6, Eigen::Dynamic, 0, 6, kMaxQ>;

// The kinematics of a tree at one state; entry i is body i's, for
// i < num_q. Filled by CalcTreeKinematics.
template <typename T, int kMaxQ>
struct TreeKinematics {
  std::array<Transform<T>, kMaxQ> X_base;  // base frame -> body's frame
  std::array<Vec6<T>, kMaxQ> S_base;       // the joint's motion subspace, in base coordinates
  // The velocity pass (has_velocity), in base coordinates:
  std::array<Vec6<T>, kMaxQ> v;       // the body's spatial velocity
  std::array<Vec6<T>, kMaxQ> c;       // its velocity-product acceleration v_i x (S_i q'_i)
  std::array<Vec6<T>, kMaxQ> c_base;  // the sum of c over body i and its ancestors: its acceleration at q'' = 0
  // The bodies' inertias in base coordinates, of the tree `inertias_of`
  // (CalcTreeInertias); the dynamics make their own when it is another.
  using Inertias = std::array<SpatialInertia<T>, kMaxQ>;
  Inertias I_base;
  const void* inertias_of = nullptr;
  int num_q = 0;
  bool has_velocity = false;  // v and c are set (the call with q')
};

namespace internal {

// X_up = X_J(q) X_tree: the parent's frame -> the body's, the joint moved
// by q (X_J revolute: turned by q about the axis, E_J = R^T with Rodrigues'
// R^T e = cos(q) e - sin(q) (a x e) + (1 - cos(q)) (a . e) a for each column
// e of E_tree; prismatic: shifted by q along it, r = r_tree + E_tree^T q a).
template <typename T>
FASSMC_SPATIAL_INLINE Transform<T> JointTransformUp(const TreeBody<T>& body, const T& q) {
  using std::cos;
  using std::sin;
  Transform<T> up;
  const Transform<T>& tree = body.X_tree;
  if (body.type == TreeJointType::kRevolute) {
    const T c = cos(q), s = sin(q), one_c = T(1) - c;
    const Vec3<T>& a = body.axis;
    for (int k = 0; k < 3; ++k) {
      const Vec3<T> e = tree.E.col(k);
      up.E.col(k) = c * e - s * a.cross(e) + (one_c * a.dot(e)) * a;
    }
    up.r = tree.r;
  } else {
    up.E = tree.E;
    up.r = tree.r + tree.E.transpose() * Vec3<T>(q * body.axis);
  }
  return up;
}

// The bodies' inertias at the workspace's position pass, in base coordinates.
template <int kMaxQ, typename T>
void InertiasInBase(const KinematicTree<T>& tree, const TreeKinematics<T, kMaxQ>& ws,
                    typename TreeKinematics<T, kMaxQ>::Inertias* out) {
  for (int i = 0; i < ws.num_q; ++i) (*out)[i] = tree.bodies[i].inertia.InParent(ws.X_base[i]);
}

// f(the bodies' inertias in base coordinates): the workspace's, when they
// are this tree's, else made here.
template <int kMaxQ, typename T, class F>
auto WithInertiasInBase(const KinematicTree<T>& tree, const TreeKinematics<T, kMaxQ>& ws, F&& f) {
  if (ws.inertias_of == &tree) return f(ws.I_base);
  typename TreeKinematics<T, kMaxQ>::Inertias local;
  InertiasInBase(tree, ws, &local);
  return f(local);
}

// The recursive Newton-Euler algorithm (RBDA table 5.1) in base
// coordinates with the base accelerating by a_0 = -(0, gravity):
// tau = H q'' + (C q' if with_velocity) + G. A null qdd stands for q'' = 0.
// Outward, a_i = a_parent + S_i q''_i + c_i and f_i = I_i a_i + v_i x* I_i v_i;
// inward, tau_i = S_i . f_i and the parent takes f_i as it is.
template <int kMaxQ, typename T>
TreeVec<T, kMaxQ> Rnea(const KinematicTree<T>& tree, const TreeKinematics<T, kMaxQ>& ws,
                       const TreeVec<T, kMaxQ>* qdd, const Vec3<T>& gravity, bool with_velocity) {
  const int n = tree.num_q();
  assert(n <= kMaxQ && n == ws.num_q && (!with_velocity || ws.has_velocity));
  assert(qdd == nullptr || qdd->size() == n);
  return WithInertiasInBase(tree, ws, [&](const auto& inertia) {
    Vec6<T> a_base = Vec6<T>::Zero();
    a_base.template tail<3>() = -gravity;
    std::array<Vec6<T>, kMaxQ> f;
    std::array<Vec6<T>, kMaxQ> a;
    for (int i = 0; i < n; ++i) {
      const int p = tree.bodies[i].parent;
      a[i] = p < 0 ? a_base : a[p];
      if (qdd != nullptr) a[i] += ws.S_base[i] * (*qdd)[i];
      if (with_velocity) a[i] += ws.c[i];
      f[i] = inertia[i].Apply(a[i]);
      if (with_velocity) f[i] += CrossForce(ws.v[i], inertia[i].Apply(ws.v[i]));
    }
    TreeVec<T, kMaxQ> tau(n);
    for (int i = n - 1; i >= 0; --i) {
      tau[i] = ws.S_base[i].dot(f[i]);
      const int p = tree.bodies[i].parent;
      if (p >= 0) f[p] += f[i];
    }
    return tau;
  });
}

// The velocity of the point at `origin` (base coordinates) under the
// spatial motion s = (w, s_v) in base coordinates: s_v + w x origin.
template <typename T>
FASSMC_SPATIAL_INLINE Vec3<T> OriginVelocity(const Vec6<T>& s, const Vec3<T>& origin) {
  return s.template tail<3>() + s.template head<3>().cross(origin);
}

}  // namespace internal

// The position pass: X_base[i] = X_J(q_i) X_tree[i] X_base[parent] (base ->
// body) and S_base[i], the joint's axis in base coordinates. Leaves
// has_velocity false and no inertias. q has tree.num_q() entries of scalar T.
template <int kMaxQ, typename T, typename DerivedQ>
void CalcTreeKinematics(const KinematicTree<T>& tree, const Eigen::MatrixBase<DerivedQ>& q,
                        TreeKinematics<T, kMaxQ>* ws) {
  static_assert(std::is_same<typename DerivedQ::Scalar, T>::value, "q must have the tree's scalar");
  const int n = tree.num_q();
  assert(n <= kMaxQ && q.size() == n);
  ws->num_q = n;
  ws->has_velocity = false;
  ws->inertias_of = nullptr;
  // Parents come before their children, so X_base of the parent is ready.
  for (int i = 0; i < n; ++i) {
    const TreeBody<T>& body = tree.bodies[i];
    assert(body.parent < i);
    const Transform<T> up = internal::JointTransformUp(body, T(q[i]));
    ws->X_base[i] = body.parent < 0 ? up : up * ws->X_base[body.parent];
    // X_base^-1 S with S = (axis, 0) (revolute) or (0, axis) (prismatic) in
    // the body's frame, where the joint's own motion leaves the axis fixed:
    // the axis turned into base coordinates (and, revolute, its moment about
    // the base's origin).
    const Transform<T>& xb = ws->X_base[i];
    const Vec3<T> axis_base = xb.E.transpose() * body.axis;
    if (body.type == TreeJointType::kRevolute) {
      ws->S_base[i].template head<3>() = axis_base;
      ws->S_base[i].template tail<3>() = xb.r.cross(axis_base);
    } else {
      ws->S_base[i].template head<3>().setZero();
      ws->S_base[i].template tail<3>() = axis_base;
    }
  }
}

// The bodies' inertias in base coordinates at the workspace's position
// pass, kept for the dynamics of `tree` (the mass matrix, RNEA, the kinetic
// energy) until the next position pass.
template <int kMaxQ, typename T>
void CalcTreeInertias(const KinematicTree<T>& tree, TreeKinematics<T, kMaxQ>* ws) {
  assert(tree.num_q() == ws->num_q);
  internal::InertiasInBase(tree, *ws, &ws->I_base);
  ws->inertias_of = &tree;
}

// The velocity pass on a workspace whose position pass is done, in base
// coordinates: v_i = v_parent + S_i q'_i (v = 0 for the base),
// c_i = v_i x (S_i q'_i) (crm: the rate of S_i, which moves with body i, is
// v_i x S_i) and c_base, the body's spatial acceleration at q'' = 0.
template <int kMaxQ, typename T, typename DerivedQd>
void CalcTreeVelocities(const KinematicTree<T>& tree, const Eigen::MatrixBase<DerivedQd>& qd,
                        TreeKinematics<T, kMaxQ>* ws) {
  static_assert(std::is_same<typename DerivedQd::Scalar, T>::value, "q' must have the tree's scalar");
  const int n = tree.num_q();
  assert(qd.size() == n && ws->num_q == n);
  for (int i = 0; i < n; ++i) {
    const int p = tree.bodies[i].parent;
    const Vec6<T> v_joint = ws->S_base[i] * T(qd[i]);
    ws->v[i] = p >= 0 ? Vec6<T>(ws->v[p] + v_joint) : v_joint;
    ws->c[i] = CrossMotion(ws->v[i], v_joint);
    ws->c_base[i] = p >= 0 ? Vec6<T>(ws->c_base[p] + ws->c[i]) : ws->c[i];
  }
  ws->has_velocity = true;
}

// The position and velocity passes at (q, q').
template <int kMaxQ, typename T, typename DerivedQ, typename DerivedQd>
void CalcTreeKinematics(const KinematicTree<T>& tree, const Eigen::MatrixBase<DerivedQ>& q,
                        const Eigen::MatrixBase<DerivedQd>& qd, TreeKinematics<T, kMaxQ>* ws) {
  CalcTreeKinematics(tree, q, ws);
  CalcTreeVelocities(tree, qd, ws);
}

// Inverse dynamics by RNEA (RBDA table 5.1): the joint forces
//   tau = H(q) q'' + C(q, q') q' + G(q)
// that give the accelerations qdd at the workspace's state, gravity
// included (as the base's acceleration a_0 = -(0, gravity)). Needs the
// velocity pass.
template <int kMaxQ, typename T, typename DerivedQdd>
TreeVec<T, kMaxQ> CalcInverseDynamics(const KinematicTree<T>& tree, const TreeKinematics<T, kMaxQ>& ws,
                                      const Eigen::MatrixBase<DerivedQdd>& qdd) {
  static_assert(std::is_same<typename DerivedQdd::Scalar, T>::value, "q'' must have the tree's scalar");
  const TreeVec<T, kMaxQ> qdd_vec = qdd;
  return internal::Rnea(tree, ws, &qdd_vec, tree.gravity, true);
}

// The bias forces C(q, q') q' + G(q): RNEA at q'' = 0. Needs the velocity pass.
template <int kMaxQ, typename T>
TreeVec<T, kMaxQ> CalcBiasForces(const KinematicTree<T>& tree, const TreeKinematics<T, kMaxQ>& ws) {
  return internal::Rnea(tree, ws, static_cast<const TreeVec<T, kMaxQ>*>(nullptr), tree.gravity, true);
}

// The gravity forces G(q) = dV/dq (V: CalcPotentialEnergy): RNEA at rest.
// Needs only the position pass.
template <int kMaxQ, typename T>
TreeVec<T, kMaxQ> CalcGravityForces(const KinematicTree<T>& tree, const TreeKinematics<T, kMaxQ>& ws) {
  return internal::Rnea(tree, ws, static_cast<const TreeVec<T, kMaxQ>*>(nullptr), tree.gravity, false);
}

// The Coriolis and centrifugal forces C(q, q') q', without gravity: RNEA
// at q'' = 0 with no base acceleration. Needs the velocity pass.
template <int kMaxQ, typename T>
TreeVec<T, kMaxQ> CalcCoriolisForces(const KinematicTree<T>& tree, const TreeKinematics<T, kMaxQ>& ws) {
  return internal::Rnea(tree, ws, static_cast<const TreeVec<T, kMaxQ>*>(nullptr), Vec3<T>(Vec3<T>::Zero()),
                        true);
}

// The joint-space mass matrix H(q) by CRBA (RBDA table 6.2) in base
// coordinates: with I^c_i the composite inertia of body i's subtree (the sum
// of its bodies' inertias, all in base coordinates),
//   H_ii = S_i^T I^c_i S_i,  H_ij = H_ji = S_j^T I^c_i S_i
// for every ancestor j of i, and 0 between bodies of different branches.
// Symmetric by construction. Needs only the position pass.
template <int kMaxQ, typename T>
TreeMat<T, kMaxQ> CalcMassMatrix(const KinematicTree<T>& tree, const TreeKinematics<T, kMaxQ>& ws) {
  const int n = tree.num_q();
  assert(n <= kMaxQ && n == ws.num_q);
  return internal::WithInertiasInBase(tree, ws, [&](const auto& inertia) {
    typename TreeKinematics<T, kMaxQ>::Inertias composite = inertia;
    TreeMat<T, kMaxQ> H = TreeMat<T, kMaxQ>::Zero(n, n);
    // From the leaves in: a body's composite inertia is complete once all its
    // (higher-numbered) children have added theirs.
    for (int i = n - 1; i >= 0; --i) {
      const int p = tree.bodies[i].parent;
      if (p >= 0) composite[p] = composite[p] + composite[i];
      // The force that moves the subtree at unit rate of joint i: its share
      // along each ancestor's axis.
      const Vec6<T> force = composite[i].Apply(ws.S_base[i]);
      H(i, i) = ws.S_base[i].dot(force);
      for (int j = p; j >= 0; j = tree.bodies[j].parent) {
        H(i, j) = ws.S_base[j].dot(force);
        H(j, i) = H(i, j);
      }
    }
    return H;
  });
}

// The pose of `frame` at the workspace's configuration, as the transform
// from the base frame to it: Rotation() gives its axes and Origin() its
// origin, both in base coordinates.
template <int kMaxQ, typename T>
Transform<T> CalcFramePose(const TreeKinematics<T, kMaxQ>& ws, const TreeFrame<T>& frame) {
  assert(frame.body < ws.num_q);
  if (frame.body < 0) return frame.X;
  return frame.X * ws.X_base[frame.body];
}
// Its origin alone, in base coordinates (the pose's Origin(), without the
// product of rotations).
template <int kMaxQ, typename T>
Vec3<T> CalcFrameOrigin(const TreeKinematics<T, kMaxQ>& ws, const TreeFrame<T>& frame) {
  assert(frame.body < ws.num_q);
  if (frame.body < 0) return frame.X.r;
  return ws.X_base[frame.body].InversePoint(frame.X.r);
}

// The frame's Jacobian J(q): [omega; v_o] = J q', with omega the frame's
// angular velocity and v_o the (classical) velocity of its origin o, both in
// base coordinates. Column j, for j the frame's body or one of its
// ancestors, is (s, s_v + s x o) where (s, s_v) = X_base[j]^-1 S_j (the
// joint's motion in base coordinates, s_v at the base's origin); the other
// columns are zero. Needs only the position pass.
template <int kMaxQ, typename T>
FrameJacobian<T, kMaxQ> CalcFrameJacobian(const KinematicTree<T>& tree, const TreeKinematics<T, kMaxQ>& ws,
                                          const TreeFrame<T>& frame) {
  const int n = tree.num_q();
  assert(n <= kMaxQ && n == ws.num_q);
  FrameJacobian<T, kMaxQ> J = FrameJacobian<T, kMaxQ>::Zero(6, n);
  const Vec3<T> origin = CalcFrameOrigin(ws, frame);
  // Every joint between the frame and the base moves it.
  for (int j = frame.body; j >= 0; j = tree.bodies[j].parent) {
    J.col(j) << ws.S_base[j].template head<3>(), internal::OriginVelocity(ws.S_base[j], origin);
  }
  return J;
}

// The linear rows of `frame`'s Jacobian (the velocity of its origin), times
// `sign`, added to *d: what a closure's Jacobian, the difference of two
// frames' origins, is made of.
template <int kMaxQ, typename T>
void AddOriginJacobian(const KinematicTree<T>& tree, const TreeKinematics<T, kMaxQ>& ws, const TreeFrame<T>& frame,
                       double sign, Eigen::Matrix<T, 3, Eigen::Dynamic, 0, 3, kMaxQ>* d) {
  assert(tree.num_q() == ws.num_q && d->cols() == ws.num_q);
  const Vec3<T> origin = CalcFrameOrigin(ws, frame);
  for (int j = frame.body; j >= 0; j = tree.bodies[j].parent) {
    d->col(j) += T(sign) * internal::OriginVelocity(ws.S_base[j], origin);
  }
}

// The frame's classical acceleration at q'' = 0, J'(q, q') q': its angular
// acceleration and the acceleration of its origin o, in base coordinates,
// so that [omega'; a_o] = J q'' + (this). With (omega, v_b) and (alpha, a_b)
// the body's spatial velocity and acceleration in base coordinates (at the
// base's origin; the latter the sum of X_base[j]^-1 c_j over the path) and
// v_o = v_b + omega x o:  (alpha, a_b + alpha x o + omega x v_o). Without
// gravity. Needs the velocity pass.
template <int kMaxQ, typename T>
Vec6<T> CalcFrameBiasAcceleration(const KinematicTree<T>& tree, const TreeKinematics<T, kMaxQ>& ws,
                                  const TreeFrame<T>& frame) {
  assert(tree.num_q() == ws.num_q && ws.has_velocity);
  if (frame.body < 0) return Vec6<T>::Zero();
  // The body's spatial acceleration and velocity, in base coordinates.
  const Vec6<T>& a = ws.c_base[frame.body];
  const Vec6<T>& v = ws.v[frame.body];
  const Vec3<T> origin = CalcFrameOrigin(ws, frame);
  const Vec3<T> omega = v.template head<3>(), alpha = a.template head<3>();
  const Vec3<T> v_origin = v.template tail<3>() + omega.cross(origin);
  Vec6<T> out;
  out.template head<3>() = alpha;
  out.template tail<3>() = a.template tail<3>() + alpha.cross(origin) + omega.cross(v_origin);
  return out;
}

// The kinetic energy T = 1/2 sum_i v_i^T I_i v_i = 1/2 q'^T H q'. Needs the
// velocity pass.
template <int kMaxQ, typename T>
T CalcKineticEnergy(const KinematicTree<T>& tree, const TreeKinematics<T, kMaxQ>& ws) {
  assert(tree.num_q() == ws.num_q && ws.has_velocity);
  return internal::WithInertiasInBase(tree, ws, [&](const auto& inertia) {
    T energy = T(0);
    for (int i = 0; i < ws.num_q; ++i) energy += ws.v[i].dot(inertia[i].Apply(ws.v[i]));
    return T(T(0.5) * energy);
  });
}

// The potential energy of gravity V = -sum_i m_i g . c_i, c_i body i's centre
// of mass in base coordinates (m_i c_i = E_i^T h_i + m_i r_i from X_base[i];
// no division, so massless bodies are fine). Needs only the position pass.
template <int kMaxQ, typename T>
T CalcPotentialEnergy(const KinematicTree<T>& tree, const TreeKinematics<T, kMaxQ>& ws) {
  assert(tree.num_q() == ws.num_q);
  T energy = T(0);
  for (int i = 0; i < ws.num_q; ++i) {
    const SpatialInertia<T>& inertia = tree.bodies[i].inertia;
    const Vec3<T> moment = ws.X_base[i].E.transpose() * inertia.h + inertia.m * ws.X_base[i].r;
    energy -= tree.gravity.dot(moment);
  }
  return energy;
}

}  // namespace fassmc
