// A planar parallel manipulator made of n RR dyads: chain i is an active link
// A_i B_i (angle theta_i, motor on the base) and a passive link B_i C_i
// (absolute angle psi_i), and the attachment points C_i(X) are where the
// chains meet the platform, whose pose X has kNumTask coordinates.
//
// This class implements the mechanism interface that ActiveJointModel
// consumes (see models/mechanism.h) for every such robot; a concrete robot
// supplies only its platform through the Platform policy:
//
//   struct Platform {
//     static constexpr int kNumChains, kNumTask;
//     static constexpr const char* kName;          // robot.type in JSON
//     static RobotParams<double> DefaultParams();
//     static Vec<double, kNumTask> HomePose();     // a well-conditioned pose
//     static const char* const* TaskNames();       // "x", "y", ...
//     // C_i(X) and dC_i/dX (2 x kNumTask).
//     template <typename T> static void Attachment(const RobotParams<T>&, int i,
//         const Vec<T, kNumTask>& X, Vec2<T>* C, Mat<T, 2, kNumTask>* dC_dX);
//     // The second-order term sum_jk d2C_i/dX_j dX_k v_j w_k.
//     template <typename T> static Vec2<T> AttachmentQuadratic(const RobotParams<T>&,
//         int i, const Vec2<T>& C, const Vec<T, kNumTask>& X,
//         const Vec<T, kNumTask>& v, const Vec<T, kNumTask>& w);
//     // Platform as a free body in the coordinates X: mass matrix and gravity.
//     template <typename T> static void PlatformBody(const RobotParams<T>&,
//         Mat<T, kNumTask, kNumTask>* M, Vec<T, kNumTask>* G);
//   };
//
// Open-chain coordinates (the virtual cut is at the platform joints C_i, and
// the platform becomes a free body): theta_O = (theta_1..n, psi_1..n, X).
#pragma once

#include <array>
#include <cmath>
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
  static constexpr int kNumActive = Platform::kNumChains;
  static constexpr int kNumTask = Platform::kNumTask;
  static constexpr int kNumOpen = 2 * kNumActive + kNumTask;
  static constexpr int kPassiveOffset = kNumActive;
  static constexpr int kTaskOffset = 2 * kNumActive;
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
    VecA psi;
    std::array<Vec2<T>, kNumActive> B, C, e_theta, u, n;  // u = e(psi), n = normal of u
    std::array<Mat2X, kNumActive> dC;                     // dC_i/dX
    VecA sin_rel, cos_rel;                                // sin, cos of (psi_i - theta_i)
    MatXX J_x;        // loop-closure Jacobian in X: J_x X' = J_theta theta'
    VecA J_theta;     // its active-joint part, diagonal: l1 sin(psi_i - theta_i)
    MatXX J_x_inv;
    MatOA Psi;        // d theta_O / d theta_a (paper eq. 2)
  };

  static RobotParams<double> DefaultParams() { return Platform::DefaultParams(); }
  static Vec<double, kNumTask> HomePose() { return Platform::HomePose(); }
  static const char* const* TaskNames() { return Platform::TaskNames(); }

  explicit RrDyadMechanism(const RobotParams<T>& p) : p_(p) {
    using std::cos;
    using std::sin;
    const T deg = T(M_PI / 180.0);
    for (int i = 0; i < kNumActive; ++i) {
      const T a = p.alpha_deg[i] * deg;
      A_[i] = p.R_b * UnitVector(a);
      sigma_[i] = T(double(p.sigma[i]));
    }
  }

  const RobotParams<T>& params() const { return p_; }
  const Vec2<T>& base_joint(int i) const { return A_[i]; }

  // Closed-form inverse kinematics (spec 1): theta_i = gamma_i + sigma_i acos(...).
  // Returns false, with *chain set to the first chain that cannot reach, when
  // |C_i - A_i| lies outside [|l1 - l2|, l1 + l2].
  bool CalcInverseKinematics(const VecX& X, VecA* theta, int* chain = nullptr) const {
    using std::acos;
    using std::atan2;
    using std::sqrt;
    for (int i = 0; i < kNumActive; ++i) {
      Vec2<T> C;
      Mat2X dC;
      Platform::Attachment(p_, i, X, &C, &dC);
      const Vec2<T> d = C - A_[i];
      const T dist = sqrt(d.squaredNorm());
      const T arg = (p_.l1 * p_.l1 + dist * dist - p_.l2 * p_.l2) / (T(2) * p_.l1 * dist);
      if (!(arg <= T(1) && arg >= T(-1))) {
        if (chain) *chain = i;
        return false;
      }
      (*theta)[i] = atan2(d.y(), d.x()) + sigma_[i] * acos(arg);
    }
    return true;
  }

  // Loop-closure residual Phi_i = (|C_i - B_i|^2 - l2^2) / (2 l2) and its
  // Jacobian in X, for forward kinematics by Newton.
  void CalcClosure(const VecA& theta, const VecX& X, VecA* residual, MatXX* jac_X) const {
    using std::cos;
    using std::sin;
    for (int i = 0; i < kNumActive; ++i) {
      Vec2<T> C;
      Mat2X dC;
      Platform::Attachment(p_, i, X, &C, &dC);
      const Vec2<T> B = A_[i] + p_.l1 * UnitVector(theta[i]);
      const Vec2<T> r = C - B;
      (*residual)[i] = (r.squaredNorm() - p_.l2 * p_.l2) / (T(2) * p_.l2);
      jac_X->row(i) = (r.transpose() * dC) / p_.l2;
    }
  }

  // Passive angles, the velocity Jacobians and Psi at a configuration that
  // satisfies the loop closure.
  void CalcPose(const VecA& theta, const VecX& X, Pose* q) const {
    using std::atan2;
    using std::sqrt;
    q->theta = theta;
    q->X = X;
    for (int i = 0; i < kNumActive; ++i) {
      Platform::Attachment(p_, i, X, &q->C[i], &q->dC[i]);
      q->e_theta[i] = UnitVector(theta[i]);
      q->B[i] = A_[i] + p_.l1 * q->e_theta[i];
      const Vec2<T> r = q->C[i] - q->B[i];
      q->u[i] = r / sqrt(r.squaredNorm());
      q->n[i] = Vec2<T>(-q->u[i].y(), q->u[i].x());
      q->psi[i] = atan2(q->u[i].y(), q->u[i].x());
      q->cos_rel[i] = q->u[i].dot(q->e_theta[i]);
      q->sin_rel[i] = q->e_theta[i].x() * q->u[i].y() - q->e_theta[i].y() * q->u[i].x();
      // Velocity closure of chain i: u_i . C_i' = u_i . B_i' = l1 sin(psi_i - theta_i) theta_i'.
      q->J_x.row(i) = q->u[i].transpose() * q->dC[i];
      q->J_theta[i] = p_.l1 * q->sin_rel[i];
    }
    q->J_x_inv = q->J_x.inverse();
    // Psi = d theta_O / d theta_a = [I; d psi / d theta; dX / d theta].
    const MatXX K = q->J_x_inv * q->J_theta.asDiagonal();  // dX/dtheta
    q->Psi.setZero();
    q->Psi.template topRows<kNumActive>().setIdentity();
    q->Psi.template bottomRows<kNumTask>() = K;
    // psi_i' = (n_i . C_i' - l1 cos(psi_i - theta_i) theta_i') / l2.
    for (int i = 0; i < kNumActive; ++i) {
      q->Psi.row(kPassiveOffset + i) = (q->n[i].transpose() * q->dC[i] * K) / p_.l2;
      q->Psi(kPassiveOffset + i, i) -= p_.l1 * q->cos_rel[i] / p_.l2;
    }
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
      quad[i] = Platform::AttachmentQuadratic(p_, i, q.C[i], q.X, Xv, Xw);
      // u . (dC X'' + quad) = u . B'' - l2 psi'^2, B'' = -l1 theta'^2 e(theta).
      rhs[i] = -p_.l1 * q.cos_rel[i] * th_vw - p_.l2 * psi_vw - q.u[i].dot(quad[i]);
    }
    VecO out = VecO::Zero();
    const VecX Xdd = q.J_x_inv * rhs;
    out.template tail<kNumTask>() = Xdd;
    for (int i = 0; i < kNumActive; ++i) {
      // l2 psi'' = n . (C'' - B''), n . B'' = l1 theta'^2 sin(psi - theta).
      const Vec2<T> Cdd = q.dC[i] * Xdd + quad[i];
      out[kPassiveOffset + i] = (q.n[i].dot(Cdd) - p_.l1 * q.sin_rel[i] * v[i] * w[i]) / p_.l2;
    }
    return out;
  }

  // Open-chain dynamics (paper eq. 1) in theta_O: each dyad in absolute angles
  // (theta_i, psi_i), and the platform as a free body.
  //   M_dyad = [I1 + m1 r1^2 + m2 l1^2, h cos(psi - theta); ., I2 + m2 r2^2], h = m2 l1 r2,
  //   C_dyad = [0, -h sin(psi - theta) psi'; h sin(psi - theta) theta', 0].
  void CalcOpenChainDynamics(const Pose& q, const VecO& dq_O, MatOO* M_O, MatOO* C_O,
                             VecO* G_O) const {
    const RobotParams<T>& p = p_;
    const T m11 = p.I1 + p.m1 * p.r1 * p.r1 + p.m2 * p.l1 * p.l1;
    const T m22 = p.I2 + p.m2 * p.r2 * p.r2;
    const T h = p.m2 * p.l1 * p.r2;
    const T g1 = p.m1 * p.r1 + p.m2 * p.l1;
    const T g2 = p.m2 * p.r2;
    M_O->setZero();
    C_O->setZero();
    G_O->setZero();
    for (int i = 0; i < kNumActive; ++i) {
      const int a = i, b = kPassiveOffset + i;
      (*M_O)(a, a) = m11;
      (*M_O)(b, b) = m22;
      (*M_O)(a, b) = (*M_O)(b, a) = h * q.cos_rel[i];
      (*C_O)(a, b) = -h * q.sin_rel[i] * dq_O[b];
      (*C_O)(b, a) = h * q.sin_rel[i] * dq_O[a];
      // G = dV/dq with V = -g . (m1 (A + r1 e(theta)) + m2 (B + r2 u)); de/da = n.
      const Vec2<T> n_theta(-q.e_theta[i].y(), q.e_theta[i].x());
      (*G_O)[a] = -g1 * p.gravity.dot(n_theta);
      (*G_O)[b] = -g2 * p.gravity.dot(q.n[i]);
    }
    MatXX M_P;
    VecX G_P;
    Platform::PlatformBody(p, &M_P, &G_P);
    M_O->template bottomRightCorner<kNumTask, kNumTask>() = M_P;
    G_O->template tail<kNumTask>() = G_P;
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
    for (int i = 0; i < kNumActive; ++i) {
      out.push_back({A_[i] + p_.r1 * q.e_theta[i], q.theta[i], p_.m1, p_.I1});
      out.push_back({q.B[i] + p_.r2 * q.u[i], q.psi[i], p_.m2, p_.I2});
    }
    const Vec2<T> P(q.X[0], q.X[1]);
    const T phi = kNumTask > 2 ? q.X[kNumTask - 1] : T(0);
    const T I_p = kNumTask > 2 ? p_.I_p : T(0);
    out.push_back({P, phi, p_.m_p, I_p});
    return out;
  }

 private:
  RobotParams<T> p_;
  std::array<Vec2<T>, kNumActive> A_;
  std::array<T, kNumActive> sigma_;
};

}  // namespace fassmc
