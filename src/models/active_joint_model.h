// The dynamics of a parallel manipulator in active-joint space, assembled by
// the paper's method (eq. 1-5, docs/model.md#dynamics-in-active-joint-space): the open-chain model M_O, C_O, G_O of
// the virtually cut mechanism and the loop-constraint Jacobian
// Psi = d theta_O / d theta_a give
//   M_a = Psi^T M_O Psi,  C_a = Psi^T M_O dPsi/dt + Psi^T C_O Psi,
//   G_a = Psi^T G_O,      F_a = b_v theta' + f_c tanh(theta' / v_s)   (eq. 6),
//   M_a theta'' + C_a theta' + G_a + F_a = tau.
// Templated on the mechanism Mech<T> (models/mechanism.h), and through it on
// the scalar, so double simulation and automatic differentiation (Jet scalars) share it.
//
// Workspace: a Pose holds everything at one configuration; the model itself is
// immutable and safe to share between threads.
#pragma once

#include <cmath>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "common/eigen_types.h"
#include "models/mechanism.h"
#include "models/robot_params.h"

namespace fassmc {

// Settings of forward kinematics by Newton.
struct FkOptions {
  int max_iterations = 25;
  // Newton stops after a step below this [m, rad]; quadratic convergence
  // leaves an error of order tolerance^2, far below rounding.
  double tolerance = 1e-9;
  double max_change = 0.25;        // farther than this from the warm start is a jump to another branch
  double min_conditioning = 1e-7;  // below this inverse condition of J_x: singular
};

namespace internal {
// Whether a mechanism knows its task coordinates only at run time (the generic one).
template <class M, typename = void>
struct HasRuntimeTask : std::false_type {};
template <class M>
struct HasRuntimeTask<M, std::void_t<decltype(std::declval<const M&>().TaskCoordinateNames())>> : std::true_type {};
// Whether a mechanism solves its loops by Newton from a configuration a pose
// keeps (the generic one), rather than in closed form.
template <class M, typename = void>
struct SolvesByNewton : std::false_type {};
template <class M>
struct SolvesByNewton<M, std::void_t<decltype(std::declval<const M&>().SeedPose(
                             std::declval<const typename M::Pose&>(), std::declval<typename M::Pose*>()))>>
    : std::true_type {};
}  // namespace internal

enum class FkStatus { kOk, kNoConvergence, kSingular, kWorkingModeFlip, kBranchJump, kNonFinite };
const char* FkStatusMessage(FkStatus s);

template <class Mech>
class ActiveJointModel {
 public:
  using T = typename Mech::Scalar;
  static constexpr int kN = Mech::kNumActive;
  static constexpr int kNX = Mech::kNumTask;
  static constexpr int kNO = Mech::kNumOpen;
  static_assert(kN == kNX, "the active-joint model needs as many actuators as task coordinates");
  using Mechanism = Mech;
  using Pose = typename Mech::Pose;
  using VecA = Vec<T, kN>;
  using VecX = Vec<T, kNX>;
  // The open-chain vectors are the mechanism's: fixed-size, or (the generic
  // mechanism, docs/urdf.md) of a size known at run time, num_open().
  using VecO = typename Mech::VecO;
  using MatAA = Mat<T, kN, kN>;
  using MatOA = typename Mech::MatOA;
  using MatOO = Eigen::Matrix<T, kNO, kNO, 0, VecO::MaxRowsAtCompileTime, VecO::MaxRowsAtCompileTime>;
  using MatXX = Mat<T, kNX, kNX>;

  // The dynamic terms at one state.
  struct Terms {
    MatAA M;     // M_a
    VecA C_dq;   // C_a theta'
    VecA G;      // G_a
    VecA F;      // F_a
    VecO h;      // H(theta', theta'): the open-chain acceleration the closure forces at theta'' = 0
  };

  // The two singularity measures (docs/model.md#geometry-of-the-3-rrr): `inverse` is
  // min_i |sin_rel_i| = min_i |J_theta_i| / l1, for the dyads
  // |sin(psi_i - theta_i)|, zero when a chain is stretched or folded, for the
  // Delta |u_i . t_i| (docs/delta.md#dynamics) (J_theta singular, type I); `direct` is
  // n / (|J_x|_F |J_x^-1|_F), the inverse Frobenius condition number of J_x
  // scaled into (0, 1], zero at a direct-kinematic (type II) singularity.
  struct Singularity {
    T inverse;
    T direct;
  };

  // The same model in double (values only): Newton and warm starts of a
  // scalar with derivatives run on it.
  using ValueModel = ActiveJointModel<typename Mech::template Rebind<double>>;

  explicit ActiveJointModel(const RobotParams<T>& p) : mech_(p) {
    if constexpr (!std::is_floating_point<T>::value) {
      values_ = std::make_shared<const ValueModel>(p.template Cast<double>());
    }
  }

  const Mech& mechanism() const { return mech_; }

  // The task coordinates' names ("x", "y", "phi", ...) and a well-conditioned
  // pose: the mechanism's, or (the generic mechanism) its robot file's.
  std::vector<std::string> TaskNames() const {
    if constexpr (internal::HasRuntimeTask<Mech>::value) {
      return mech_.TaskCoordinateNames();
    } else {
      return std::vector<std::string>(Mech::TaskNames(), Mech::TaskNames() + kNX);
    }
  }
  Vec<double, kNX> HomePose() const {
    if constexpr (internal::HasRuntimeTask<Mech>::value) {
      return mech_.HomeTaskPose();
    } else {
      return Mech::HomePose();
    }
  }
  const RobotParams<T>& params() const { return mech_.params(); }

  // ---- Kinematics -------------------------------------------------------

  // Closed-form inverse kinematics; false (and the chain) when unreachable.
  bool InverseKinematics(const VecX& X, VecA* theta, int* chain = nullptr) const {
    return mech_.CalcInverseKinematics(X, theta, chain);
  }

  // Inverse kinematics with its first two time derivatives, exact:
  // X' = Psi_X theta' and X'' = Psi_X theta'' + H_X(theta', theta'), where
  // Psi_X is the task block of Psi and H the closure's quadratic term.
  // The configuration there goes to *pose if given.
  // A mechanism solved by Newton starts from *pose's configuration when it
  // holds one (the last sample's, say).
  bool InverseKinematics(const VecX& X, const VecX& dX, const VecX& ddX, VecA* theta,
                         VecA* dtheta, VecA* ddtheta, int* chain = nullptr, Pose* pose = nullptr) const {
    Pose local;
    Pose& q = pose ? *pose : local;
    if constexpr (internal::SolvesByNewton<Mech>::value) {
      if (!mech_.CalcPoseAtTask(X, nullptr, &q, chain)) return false;
      *theta = q.theta;
    } else {
      if (!mech_.CalcInverseKinematics(X, theta, chain)) return false;
      mech_.CalcPose(*theta, X, &q);
    }
    // Psi_X^-1 = J_theta^-1 J_x, with J_theta diagonal.
    const MatXX psi_x_inv = q.J_theta.cwiseInverse().asDiagonal() * q.J_x;
    *dtheta = psi_x_inv * dX;
    const VecO h = mech_.CalcQuadraticAcceleration(q, *dtheta, *dtheta);
    *ddtheta = psi_x_inv * (ddX - h.template tail<kNX>());
    return true;
  }

  // Forward kinematics by Newton on the loop closure, from the warm start *X.
  // On kOk, *X is the pose to machine precision and, if given, *pose is the
  // configuration there; otherwise *X is left unchanged and the status says
  // why (never a silently wrong pose). Newton stops once a step is below
  // opt.tolerance, the step is applied, and quadratic convergence leaves an
  // error of order tolerance^2. For a scalar with derivatives (a Jet, a
  // reverse-mode variable) Newton runs on the values alone, in double, and
  // one more step in T at the solution x*, x = x* - (dPhi/dX)^-1 Phi(theta, x*),
  // gives the derivatives: exactly the implicit ones,
  // dX/dtheta = -(dPhi/dX)^-1 dPhi/dtheta.
  FkStatus ForwardKinematics(const VecA& theta, VecX* X, const FkOptions& opt = {},
                             Pose* pose = nullptr) const {
    Pose local;
    Pose& q = pose ? *pose : local;
    if constexpr (std::is_floating_point<T>::value) {
      return SolveClosure(theta, X, opt, &q);
    } else {
      Vec<double, kN> theta_d;
      Vec<double, kNX> x_d;
      for (int i = 0; i < kN; ++i) theta_d[i] = ValueOf(theta[i]);
      for (int j = 0; j < kNX; ++j) x_d[j] = ValueOf((*X)[j]);
      typename ValueModel::Pose q_d;
      const FkStatus status = values_->ForwardKinematics(theta_d, &x_d, opt, &q_d);
      if (status != FkStatus::kOk) return status;
      VecX x;
      MatXX J_inv;
      for (int j = 0; j < kNX; ++j) {
        x[j] = T(x_d[j]);
        for (int l = 0; l < kNX; ++l) J_inv(j, l) = T(q_d.J_closure_inv(j, l));
      }
      x -= J_inv * mech_.CalcClosureResidual(theta, x);
      mech_.CalcPose(theta, x, &q);
      *X = x;
      return FkStatus::kOk;
    }
  }

  // The configuration at the task pose X by closed-form inverse kinematics
  // (with Psi), each theta_i the angle nearest theta_near_i (without
  // theta_near, q->theta is left unset: the dynamics do not need it); false,
  // with *chain, when a chain cannot reach.
  // Without `with_psi`, Psi is left for CompletePsi.
  bool PoseAtTask(const VecX& X, const VecA* theta_near, Pose* q, int* chain = nullptr,
                  bool with_psi = true) const {
    return mech_.CalcPoseAtTask(X, theta_near, q, chain, with_psi);
  }
  // Makes *to start where `from` is: a mechanism solved by Newton starts its
  // iterations from the configuration a pose keeps; for the closed forms
  // this does nothing.
  void SeedPose(const Pose& from, Pose* to) const {
    if constexpr (internal::SolvesByNewton<Mech>::value) mech_.SeedPose(from, to);
  }
  // Computes Psi of a pose made without it (nothing if it has it).
  void CompletePsi(Pose* q) const {
    if (!q->psi_valid) mech_.CalcPsi(q);
  }

  // X' = Psi_X theta' and its inverse theta' = J_theta^-1 J_x X' (J_theta diagonal).
  VecX TaskVelocity(const Pose& q, const VecA& dtheta) const {
    return q.Psi.template bottomRows<kNX>() * dtheta;
  }
  VecA JointVelocity(const Pose& q, const VecX& dX) const {
    return (q.J_x * dX).cwiseQuotient(q.J_theta);
  }

  // A second-order prediction of the pose after the joints move by dtheta
  // from the configuration q, X + Psi_X dtheta + H_X(dtheta, dtheta) / 2: a
  // warm start that leaves Newton one step.
  // Newton keeps no derivative of its start, so for a scalar with
  // derivatives the prediction is made on values alone (constants of T).
  VecX PredictPose(const Pose& q, const VecA& dtheta) const {
    if constexpr (std::is_floating_point<T>::value) {
      return Predict(q, dtheta);
    } else {
      Vec<double, kN> d;
      for (int i = 0; i < kN; ++i) d[i] = ValueOf(dtheta[i]);
      const Vec<double, kNX> X = values_->PredictPose(q.Values(), d);
      VecX out;
      for (int j = 0; j < kNX; ++j) out[j] = T(X[j]);
      return out;
    }
  }

  Singularity CalcSingularity(const Pose& q) const {
    using std::abs;
    Singularity s;
    s.inverse = abs(q.sin_rel[0]);
    for (int i = 1; i < kN; ++i) {
      const T v = abs(q.sin_rel[i]);
      if (v < s.inverse) s.inverse = v;
    }
    s.direct = InverseConditioning(q.J_x, q.J_x_inv);
    return s;
  }

  // ---- Dynamics ---------------------------------------------------------

  void CalcPose(const VecA& theta, const VecX& X, Pose* q) const { mech_.CalcPose(theta, X, q); }

  // The open-chain matrices of eq. 1 as dense matrices (for checks and
  // reports; the dynamics below apply them as operators).
  MatOO CalcMassMatrixOpen(const Pose& q) const {
    const int n = NumOpen();
    MatOO M(n, n);
    for (int j = 0; j < n; ++j) M.col(j) = mech_.MultiplyMassOpen(q, VecO::Unit(n, j));
    return M;
  }
  MatOO CalcCoriolisMatrixOpen(const Pose& q, const VecA& dtheta) const {
    const VecO dq_O = q.Psi * dtheta;
    const int n = NumOpen();
    MatOO C(n, n);
    for (int j = 0; j < n; ++j) C.col(j) = mech_.MultiplyCoriolisOpen(q, dq_O, VecO::Unit(n, j));
    return C;
  }

  // The number of open-chain coordinates theta_O.
  int NumOpen() const {
    if constexpr (kNO == Eigen::Dynamic) {
      return mech_.num_open();
    } else {
      return kNO;
    }
  }

  // M_a = Psi^T M_O Psi (eq. 5).
  MatAA CalcMassMatrix(const Pose& q) const { return q.Psi.transpose() * MassTimesPsi(q); }

  // dPsi/dt at active velocity dtheta: column j is H(dtheta, e_j).
  MatOA CalcPsiDot(const Pose& q, const VecA& dtheta) const {
    MatOA out(NumOpen(), kN);
    for (int j = 0; j < kN; ++j) {
      out.col(j) = mech_.CalcQuadraticAcceleration(q, dtheta, VecA::Unit(j));
    }
    return out;
  }

  // C_a(theta, theta') w = Psi^T M_O dPsi w + Psi^T C_O Psi w, with dPsi w = H(theta', w).
  VecA CalcCoriolisTimes(const Pose& q, const VecA& dtheta, const VecA& w) const {
    const VecO h = mech_.CalcQuadraticAcceleration(q, dtheta, w);
    return q.Psi.transpose() * (mech_.MultiplyMassOpen(q, h) +
                                mech_.MultiplyCoriolisOpen(q, q.Psi * dtheta, q.Psi * w));
  }

  // C_a = Psi^T M_O dPsi/dt + Psi^T C_O Psi (eq. 5).
  MatAA CalcCoriolisMatrix(const Pose& q, const VecA& dtheta) const {
    MatAA C;
    for (int j = 0; j < kN; ++j) C.col(j) = CalcCoriolisTimes(q, dtheta, VecA::Unit(j));
    return C;
  }

  // G_a = Psi^T G_O.
  VecA CalcGravity(const Pose& q) const { return q.Psi.transpose() * mech_.CalcGravityOpen(q); }

  // Active-joint friction, paper eq. 6: b_v theta' + f_c tanh(theta' / v_s).
  VecA CalcFriction(const VecA& dtheta) const {
    using std::tanh;
    const RobotParams<T>& p = params();
    VecA f;
    for (int i = 0; i < kN; ++i) f[i] = p.b_v * dtheta[i] + p.f_c * tanh(dtheta[i] / p.v_s);
    return f;
  }

  // All terms at once.
  Terms CalcTerms(const Pose& q, const VecA& dtheta) const {
    const VecO dq_O = q.Psi * dtheta;
    Terms t;
    t.h = mech_.CalcQuadraticAcceleration(q, dtheta, dtheta);
    t.M = q.Psi.transpose() * MassTimesPsi(q);
    t.C_dq = q.Psi.transpose() *
             (mech_.MultiplyMassOpen(q, t.h) + mech_.MultiplyCoriolisOpen(q, dq_O, dq_O));
    t.G = q.Psi.transpose() * mech_.CalcGravityOpen(q);
    t.F = CalcFriction(dtheta);
    return t;
  }

  // tau = M_a theta'' + C_a theta' + G_a + F_a (friction of the model's own parameters).
  VecA CalcInverseDynamics(const Pose& q, const VecA& dtheta, const VecA& ddtheta) const {
    const Terms t = CalcTerms(q, dtheta);
    return t.M * ddtheta + t.C_dq + t.G + t.F;
  }

  // theta'' = M_a^-1 (tau - C_a theta' - G_a - F_a).
  VecA CalcForwardDynamics(const Pose& q, const VecA& dtheta, const VecA& tau) const {
    return SolveAcceleration(CalcTerms(q, dtheta), tau);
  }
  static VecA SolveAcceleration(const Terms& t, const VecA& tau) {
    return t.M.inverse() * (tau - t.C_dq - t.G - t.F);
  }

  // X'' = Psi_X theta'' + H_X(theta', theta'), with the terms at (q, theta').
  VecX CalcTaskAcceleration(const Pose& q, const Terms& t, const VecA& ddtheta) const {
    return q.Psi.template bottomRows<kNX>() * ddtheta + t.h.template tail<kNX>();
  }

  // T = 1/2 theta'^T M_a theta'.
  T CalcKineticEnergy(const Pose& q, const VecA& dtheta) const {
    return T(0.5) * dtheta.dot(CalcMassMatrix(q) * dtheta);
  }

  // V = -g . sum_b m_b com_b (zero for a horizontal install), in the
  // mechanism's space (kSpaceDim components: planar or spatial).
  T CalcPotentialEnergy(const Pose& q) const {
    const Vec<T, Mech::kSpaceDim> g = GravityVector<Mech::kSpaceDim>(params());
    T v = T(0);
    for (const auto& b : mech_.CalcBodies(q)) v -= b.mass * g.dot(b.com);
    return v;
  }

 private:
  MatOA MassTimesPsi(const Pose& q) const {
    MatOA MP(NumOpen(), kN);
    for (int j = 0; j < kN; ++j) MP.col(j) = mech_.MultiplyMassOpen(q, q.Psi.col(j));
    return MP;
  }

  VecX Predict(const Pose& q, const VecA& dtheta) const {
    const VecO h = mech_.CalcQuadraticAcceleration(q, dtheta, dtheta);
    return q.X + q.Psi.template bottomRows<kNX>() * dtheta + T(0.5) * h.template tail<kNX>();
  }

  // Newton on the closure at theta from *X (ForwardKinematics, double).
  FkStatus SolveClosure(const VecA& theta, VecX* X, const FkOptions& opt, Pose* pose) const {
    using std::abs;
    Pose& q = *pose;
    VecX x = *X;
    bool converged = false;
    for (int it = 0; it < opt.max_iterations; ++it) {
      mech_.CalcPose(theta, x, &q, /*with_psi=*/false);
      if (converged) break;
      const VecX step = q.J_closure_inv * q.residual;
      x -= step;
      T step_norm = T(0);
      for (int k = 0; k < kNX; ++k) {
        if (!(abs(step[k]) <= step_norm)) step_norm = abs(step[k]);  // NaN stays NaN
      }
      if (!(step_norm == step_norm)) return FkStatus::kNonFinite;
      if (step_norm < T(opt.tolerance)) converged = true;
    }
    if (!converged) return FkStatus::kNoConvergence;
    if (!(q.X == x)) mech_.CalcPose(theta, x, &q, false);
    if (InverseConditioning(q.J_x, q.J_x_inv) < T(opt.min_conditioning)) return FkStatus::kSingular;
    T change = T(0);
    for (int k = 0; k < kNX; ++k) {
      if (abs(x[k] - (*X)[k]) > change) change = abs(x[k] - (*X)[k]);
    }
    if (change > T(opt.max_change)) return FkStatus::kBranchJump;
    if (!mech_.InWorkingMode(q)) return FkStatus::kWorkingModeFlip;
    mech_.CalcPsi(&q);  // for the dynamics
    *X = x;
    return FkStatus::kOk;
  }

  static T InverseConditioning(const MatXX& J, const MatXX& J_inv) {
    using std::sqrt;
    const T prod = sqrt(J.squaredNorm() * J_inv.squaredNorm());
    return T(double(kNX)) / prod;
  }

  Mech mech_;
  std::shared_ptr<const ValueModel> values_;  // scalars with derivatives only
};

}  // namespace fassmc
