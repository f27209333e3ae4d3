// A planar parallel manipulator made of n RR dyads: chain i is an active link
// A_i B_i (angle theta_i, motor on the base) and a passive link B_i C_i
// (absolute angle psi_i), and the attachment points C_i(X) are where the
// chains meet the platform, whose pose X has kNumTask coordinates.
//
// This class implements the mechanism interface that ActiveJointModel
// consumes (see models/mechanism.h) for every such robot; a concrete robot
// supplies only its platform through the Platform policy. The platform is a
// rigid body with pose X = (x, y) (a point, kNumTask = 2) or X = (x, y, phi)
// (kNumTask = 3), its centre of mass at P = (x, y), and chain i attached at
// the body-fixed point c_i: C_i = P + R(phi) c_i.
//
//   struct Platform {
//     static constexpr int kNumChains, kNumTask;    // kNumTask is 2 or 3
//     static constexpr const char* kName;          // robot.type in JSON
//     static RobotParams<double> DefaultParams();
//     static Vec<double, kNumTask> HomePose();     // a well-conditioned pose
//     static const char* const* TaskNames();       // "x", "y", ...
//     // c_i in the platform frame [m].
//     template <typename T> static Vec2<T> BodyPoint(const RobotParams<T>&, int i);
//     // Mass matrix and gravity force of the platform in the coordinates X.
//     template <typename T> static void PlatformBody(const RobotParams<T>&,
//         Mat<T, kNumTask, kNumTask>* M, Vec<T, kNumTask>* G);
//   };
//
// Open-chain coordinates (the virtual cut is at the platform joints C_i, and
// the platform becomes a free body): theta_O = (theta_1..n, psi_1..n, X).
#pragma once

#include <array>
#include <cmath>
#include <type_traits>
#include <vector>

#include "common/eigen_types.h"
#include "models/mechanism.h"
#include "models/robot_params.h"

namespace fassmc {

// A rigid body of the mechanism at one configuration, for checks that need
// the bodies themselves (independent kinetic energy, drawings).
template <typename T>
struct BodyFrame {
  Vec2<T> com;     // centre of mass [m]
  T angle;         // absolute orientation [rad]
  T mass;          // [kg]
  T inertia;       // about the CoM [kg m^2]
};

template <typename T, class Platform>
class RrDyadMechanism {
 public:
  using Scalar = T;
  template <typename U>
  using Rebind = RrDyadMechanism<U, Platform>;
  static constexpr int kNumActive = Platform::kNumChains;
  static constexpr int kNumTask = Platform::kNumTask;
  static constexpr int kNumOpen = 2 * kNumActive + kNumTask;
  static constexpr int kPassiveOffset = kNumActive;
  static constexpr int kTaskOffset = 2 * kNumActive;
  static constexpr int kSpaceDim = 2;  // planar: points and gravity in (x, y)
  static constexpr const char* kName = Platform::kName;

  using VecA = Vec<T, kNumActive>;
  using VecX = Vec<T, kNumTask>;
  using VecO = Vec<T, kNumOpen>;
  using MatXX = Mat<T, kNumTask, kNumTask>;
  using MatOA = Mat<T, kNumOpen, kNumActive>;
  using MatOO = Mat<T, kNumOpen, kNumOpen>;
  using Mat2X = Mat<T, 2, kNumTask>;

  // Everything at one configuration (theta, X) that the dynamics reuses.
  struct Pose {
    VecA theta;
    VecX X;
    std::array<Vec2<T>, kNumActive> B, C, e_theta, u, n;  // u = (C - B) / |C - B|, n its normal
    std::array<Mat2X, kNumActive> dC;                     // dC_i/dX
    VecA sin_rel, cos_rel;                                // sin, cos of (psi_i - theta_i)
    VecA residual;    // loop closure Phi_i = (|C_i - B_i|^2 - l2^2) / (2 l2), zero when closed
    MatXX J_closure_inv;  // (dPhi/dX)^-1, for Newton
    MatXX J_x;        // loop-closure Jacobian in X: J_x X' = J_theta theta'
    VecA J_theta;     // its active-joint part, diagonal: l1 sin(psi_i - theta_i)
    MatXX J_x_inv;
    MatOA Psi;        // d theta_O / d theta_a (paper eq. 2)
    bool theta_valid = false;  // B, e_theta computed for `theta`
    bool psi_valid = false;    // Psi computed

    // The same configuration in another scalar, every derivative zero: a
    // pose solved once in double serves dynamics whose inertial parameters
    // are Jets (identification), since the kinematics do not depend on them.
    template <typename U>
    typename RrDyadMechanism<U, Platform>::Pose Cast() const {
      typename RrDyadMechanism<U, Platform>::Pose q;
      q.theta = theta.template cast<U>();
      q.X = X.template cast<U>();
      for (int i = 0; i < kNumActive; ++i) {
        q.B[i] = B[i].template cast<U>();
        q.C[i] = C[i].template cast<U>();
        q.e_theta[i] = e_theta[i].template cast<U>();
        q.u[i] = u[i].template cast<U>();
        q.n[i] = n[i].template cast<U>();
        q.dC[i] = dC[i].template cast<U>();
      }
      q.sin_rel = sin_rel.template cast<U>();
      q.cos_rel = cos_rel.template cast<U>();
      q.residual = residual.template cast<U>();
      q.J_closure_inv = J_closure_inv.template cast<U>();
      q.J_x = J_x.template cast<U>();
      q.J_theta = J_theta.template cast<U>();
      q.J_x_inv = J_x_inv.template cast<U>();
      q.Psi = Psi.template cast<U>();
      q.theta_valid = theta_valid;
      q.psi_valid = psi_valid;
      return q;
    }

    // The same configuration in double, values only: what a warm start is
    // made from.
    typename RrDyadMechanism<double, Platform>::Pose Values() const {
      auto c = [](const auto& m) { return m.unaryExpr([](const T& x) { return ValueOf(x); }).eval(); };
      typename RrDyadMechanism<double, Platform>::Pose q;
      q.theta_valid = theta_valid;
      q.psi_valid = psi_valid;
      q.theta = c(theta);
      q.X = c(X);
      for (int i = 0; i < kNumActive; ++i) {
        q.B[i] = c(B[i]);
        q.C[i] = c(C[i]);
        q.e_theta[i] = c(e_theta[i]);
        q.u[i] = c(u[i]);
        q.n[i] = c(n[i]);
        q.dC[i] = c(dC[i]);
      }
      q.sin_rel = c(sin_rel);
      q.cos_rel = c(cos_rel);
      q.residual = c(residual);
      q.J_closure_inv = c(J_closure_inv);
      q.J_x = c(J_x);
      q.J_theta = c(J_theta);
      q.J_x_inv = c(J_x_inv);
      q.Psi = c(Psi);
      return q;
    }
  };

  static RobotParams<double> DefaultParams() { return Platform::DefaultParams(); }
  static Vec<double, kNumTask> HomePose() { return Platform::HomePose(); }
  static const char* const* TaskNames() { return Platform::TaskNames(); }

  explicit RrDyadMechanism(const RobotParams<T>& p) : p_(p) {
    g_ = GravityVector<kSpaceDim>(p);  // throws FieldError for another count
    const T deg = T(M_PI / 180.0);
    for (int i = 0; i < kNumActive; ++i) {
      A_[i] = p.R_b * UnitVector(T(p.alpha_deg[i] * deg));
      c_[i] = Platform::BodyPoint(p, i);
      sigma_[i] = T(double(p.sigma[i]));
    }
    inv_l2_ = T(1) / p.l2;
    l1_sq_minus_l2_sq_ = p.l1 * p.l1 - p.l2 * p.l2;
    inv_2l1_ = T(1) / (T(2) * p.l1);
    m11_ = p.I1 + p.m1 * p.r1 * p.r1 + p.m2 * p.l1 * p.l1;
    m22_ = p.I2 + p.m2 * p.r2 * p.r2;
    h_ = p.m2 * p.l1 * p.r2;
    Platform::PlatformBody(p, &M_P_, &G_P_);
  }

  const RobotParams<T>& params() const { return p_; }
  const Vec2<T>& base_joint(int i) const { return A_[i]; }

  // Closed-form inverse kinematics (docs/model.md#geometry-of-the-3-rrr): theta_i = gamma_i + sigma_i acos(...).
  // Returns false, with *chain set to the first chain that cannot reach, when
  // |C_i - A_i| lies outside [|l1 - l2|, l1 + l2].
  bool CalcInverseKinematics(const VecX& X, VecA* theta, int* chain = nullptr) const {
    using std::acos;
    using std::atan2;
    const Rotation rot = MakeRotation(X);
    for (int i = 0; i < kNumActive; ++i) {
      Vec2<T> d;
      T inv_dist, cos_beta;
      if (!ChainTriangle(rot, X, i, &d, &inv_dist, &cos_beta)) {
        if (chain) *chain = i;
        return false;
      }
      (*theta)[i] = atan2(d.y(), d.x()) + sigma_[i] * acos(cos_beta);
    }
    return true;
  }

  // The configuration (theta, X): closure residual, velocity Jacobians and,
  // unless `with_psi` is false (Newton iterations need only the closure), Psi.
  // Meaningful for the dynamics where the residual is zero.
  void CalcPose(const VecA& theta, const VecX& X, Pose* q, bool with_psi = true) const {
    // B_i depend on theta only: Newton iterations at one theta reuse them
    // (for a scalar with derivatives, always recomputed: == compares values only).
    if (!std::is_floating_point<T>::value || !q->theta_valid || !(q->theta == theta)) {
      for (int i = 0; i < kNumActive; ++i) {
        q->e_theta[i] = UnitVector(theta[i]);
        q->B[i] = A_[i] + p_.l1 * q->e_theta[i];
      }
      q->theta = theta;
      q->theta_valid = true;
    }
    ClosePose(X, q, with_psi);
  }

  // Inverse kinematics and the configuration there (with Psi) in one pass,
  // for integration in task coordinates: no Newton, and no trigonometry of
  // theta. With beta_i the angle at A_i of the triangle A_i B_i C_i (law of
  // cosines), e(theta_i) is the unit vector A_i C_i turned by sigma_i beta_i,
  // and theta_i is the angle of that vector nearest theta_near_i (so the state
  // stays continuous across +-pi). Without theta_near the angles themselves
  // are not computed (q->theta is unset; the dynamics do not read it). False,
  // with *chain set, when a chain cannot reach (or X is not finite).
  // Psi is left for CompletePsi when with_psi is false.
  bool CalcPoseAtTask(const VecX& X, const VecA* theta_near, Pose* q, int* chain = nullptr,
                      bool with_psi = true) const {
    using std::atan2;
    using std::sqrt;
    const Rotation rot = MakeRotation(X);
    for (int i = 0; i < kNumActive; ++i) {
      Vec2<T> d;
      T inv_dist, cos_beta;
      if (!ChainTriangle(rot, X, i, &d, &inv_dist, &cos_beta)) {
        if (chain) *chain = i;
        return false;
      }
      const T sin_beta = sigma_[i] * sqrt(T(1) - cos_beta * cos_beta);
      const Vec2<T> w = d * inv_dist;
      q->e_theta[i] = Vec2<T>(cos_beta * w.x() - sin_beta * w.y(), sin_beta * w.x() + cos_beta * w.y());
      q->B[i] = A_[i] + p_.l1 * q->e_theta[i];
      if (theta_near) {
        const T angle = atan2(q->e_theta[i].y(), q->e_theta[i].x());
        const double turns = std::nearbyint((ValueOf((*theta_near)[i]) - ValueOf(angle)) / (2.0 * M_PI));
        q->theta[i] = turns == 0.0 ? angle : T(angle + T(2.0 * M_PI * turns));
      }
    }
    q->theta_valid = theta_near != nullptr;
    ClosePose(X, q, with_psi);
    return true;
  }

  // The loop closure Phi(theta, X) alone, as Pose::residual (for the
  // implicit derivative of forward kinematics).
  VecA CalcClosureResidual(const VecA& theta, const VecX& X) const {
    VecA residual;
    const Rotation rot = MakeRotation(X);
    for (int i = 0; i < kNumActive; ++i) {
      Vec2<T> C;
      Mat2X dC;
      Attachment(rot, X, i, &C, &dC);
      const Vec2<T> r = C - (A_[i] + p_.l1 * UnitVector(theta[i]));
      residual[i] = (r.squaredNorm() - p_.l2 * p_.l2) * T(0.5) * inv_l2_;
    }
    return residual;
  }

  // Completes a pose computed without Psi.
  void CalcPsi(Pose* q) const {
    q->psi_valid = true;
    // Psi = d theta_O / d theta_a = [I; d psi / d theta; dX / d theta].
    const MatXX K = q->J_x_inv * q->J_theta.asDiagonal();  // dX/dtheta
    q->Psi.template topRows<kNumActive>().setIdentity();
    q->Psi.template bottomRows<kNumTask>() = K;
    // psi_i' = (n_i . C_i' - l1 cos(psi_i - theta_i) theta_i') / l2.
    for (int i = 0; i < kNumActive; ++i) {
      q->Psi.row(kPassiveOffset + i) = (q->n[i].transpose() * q->dC[i] * K) * inv_l2_;
      q->Psi(kPassiveOffset + i, i) -= p_.l1 * q->cos_rel[i] * inv_l2_;
    }
  }

  // The passive angles psi_i (absolute angle of B_i C_i).
  VecA CalcPassiveAngles(const Pose& q) const {
    using std::atan2;
    VecA psi;
    for (int i = 0; i < kNumActive; ++i) psi[i] = atan2(q.u[i].y(), q.u[i].x());
    return psi;
  }

  // The symmetric bilinear form H(v, w) = dPsi[v] w: with active velocities v
  // and accelerations zero, H(v, v) is the open-chain acceleration the loop
  // closure forces, and dPsi/dt = [H(theta', e_1) ... H(theta', e_n)].
  // From the twice-differentiated closure |C_i - B_i|^2 = l2^2.
  VecO CalcQuadraticAcceleration(const Pose& q, const VecA& v, const VecA& w) const {
    const VecO qv = q.Psi * v;
    const VecO qw = q.Psi * w;
    const VecX Xv = qv.template tail<kNumTask>();
    const VecX Xw = qw.template tail<kNumTask>();
    std::array<Vec2<T>, kNumActive> quad;
    VecX rhs;
    for (int i = 0; i < kNumActive; ++i) {
      const T psi_vw = qv[kPassiveOffset + i] * qw[kPassiveOffset + i];
      const T th_vw = v[i] * w[i];
      // d2C_i/dphi2 = -R(phi) c_i = -(C_i - P); the other second derivatives vanish.
      if constexpr (kNumTask == 3) {
        quad[i] = -(Xv[2] * Xw[2]) * Vec2<T>(q.C[i].x() - q.X[0], q.C[i].y() - q.X[1]);
      } else {
        quad[i].setZero();
      }
      // u . (dC X'' + quad) = u . B'' - l2 psi'^2, B'' = -l1 theta'^2 e(theta).
      rhs[i] = -p_.l1 * q.cos_rel[i] * th_vw - p_.l2 * psi_vw - q.u[i].dot(quad[i]);
    }
    VecO out;
    out.template head<kNumActive>().setZero();
    const VecX Xdd = q.J_x_inv * rhs;
    out.template tail<kNumTask>() = Xdd;
    for (int i = 0; i < kNumActive; ++i) {
      // l2 psi'' = n . (C'' - B''), n . B'' = l1 theta'^2 sin(psi - theta).
      const Vec2<T> Cdd = q.dC[i] * Xdd + quad[i];
      out[kPassiveOffset + i] = (q.n[i].dot(Cdd) - p_.l1 * q.sin_rel[i] * v[i] * w[i]) / p_.l2;
    }
    return out;
  }

  // Open-chain dynamics (paper eq. 1) in theta_O, as operators: each dyad in
  // absolute angles (theta_i, psi_i), and the platform as a free body,
  //   M_dyad = [I1 + m1 r1^2 + m2 l1^2, h cos(psi - theta); ., I2 + m2 r2^2], h = m2 l1 r2,
  //   C_dyad = [0, -h sin(psi - theta) psi'; h sin(psi - theta) theta', 0].
  // M_O x:
  VecO MultiplyMassOpen(const Pose& q, const VecO& x) const {
    VecO y;
    for (int i = 0; i < kNumActive; ++i) {
      const int a = i, b = kPassiveOffset + i;
      const T hc = h_ * q.cos_rel[i];
      y[a] = m11_ * x[a] + hc * x[b];
      y[b] = hc * x[a] + m22_ * x[b];
    }
    y.template tail<kNumTask>() = M_P_ * x.template tail<kNumTask>();
    return y;
  }

  // C_O(theta_O, dq_O) x:
  VecO MultiplyCoriolisOpen(const Pose& q, const VecO& dq_O, const VecO& x) const {
    VecO y;
    for (int i = 0; i < kNumActive; ++i) {
      const int a = i, b = kPassiveOffset + i;
      const T hs = h_ * q.sin_rel[i];
      y[a] = -hs * dq_O[b] * x[b];
      y[b] = hs * dq_O[a] * x[a];
    }
    y.template tail<kNumTask>().setZero();
    return y;
  }

  // G_O = dV/dtheta_O with V = -g . sum of m com over the bodies.
  VecO CalcGravityOpen(const Pose& q) const {
    const T g1 = p_.m1 * p_.r1 + p_.m2 * p_.l1;
    const T g2 = p_.m2 * p_.r2;
    VecO G;
    for (int i = 0; i < kNumActive; ++i) {
      const Vec2<T> n_theta(-q.e_theta[i].y(), q.e_theta[i].x());  // de(theta)/dtheta
      G[i] = -g1 * g_.dot(n_theta);
      G[kPassiveOffset + i] = -g2 * g_.dot(q.n[i]);
    }
    G.template tail<kNumTask>() = G_P_;
    return G;
  }

  // Working mode of chain i: sigma_i = +1 puts B_i counter-clockwise of A_i C_i,
  // which is sin(psi_i - theta_i) < 0. False if a chain has flipped.
  bool InWorkingMode(const Pose& q) const {
    for (int i = 0; i < kNumActive; ++i) {
      if (!(sigma_[i] * q.sin_rel[i] < T(0))) return false;
    }
    return true;
  }

  // The bodies (active links, passive links, platform) at a configuration.
  std::vector<BodyFrame<T>> CalcBodies(const Pose& q) const {
    std::vector<BodyFrame<T>> out;
    const VecA psi = CalcPassiveAngles(q);
    for (int i = 0; i < kNumActive; ++i) {
      out.push_back({A_[i] + p_.r1 * q.e_theta[i], q.theta[i], p_.m1, p_.I1});
      out.push_back({q.B[i] + p_.r2 * q.u[i], psi[i], p_.m2, p_.I2});
    }
    const Vec2<T> P(q.X[0], q.X[1]);
    const T phi = kNumTask > 2 ? q.X[kNumTask - 1] : T(0);
    const T I_p = kNumTask > 2 ? p_.I_p : T(0);
    out.push_back({P, phi, p_.m_p, I_p});
    return out;
  }

 private:
  static_assert(kNumTask == 2 || kNumTask == 3, "the platform is a point (x, y) or a body (x, y, phi)");
  struct Rotation {
    T c, s;
  };
  static Rotation MakeRotation(const VecX& X) {
    using std::cos;
    using std::sin;
    if constexpr (kNumTask == 3) {
      return {cos(X[2]), sin(X[2])};
    } else {
      return {T(1), T(0)};
    }
  }
  // C_i = P + R(phi) c_i and dC_i/dX = [I, d(R c_i)/dphi].
  void Attachment(const Rotation& rot, const VecX& X, int i, Vec2<T>* C, Mat2X* dC) const {
    const Vec2<T> Rc(rot.c * c_[i].x() - rot.s * c_[i].y(), rot.s * c_[i].x() + rot.c * c_[i].y());
    *C = Vec2<T>(X[0] + Rc.x(), X[1] + Rc.y());
    dC->template leftCols<2>().setIdentity();
    if constexpr (kNumTask == 3) dC->col(2) = Vec2<T>(-Rc.y(), Rc.x());
  }

  // The triangle A_i B_i C_i of chain i at the pose X: d = C_i - A_i,
  // 1 / |d| and cos beta_i, beta_i the angle at A_i (law of cosines). False
  // when the chain cannot reach (|cos beta_i| > 1, or X not finite).
  bool ChainTriangle(const Rotation& rot, const VecX& X, int i, Vec2<T>* d, T* inv_dist, T* cos_beta) const {
    using std::sqrt;
    Vec2<T> C;
    Mat2X dC;
    Attachment(rot, X, i, &C, &dC);
    *d = C - A_[i];
    const T dist2 = d->squaredNorm();
    *inv_dist = T(1) / sqrt(dist2);
    *cos_beta = (l1_sq_minus_l2_sq_ + dist2) * *inv_dist * inv_2l1_;
    return *cos_beta <= T(1) && *cos_beta >= T(-1);
  }

  // The part of CalcPose at X once B_i and e(theta_i) are known: closure
  // residual, unit vectors, velocity Jacobians and optionally Psi.
  void ClosePose(const VecX& X, Pose* q, bool with_psi) const {
    using std::sqrt;
    q->X = X;
    VecA closure_scale;
    const Rotation rot = MakeRotation(X);
    for (int i = 0; i < kNumActive; ++i) {
      Attachment(rot, X, i, &q->C[i], &q->dC[i]);
      const Vec2<T> r = q->C[i] - q->B[i];
      const T r2 = r.squaredNorm();
      const T inv_norm = T(1) / sqrt(r2);
      q->residual[i] = (r2 - p_.l2 * p_.l2) * T(0.5) * inv_l2_;
      closure_scale[i] = p_.l2 * inv_norm;  // dPhi_i/dX = (|r| / l2) u^T dC
      q->u[i] = r * inv_norm;
      q->n[i] = Vec2<T>(-q->u[i].y(), q->u[i].x());
      q->cos_rel[i] = q->u[i].dot(q->e_theta[i]);
      q->sin_rel[i] = q->e_theta[i].x() * q->u[i].y() - q->e_theta[i].y() * q->u[i].x();
      // Velocity closure of chain i: u_i . C_i' = u_i . B_i' = l1 sin(psi_i - theta_i) theta_i'.
      q->J_x.row(i) = q->u[i].transpose() * q->dC[i];
      q->J_theta[i] = p_.l1 * q->sin_rel[i];
    }
    q->J_x_inv = q->J_x.inverse();
    q->J_closure_inv = q->J_x_inv * closure_scale.asDiagonal();
    q->psi_valid = false;
    if (with_psi) CalcPsi(q);
  }

  RobotParams<T> p_;
  std::array<Vec2<T>, kNumActive> A_;   // base joints
  std::array<Vec2<T>, kNumActive> c_;   // attachment points in the platform frame
  std::array<T, kNumActive> sigma_;
  T inv_l2_;
  T l1_sq_minus_l2_sq_, inv_2l1_;  // the law of cosines of inverse kinematics
  Vec2<T> g_;         // gravity in the plane
  T m11_, m22_, h_;   // dyad inertia constants
  MatXX M_P_;         // platform mass matrix in X
  VecX G_P_;          // platform gravity in X
};

}  // namespace fassmc
