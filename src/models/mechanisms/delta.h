// The Delta robot (Clavel), docs/delta.md: three rotary actuators on a fixed base,
// three parallelogram forearms, a platform that only translates. Chain i has
// its actuator axis through A_i = R_b u_i, u_i = (cos alpha_i, sin alpha_i, 0),
// horizontal and perpendicular to u_i; the upper arm's angle theta_i below the
// base plane gives the elbow
//   B_i = A_i + l1 e_i,   e_i = cos theta_i u_i - sin theta_i e_z,
// and the forearm (both rods together) joins B_i to C_i = P + r_p u_i, where
// X = P = (x, y, z) is the platform centre (docs/delta.md#geometry). Loop closure of chain
// i: |C_i(X) - B_i(theta_i)|^2 = l2^2.
//
// Open-chain coordinates (docs/delta.md#dynamics): the forearm carries energy only
// through the velocities of its ends, so the virtually cut mechanism needs no
// passive angles: theta_O = (theta_1..3, X) and Psi = [I; J_x^-1 J_theta].
// With lambda = r2 / l2 and t_i = de_i/dtheta_i = -sin theta_i u_i - cos theta_i e_z,
// B_i' = l1 theta_i' t_i and C_i' = P', the kinetic energy
//   T = sum_i [1/2 (I1 + m1 r1^2) theta_i'^2 + 1/2 m2 |(1 - lambda) B_i' + lambda P'|^2
//              + 1/2 I2 |P' - B_i'|^2 / l2^2] + 1/2 m_p |P'|^2
// gives the open-chain mass matrix
//   M_O = [diag(m_tt)  c T^T; c T  m_PP I],  T = [t_1 t_2 t_3],
//   m_tt = I1 + m1 r1^2 + l1^2 (m2 (1 - lambda)^2 + I2 / l2^2),
//   c = l1 (m2 lambda (1 - lambda) - I2 / l2^2),
//   m_PP = m_p + 3 (m2 lambda^2 + I2 / l2^2).
// I_p is not a parameter of the Delta (the platform does not rotate) and is
// ignored, as the five-bar ignores r_p and I_p.
#pragma once

#include <array>
#include <cmath>
#include <type_traits>
#include <vector>

#include "common/eigen_types.h"
#include "models/mechanism.h"
#include "models/robot_params.h"

namespace fassmc {

// A rigid body of a spatial mechanism at one configuration, for checks that
// need the bodies themselves: its centre of mass and a unit vector along the
// body, whose rate gives the rotational energy 1/2 inertia |axis'|^2 (a body
// that turns about one axis across `axis`, or a slender one whose spin about
// `axis` carries no energy, as the Delta's forearms, docs/delta.md#dynamics).
template <typename T>
struct SpatialBodyFrame {
  Vec3<T> com;    // centre of mass [m]
  Vec3<T> axis;   // unit vector along the body
  T mass;         // [kg]
  T inertia;      // about the CoM, across `axis` [kg m^2]
};

template <typename T>
class Delta {
 public:
  using Scalar = T;
  template <typename U>
  using Rebind = Delta<U>;
  static constexpr int kNumActive = 3;
  static constexpr int kNumTask = 3;
  static constexpr int kNumOpen = kNumActive + kNumTask;  // (theta, X): no passive angles
  static constexpr int kPassiveOffset = kNumActive;      // an empty block
  static constexpr int kTaskOffset = kNumActive;
  static constexpr int kSpaceDim = 3;
  static constexpr const char* kName = "delta";

  using VecA = Vec<T, kNumActive>;
  using VecX = Vec<T, kNumTask>;
  using VecO = Vec<T, kNumOpen>;
  using VecPassive = Vec<T, kTaskOffset - kPassiveOffset>;
  using MatXX = Mat<T, kNumTask, kNumTask>;
  using MatOA = Mat<T, kNumOpen, kNumActive>;

  // Everything at one configuration (theta, X) that the dynamics reuses.
  struct Pose {
    VecA theta;
    VecX X;
    std::array<Vec3<T>, kNumActive> B, C, e, t, u;  // elbows, platform joints, arm e_i, t_i = de_i/dtheta_i,
                                                    // u_i = (C_i - B_i) / |C_i - B_i|
    VecA inv_r;       // 1 / |C_i - B_i|
    VecA sin_rel;     // u_i . t_i = J_theta_i / l1: zero at an inverse singularity (docs/delta.md#dynamics)
    VecA cos_rel;     // u_i . e_i
    VecA residual;    // loop closure Phi_i = (|C_i - B_i|^2 - l2^2) / (2 l2), zero when closed
    MatXX J_closure_inv;  // (dPhi/dX)^-1, for Newton
    MatXX J_x;        // rows u_i^T: J_x X' = J_theta theta'
    VecA J_theta;     // diagonal: l1 u_i . t_i
    MatXX J_x_inv;
    MatOA Psi;        // d theta_O / d theta_a = [I; J_x^-1 diag(J_theta)] (paper eq. 2)
    bool theta_valid = false;  // e, t, B computed for `theta`
    bool psi_valid = false;    // Psi computed

    // The same configuration in another scalar, every derivative zero.
    template <typename U>
    typename Delta<U>::Pose Cast() const {
      return Convert<U>([](const auto& m) { return m.template cast<U>().eval(); });
    }

    // The same configuration in double, values only (a warm start). (U is
    // always double: a template so that Delta<double> is complete here.)
    template <typename U = double>
    typename Delta<U>::Pose Values() const {
      return Convert<U>(
          [](const auto& m) { return m.unaryExpr([](const T& x) { return ValueOf(x); }).eval(); });
    }

   private:
    template <typename U, class F>
    typename Delta<U>::Pose Convert(F c) const {
      typename Delta<U>::Pose q;
      q.theta = c(theta);
      q.X = c(X);
      for (int i = 0; i < kNumActive; ++i) {
        q.B[i] = c(B[i]);
        q.C[i] = c(C[i]);
        q.e[i] = c(e[i]);
        q.t[i] = c(t[i]);
        q.u[i] = c(u[i]);
      }
      q.inv_r = c(inv_r);
      q.sin_rel = c(sin_rel);
      q.cos_rel = c(cos_rel);
      q.residual = c(residual);
      q.J_closure_inv = c(J_closure_inv);
      q.J_x = c(J_x);
      q.J_theta = c(J_theta);
      q.J_x_inv = c(J_x_inv);
      q.Psi = c(Psi);
      q.theta_valid = theta_valid;
      q.psi_valid = psi_valid;
      return q;
    }
  };

  // The defaults of docs/delta.md#geometry: R_b = 0.20 m, chains at 0, 120, 240 deg,
  // l1 = 0.35 m, l2 = 0.80 m, r_p = 0.05 m, uniform-rod forearms, gravity
  // along -z, every chain elbows out (sigma = -1, assumed).
  static RobotParams<double> DefaultParams() {
    RobotParams<double> p;
    p.type = kName;
    p.R_b = 0.20;
    p.alpha_deg = {0.0, 120.0, 240.0};
    p.sigma = {-1, -1, -1};
    p.l1 = 0.35;
    p.l2 = 0.80;
    p.r_p = 0.05;
    p.m1 = 0.35; p.r1 = 0.12; p.I1 = 0.0045;
    p.m2 = 0.08; p.r2 = 0.40; p.I2 = 0.08 * 0.80 * 0.80 / 12.0;
    p.m_p = 0.20;
    p.I_p = 0.0;  // not a parameter of the Delta
    p.gravity = {0.0, 0.0, -9.81};
    return p;
  }
  // Home pose (docs/delta.md#geometry, assumed): P = (0, 0, -0.80), theta_i = 25.4 deg.
  static Vec<double, 3> HomePose() { return Vec<double, 3>(0.0, 0.0, -0.80); }
  static const char* const* TaskNames() {
    static const char* const names[] = {"x", "y", "z"};
    return names;
  }

  // Throws FieldError (field "gravity") unless p.gravity has three components.
  explicit Delta(const RobotParams<T>& p) : p_(p) {
    using std::cos;
    using std::sin;
    const T deg = T(M_PI / 180.0);
    for (int i = 0; i < kNumActive; ++i) {
      const T alpha = T(p.alpha_deg[i] * deg);
      u_dir_[i] = Vec3<T>(cos(alpha), sin(alpha), T(0));
      A_[i] = p.R_b * u_dir_[i];
      offset_[i] = (p.r_p - p.R_b) * u_dir_[i];  // C_i - A_i = P + offset_i
      sigma_[i] = T(double(p.sigma[i]));
    }
    g_ = GravityVector<kSpaceDim>(p);  // throws FieldError for another count
    inv_l2_ = T(1) / p.l2;
    l1_sq_minus_l2_sq_ = p.l1 * p.l1 - p.l2 * p.l2;
    inv_2l1_ = T(1) / (T(2) * p.l1);
    // Inertia constants of M_O (header comment).
    const T lambda = p.r2 * inv_l2_;
    const T rel = p.I2 * inv_l2_ * inv_l2_;  // I2 / l2^2, the forearm's rotation
    m_tt_ = p.I1 + p.m1 * p.r1 * p.r1 + p.l1 * p.l1 * (p.m2 * (T(1) - lambda) * (T(1) - lambda) + rel);
    c_tp_ = p.l1 * (p.m2 * lambda * (T(1) - lambda) - rel);
    m_pp_ = p.m_p + T(3) * (p.m2 * lambda * lambda + rel);
    // Gravity's first moments: at B_i the arm and (1 - lambda) of the forearm,
    // at P the platform and lambda of each forearm.
    g_arm_ = p.m1 * p.r1 + p.m2 * (T(1) - lambda) * p.l1;
    g_platform_ = p.m_p + T(3) * p.m2 * lambda;
    lambda_ = lambda;
  }

  const RobotParams<T>& params() const { return p_; }
  const Vec3<T>& base_joint(int i) const { return A_[i]; }

  // Closed-form inverse kinematics (docs/delta.md#geometry): with d = C_i - A_i,
  // p = d . u_i, h = d . e_z, K = (|d|^2 + l1^2 - l2^2) / (2 l1),
  // theta_i = -atan2(h, p) + sigma_i acos(K / hypot(p, h)). False, with
  // *chain the first chain that cannot reach, when |K| > hypot(p, h) (or X
  // is not finite).
  bool CalcInverseKinematics(const VecX& X, VecA* theta, int* chain = nullptr) const {
    using std::acos;
    using std::atan2;
    for (int i = 0; i < kNumActive; ++i) {
      T p, h, inv_rho, cos_a;
      if (!ChainCircle(X, i, &p, &h, &inv_rho, &cos_a)) {
        if (chain) *chain = i;
        return false;
      }
      (*theta)[i] = -atan2(h, p) + sigma_[i] * acos(cos_a);
    }
    return true;
  }

  // The configuration (theta, X): closure residual, velocity Jacobians and,
  // unless `with_psi` is false, Psi.
  void CalcPose(const VecA& theta, const VecX& X, Pose* q, bool with_psi = true) const {
    using std::cos;
    using std::sin;
    // e_i, t_i and B_i depend on theta only: Newton iterations reuse them
    // (for a scalar with derivatives, always recomputed).
    if (!std::is_floating_point<T>::value || !q->theta_valid || !(q->theta == theta)) {
      for (int i = 0; i < kNumActive; ++i) {
        SetArm(i, cos(theta[i]), sin(theta[i]), q);
      }
      q->theta = theta;
      q->theta_valid = true;
    }
    ClosePose(X, q, with_psi);
  }

  // Inverse kinematics and the configuration there in one pass: cos theta_i
  // and sin theta_i from the triangle of the closed form without
  // trigonometry, theta_i itself (the angle nearest theta_near_i) only when
  // theta_near is given. False, with *chain, when a chain cannot reach.
  bool CalcPoseAtTask(const VecX& X, const VecA* theta_near, Pose* q, int* chain = nullptr,
                      bool with_psi = true) const {
    using std::atan2;
    using std::sqrt;
    for (int i = 0; i < kNumActive; ++i) {
      T p, h, inv_rho, cos_a;
      if (!ChainCircle(X, i, &p, &h, &inv_rho, &cos_a)) {
        if (chain) *chain = i;
        return false;
      }
      // theta = sigma a - beta, cos beta = p / rho, sin beta = h / rho, cos a = K / rho.
      const T sin_a = sigma_[i] * sqrt(T(1) - cos_a * cos_a);
      const T cb = p * inv_rho, sb = h * inv_rho;
      const T c = cos_a * cb + sin_a * sb;
      const T s = sin_a * cb - cos_a * sb;
      SetArm(i, c, s, q);
      if (theta_near) {
        const T angle = atan2(s, c);
        const double turns = std::nearbyint((ValueOf((*theta_near)[i]) - ValueOf(angle)) / (2.0 * M_PI));
        q->theta[i] = turns == 0.0 ? angle : T(angle + T(2.0 * M_PI * turns));
      }
    }
    q->theta_valid = theta_near != nullptr;
    ClosePose(X, q, with_psi);
    return true;
  }

  // The loop closure Phi(theta, X) alone, as Pose::residual.
  VecA CalcClosureResidual(const VecA& theta, const VecX& X) const {
    using std::cos;
    using std::sin;
    VecA residual;
    for (int i = 0; i < kNumActive; ++i) {
      const Vec3<T> e = cos(theta[i]) * u_dir_[i] - sin(theta[i]) * Vec3<T>::UnitZ();
      const Vec3<T> r = X + offset_[i] - p_.l1 * e;  // C_i - B_i
      residual[i] = (r.squaredNorm() - p_.l2 * p_.l2) * T(0.5) * inv_l2_;
    }
    return residual;
  }

  // Completes a pose computed without Psi: Psi = [I; J_x^-1 diag(J_theta)].
  void CalcPsi(Pose* q) const {
    q->psi_valid = true;
    q->Psi.template topRows<kNumActive>().setIdentity();
    q->Psi.template bottomRows<kNumTask>() = q->J_x_inv * q->J_theta.asDiagonal();
  }

  // No passive coordinates (docs/delta.md#dynamics).
  VecPassive CalcPassiveAngles(const Pose&) const { return VecPassive(); }

  // H(v, w) = dPsi[v] w, from the twice-differentiated closure
  // |r_i|^2 = l2^2, r_i = C_i - B_i: r . r'' + |r'|^2 = 0 with
  // B'' = l1 theta'' t - l1 theta'^2 e gives, at theta'' = 0,
  //   u_i . X'' = -l1 (u_i . e_i) theta_i'^2 - |r_i'|^2 / |r_i|,
  // r_i' = X' - l1 theta_i' t_i, polarised in (v, w).
  VecO CalcQuadraticAcceleration(const Pose& q, const VecA& v, const VecA& w) const {
    const VecX Xv = q.Psi.template bottomRows<kNumTask>() * v;
    const VecX Xw = q.Psi.template bottomRows<kNumTask>() * w;
    VecX rhs;
    for (int i = 0; i < kNumActive; ++i) {
      const Vec3<T> rv = Xv - (p_.l1 * v[i]) * q.t[i];
      const Vec3<T> rw = Xw - (p_.l1 * w[i]) * q.t[i];
      rhs[i] = -p_.l1 * q.cos_rel[i] * (v[i] * w[i]) - rv.dot(rw) * q.inv_r[i];
    }
    VecO out;
    out.template head<kNumActive>().setZero();
    out.template tail<kNumTask>() = q.J_x_inv * rhs;
    return out;
  }

  // Open-chain dynamics (paper eq. 1) in theta_O = (theta, X), as operators
  // (M_O in the header comment). M_O x:
  VecO MultiplyMassOpen(const Pose& q, const VecO& x) const {
    VecO y;
    const VecX xP = x.template tail<kNumTask>();
    VecX yP = m_pp_ * xP;
    for (int i = 0; i < kNumActive; ++i) {
      y[i] = m_tt_ * x[i] + c_tp_ * q.t[i].dot(xP);
      yP += (c_tp_ * x[i]) * q.t[i];
    }
    y.template tail<kNumTask>() = yP;
    return y;
  }

  // C_O(theta_O, dq_O) x, the Christoffel form (so dM_O/dt - 2 C_O is skew):
  // M_O depends on theta_i only through t_i, dt_i/dtheta_i = -e_i, and the
  // only non-zero block is C_O[X, theta_i] = -c theta_i' e_i.
  VecO MultiplyCoriolisOpen(const Pose& q, const VecO& dq_O, const VecO& x) const {
    VecO y;
    y.template head<kNumActive>().setZero();
    VecX yP = VecX::Zero();
    for (int i = 0; i < kNumActive; ++i) yP -= (c_tp_ * dq_O[i] * x[i]) * q.e[i];
    y.template tail<kNumTask>() = yP;
    return y;
  }

  // G_O = dV/dtheta_O with V = -g . sum of m com over the bodies.
  VecO CalcGravityOpen(const Pose& q) const {
    VecO G;
    for (int i = 0; i < kNumActive; ++i) G[i] = -g_arm_ * g_.dot(q.t[i]);
    G.template tail<kNumTask>() = -g_platform_ * g_;
    return G;
  }

  // Working mode of chain i: sigma_i = -1 (elbow out) has u_i . t_i > 0, so
  // sigma_i (u_i . t_i) < 0 as for the planar dyads. False if a chain flipped.
  bool InWorkingMode(const Pose& q) const {
    for (int i = 0; i < kNumActive; ++i) {
      if (!(sigma_[i] * q.sin_rel[i] < T(0))) return false;
    }
    return true;
  }

  // The bodies (upper arms, forearms, platform) at a configuration.
  std::vector<SpatialBodyFrame<T>> CalcBodies(const Pose& q) const {
    std::vector<SpatialBodyFrame<T>> out;
    for (int i = 0; i < kNumActive; ++i) {
      out.push_back({A_[i] + p_.r1 * q.e[i], q.e[i], p_.m1, p_.I1});
      out.push_back({(T(1) - lambda_) * q.B[i] + lambda_ * q.C[i], q.u[i], p_.m2, p_.I2});
    }
    out.push_back({q.X, Vec3<T>::UnitZ(), p_.m_p, T(0)});
    return out;
  }

 private:
  // The circle of chain i at X: d = C_i - A_i, p = d . u_i, h = d . e_z,
  // 1 / hypot(p, h) and cos a = K / hypot(p, h). False when it cannot reach.
  bool ChainCircle(const VecX& X, int i, T* p, T* h, T* inv_rho, T* cos_a) const {
    using std::sqrt;
    const Vec3<T> d = X + offset_[i];
    *p = d.dot(u_dir_[i]);
    *h = d.z();
    const T K = (d.squaredNorm() + l1_sq_minus_l2_sq_) * inv_2l1_;
    *inv_rho = T(1) / sqrt(*p * *p + *h * *h);
    *cos_a = K * *inv_rho;
    return *cos_a <= T(1) && *cos_a >= T(-1);
  }

  // e_i, t_i and B_i from cos theta_i and sin theta_i.
  void SetArm(int i, const T& c, const T& s, Pose* q) const {
    q->e[i] = c * u_dir_[i] - s * Vec3<T>::UnitZ();
    q->t[i] = -s * u_dir_[i] - c * Vec3<T>::UnitZ();
    q->B[i] = A_[i] + p_.l1 * q->e[i];
  }

  // The part of CalcPose at X once e_i, t_i and B_i are known.
  void ClosePose(const VecX& X, Pose* q, bool with_psi) const {
    using std::sqrt;
    q->X = X;
    VecA closure_scale;
    for (int i = 0; i < kNumActive; ++i) {
      q->C[i] = X + p_.r_p * u_dir_[i];
      const Vec3<T> r = q->C[i] - q->B[i];
      const T r2 = r.squaredNorm();
      q->inv_r[i] = T(1) / sqrt(r2);
      q->residual[i] = (r2 - p_.l2 * p_.l2) * T(0.5) * inv_l2_;
      closure_scale[i] = p_.l2 * q->inv_r[i];  // dPhi_i/dX = (|r| / l2) u^T
      q->u[i] = r * q->inv_r[i];
      q->cos_rel[i] = q->u[i].dot(q->e[i]);
      q->sin_rel[i] = q->u[i].dot(q->t[i]);
      // Velocity closure of chain i: u_i . P' = u_i . B_i' = l1 (u_i . t_i) theta_i'.
      q->J_x.row(i) = q->u[i].transpose();
      q->J_theta[i] = p_.l1 * q->sin_rel[i];
    }
    q->J_x_inv = q->J_x.inverse();
    q->J_closure_inv = q->J_x_inv * closure_scale.asDiagonal();
    q->psi_valid = false;
    if (with_psi) CalcPsi(q);
  }

  RobotParams<T> p_;
  std::array<Vec3<T>, kNumActive> u_dir_;   // u_i
  std::array<Vec3<T>, kNumActive> A_;       // actuator axes' points
  std::array<Vec3<T>, kNumActive> offset_;  // (r_p - R_b) u_i
  std::array<T, kNumActive> sigma_;
  Vec3<T> g_;
  T inv_l2_;
  T l1_sq_minus_l2_sq_, inv_2l1_;  // K of inverse kinematics
  T lambda_;                       // r2 / l2
  T m_tt_, c_tp_, m_pp_;           // M_O
  T g_arm_, g_platform_;           // first moments for G_O
};

}  // namespace fassmc

FASSMC_REGISTER_MECHANISM(Delta)
