// Spatial algebra in Featherstone's conventions (Rigid Body Dynamics
// Algorithms, 2008, ch. 2; docs/urdf.md#conventions), templated on the scalar
// so that the tree's dynamics serve double, Jets and the reverse-mode scalar.
//
// A spatial motion vector is (omega, v): angular velocity, then the velocity
// of the point at the frame's origin; a spatial force is (n, f): the moment
// about the origin, then the force. Both in the coordinates of one frame.
#pragma once

#include <Eigen/Geometry>  // MatrixBase::cross (declared in Eigen/Core, defined here)

#include <cmath>

#include "common/eigen_types.h"

// The operations below are a few dozen flops each, called per body in
// every pass of the tree's algorithms: they are always inlined, whatever
// the unit's inlining budget.
#if defined(__GNUC__)
#define FASSMC_SPATIAL_INLINE __attribute__((always_inline)) inline
#else
#define FASSMC_SPATIAL_INLINE inline
#endif

namespace fassmc {

template <typename T>
using Vec6 = Vec<T, 6>;
template <typename T>
using Mat3 = Mat<T, 3, 3>;
template <typename T>
using Mat6 = Mat<T, 6, 6>;

// [v]x: Skew(v) w = v x w.
template <typename T>
Mat3<T> Skew(const Vec3<T>& v) {
  Mat3<T> s;
  s << T(0), -v.z(), v.y(), v.z(), T(0), -v.x(), -v.y(), v.x(), T(0);
  return s;
}

// The rotation by `angle` about the unit `axis` (Rodrigues).
template <typename T>
Mat3<T> RotationAbout(const Vec3<T>& axis, const T& angle) {
  using std::cos;
  using std::sin;
  const Mat3<T> K = Skew(axis);
  return Mat3<T>::Identity() + sin(angle) * K + (T(1) - cos(angle)) * (K * K);
}

// URDF's fixed-axis roll, pitch, yaw: R = Rz(yaw) Ry(pitch) Rx(roll).
template <typename T>
Mat3<T> RotationRpy(const T& roll, const T& pitch, const T& yaw) {
  return RotationAbout(Vec3<T>(Vec3<T>::UnitZ()), yaw) * RotationAbout(Vec3<T>(Vec3<T>::UnitY()), pitch) *
         RotationAbout(Vec3<T>(Vec3<T>::UnitX()), roll);
}

// The coordinate transform from frame A to frame B, Featherstone's
// X = [E 0; -E [r]x E]: E takes A's coordinates of a free vector to B's, and
// r is the position of B's origin in A's coordinates. The pose of B in A
// (B's axes R_AB and origin p_AB in A) gives E = R_AB^T, r = p_AB.
template <typename T>
struct Transform {
  Mat3<T> E = Mat3<T>::Identity();
  Vec3<T> r = Vec3<T>::Zero();

  static Transform FromPose(const Mat3<T>& R_AB, const Vec3<T>& p_AB) { return {R_AB.transpose(), p_AB}; }
  // B's axes and origin in A: the pose this transform is of.
  Mat3<T> Rotation() const { return E.transpose(); }
  const Vec3<T>& Origin() const { return r; }

  // A point given in A, in B's coordinates.
  FASSMC_SPATIAL_INLINE Vec3<T> ApplyPoint(const Vec3<T>& p) const { return E * (p - r); }
  // A point given in B, in A's coordinates.
  FASSMC_SPATIAL_INLINE Vec3<T> InversePoint(const Vec3<T>& p) const { return E.transpose() * p + r; }

  // X m: a motion vector of A in B's coordinates.
  FASSMC_SPATIAL_INLINE Vec6<T> ApplyMotion(const Vec6<T>& m) const {
    const Vec3<T> w = m.template head<3>();
    Vec6<T> out;
    out.template head<3>().noalias() = E * w;
    out.template tail<3>().noalias() = E * Vec3<T>(m.template tail<3>() - r.cross(w));
    return out;
  }
  // X^-1 m: a motion vector of B in A's coordinates.
  FASSMC_SPATIAL_INLINE Vec6<T> InverseMotion(const Vec6<T>& m) const {
    Vec6<T> out;
    out.template head<3>().noalias() = E.transpose() * m.template head<3>();
    out.template tail<3>().noalias() = E.transpose() * m.template tail<3>();
    out.template tail<3>() += r.cross(Vec3<T>(out.template head<3>()));
    return out;
  }
  // X* f: a force of A in B's coordinates.
  FASSMC_SPATIAL_INLINE Vec6<T> ApplyForce(const Vec6<T>& f) const {
    const Vec3<T> force = f.template tail<3>();
    Vec6<T> out;
    out.template head<3>().noalias() = E * Vec3<T>(f.template head<3>() - r.cross(force));
    out.template tail<3>().noalias() = E * force;
    return out;
  }
  // X^T f = (X*)^-1 f: a force of B in A's coordinates.
  FASSMC_SPATIAL_INLINE Vec6<T> InverseForce(const Vec6<T>& f) const {
    Vec6<T> out;
    out.template tail<3>().noalias() = E.transpose() * f.template tail<3>();
    out.template head<3>().noalias() = E.transpose() * f.template head<3>();
    out.template head<3>() += r.cross(Vec3<T>(out.template tail<3>()));
    return out;
  }
  // The transform from B to A.
  Transform Inverse() const { return {E.transpose(), -(E * r)}; }
  // (this: B to C) * (a_to_b: A to B) = A to C.
  FASSMC_SPATIAL_INLINE Transform operator*(const Transform& a_to_b) const {
    return {E * a_to_b.E, a_to_b.r + a_to_b.E.transpose() * r};
  }

  template <typename U>
  Transform<U> Cast() const {
    return {E.template cast<U>(), r.template cast<U>()};
  }
};

// v x m (motion cross product, Featherstone's crm(v) m).
template <typename T>
FASSMC_SPATIAL_INLINE Vec6<T> CrossMotion(const Vec6<T>& v, const Vec6<T>& m) {
  const Vec3<T> w = v.template head<3>(), vo = v.template tail<3>();
  const Vec3<T> mw = m.template head<3>(), mv = m.template tail<3>();
  Vec6<T> out;
  out.template head<3>() = w.cross(mw);
  out.template tail<3>() = w.cross(mv) + vo.cross(mw);
  return out;
}

// v x* f (force cross product, Featherstone's crf(v) f).
template <typename T>
FASSMC_SPATIAL_INLINE Vec6<T> CrossForce(const Vec6<T>& v, const Vec6<T>& f) {
  const Vec3<T> w = v.template head<3>(), vo = v.template tail<3>();
  const Vec3<T> n = f.template head<3>(), force = f.template tail<3>();
  Vec6<T> out;
  out.template head<3>() = w.cross(n) + vo.cross(force);
  out.template tail<3>() = w.cross(force);
  return out;
}

// A rigid body's spatial inertia in a frame: its mass m, first moment
// h = m c (c its centre of mass) and rotational inertia I about the frame's
// origin, I = I_c + m [c]x [c]x^T (the ten inertial parameters of the body).
template <typename T>
struct SpatialInertia {
  T m = T(0);
  Vec3<T> h = Vec3<T>::Zero();
  Mat3<T> I = Mat3<T>::Zero();

  // From the mass, the centre of mass c and the inertia I_c about c (all in this frame).
  static SpatialInertia FromMassCom(const T& mass, const Vec3<T>& c, const Mat3<T>& I_c) {
    const Mat3<T> cx = Skew(c);
    return {mass, mass * c, I_c - mass * cx * cx};
  }
  // The momentum I v of a motion v.
  FASSMC_SPATIAL_INLINE Vec6<T> Apply(const Vec6<T>& v) const {
    const Vec3<T> w = v.template head<3>(), vo = v.template tail<3>();
    Vec6<T> out;
    out.template head<3>() = I * w + h.cross(vo);
    out.template tail<3>() = m * vo - h.cross(w);
    return out;
  }
  Mat6<T> Matrix() const {
    Mat6<T> M;
    const Mat3<T> hx = Skew(h);
    M << I, hx, -hx, m * Mat3<T>::Identity();
    return M;
  }
  // The same body with its mass times s_m (its centre of mass kept) and its
  // inertia about the centre of mass times s_I: I_c = I + [h]x [h]x / m.
  SpatialInertia Scaled(const T& s_m, const T& s_I) const {
    const Mat3<T> hh = m > T(0) ? Mat3<T>(Skew(h) * Skew(h) / m) : Mat3<T>(Mat3<T>::Zero());
    return {s_m * m, s_m * h, s_I * (I + hh) - s_m * hh};
  }
  FASSMC_SPATIAL_INLINE SpatialInertia operator+(const SpatialInertia& o) const { return {m + o.m, h + o.h, I + o.I}; }
  // The same inertia expressed in frame A, this one being given in B and `X` from A to B: X^T I X.
  FASSMC_SPATIAL_INLINE SpatialInertia InParent(const Transform<T>& X) const {
    // In A: the centre of mass moves to E^T c + r, the axes turn by E^T.
    // With g = E^T h, I_A = E^T I E - [r]x [g]x - [g + m r]x [r]x, and
    // [a]x [b]x = b a^T - (a . b) 1 gives
    // I_A = E^T I E - g r^T - r g^T - m r r^T + (2 r . g + m r . r) 1.
    const Mat3<T> Et = X.E.transpose();
    const Vec3<T>& r = X.r;
    const Vec3<T> g = Et * h;
    const Vec3<T> mr = m * r;
    Mat3<T> I_a = Et * (I * X.E);
    I_a -= g * r.transpose() + r * Vec3<T>(g + mr).transpose();
    I_a.diagonal().array() += T(2) * r.dot(g) + r.dot(mr);
    return {m, g + mr, I_a};
  }
};

}  // namespace fassmc
