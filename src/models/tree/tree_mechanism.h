// The generic mechanism: a closed tree (models/tree/closed_tree.h) behind
// the mechanism interface ActiveJointModel consumes (models/mechanism.h), so
// a robot read from a URDF runs through the same active-joint model as the
// hand-written ones (docs/urdf.md#the-generic-mechanism).
//
// Open-chain coordinates theta_O = (theta, q_p, X): the actuated joints, the
// passive ones (in the tree's order) and the task pose, which is a function
// of q and carries no mass. Hence M_O = [H 0; 0 0] and G_O = [G; 0] with H
// and G the tree's (reordered), C_O the tree's Christoffel Coriolis matrix,
// Psi = d theta_O / d theta = [I; dq_p/dtheta; dX/dtheta], and H(v, w) from
// the twice-differentiated closures. Since the loops are solved by Newton
// rather than in closed form, a Pose keeps the tree's coordinates q and
// each new one is solved from the last (or from home).
//
// For a scalar with derivatives, Newton runs on the values (in double) and
// one Newton step in T at the solution gives the exact first derivatives,
// as ActiveJointModel's forward kinematics does.
#pragma once

#include <cmath>
#include <limits>
#include <memory>
#include <type_traits>
#include <vector>

#include "common/eigen_types.h"
#include "models/robot_params.h"
#include "models/tree/closed_tree.h"

namespace fassmc {

// What a generic mechanism's sizes are at compile time: its actuated joints
// (and task coordinates), the dimension of its space (2 planar, 3 spatial)
// and the largest number of tree coordinates it takes.
template <int kActive, int kSpace, int kMaxTreeQ>
struct TreeShape {
  static constexpr int kNumActive = kActive;
  static constexpr int kSpaceDim = kSpace;
  static constexpr int kMaxQ = kMaxTreeQ;
};

// A body of the tree at one configuration: its centre of mass and mass.
template <typename T, int kSpaceDim>
struct TreeBodyPoint {
  Vec<T, kSpaceDim> com;
  T mass;
};

template <typename T, class Shape>
class TreeMechanism {
 public:
  using Scalar = T;
  template <typename U>
  using Rebind = TreeMechanism<U, Shape>;
  static constexpr int kNumActive = Shape::kNumActive;
  static constexpr int kNumTask = kNumActive;
  static constexpr int kMaxQ = Shape::kMaxQ;
  static constexpr int kMaxOpen = kMaxQ + kNumTask;
  static constexpr int kNumOpen = Eigen::Dynamic;  // num_open() at run time
  static constexpr int kPassiveOffset = kNumActive;
  static constexpr int kSpaceDim = Shape::kSpaceDim;
  static constexpr const char* kName = "urdf";

  using VecA = Vec<T, kNumActive>;
  using VecX = Vec<T, kNumTask>;
  using MatXX = Mat<T, kNumTask, kNumTask>;
  using VecO = Eigen::Matrix<T, Eigen::Dynamic, 1, 0, kMaxOpen, 1>;
  using MatOA = Eigen::Matrix<T, Eigen::Dynamic, kNumActive, 0, kMaxOpen, kNumActive>;
  using VecQ = TreeVec<T, kMaxQ>;
  using MatQ = TreeMat<T, kMaxQ>;
  using MatXQ = Eigen::Matrix<T, kNumTask, Eigen::Dynamic, 0, kNumTask, kMaxQ>;
  using Body = TreeBodyPoint<T, kSpaceDim>;

  // Everything at one configuration that the dynamics reuses.
  struct Pose {
    VecA theta;
    VecX X;
    VecQ q;                      // the tree's coordinates
    bool q_valid = false;        // q solved: the next pose starts from it
    // Positions at q; the velocity pass, when made, at kin_dq (VelocityKinematics).
    mutable TreeKinematics<T, kMaxQ> kin;
    mutable VecQ kin_dq;
    SmallLu<T, kMaxQ> Phi_p_lu;  // the factors of dPhi/dq_p
    T det_Phi_p = T(0);          // det(dPhi/dq_p), for the working mode
    MatXQ J_task;                // dX/dq
    // The tree's mass matrix and gravity forces at q, made by the model
    // `dynamics_of` points to: a pose may pass to a model of other masses (a
    // payload picked), which makes its own.
    mutable MatQ H;
    mutable VecQ G;
    mutable const void* dynamics_of = nullptr;
    VecA residual;               // X - X(q(theta)): zero when X is the pose at theta
    MatXX J_closure_inv;         // the identity: a Newton step in X is X(q(theta))
    MatXX J_x, J_x_inv;          // (dX/dtheta)^-1 and dX/dtheta
    VecA J_theta, sin_rel;       // ones: J_x X' = theta'
    MatOA Psi;                   // d theta_O / d theta
    bool theta_valid = false;
    bool psi_valid = false;
    // How q moves where it was solved (with Psi), from which the next
    // solve starts: q + dq_dtheta (theta' - theta_at_q) at new joint angles,
    // through dtheta_dX at a new task pose.
    Eigen::Matrix<T, Eigen::Dynamic, kNumActive, 0, kMaxQ, kNumActive> dq_dtheta;
    VecA theta_at_q;
    VecX X_at_q;
    MatXX dtheta_dX;
    bool rates_valid = false;

    // The same configuration in another scalar, every derivative zero.
    template <typename U>
    typename TreeMechanism<U, Shape>::Pose Cast() const {
      return Convert<U>([](const auto& m) { return m.template cast<U>().eval(); });
    }
    // The same configuration in double, values only.
    typename TreeMechanism<double, Shape>::Pose Values() const {
      return Convert<double>([](const auto& m) { return m.unaryExpr([](const T& x) { return ValueOf(x); }).eval(); });
    }

   private:
    template <typename U, class F>
    typename TreeMechanism<U, Shape>::Pose Convert(F c) const {
      typename TreeMechanism<U, Shape>::Pose p;
      p.theta = c(theta);
      p.X = c(X);
      p.q = c(q);
      p.q_valid = q_valid;
      p.kin.num_q = kin.num_q;
      p.kin.has_velocity = false;
      p.kin.inertias_of = nullptr;
      p.kin_dq.resize(0);
      for (int i = 0; i < kin.num_q; ++i) {
        p.kin.X_base[i] = {c(kin.X_base[i].E), c(kin.X_base[i].r)};
        p.kin.S_base[i] = c(kin.S_base[i]);
      }
      p.Phi_p_lu = Phi_p_lu.template Convert<U>(c);
      p.det_Phi_p = U(ValueOf(det_Phi_p));
      p.J_task = c(J_task);
      p.H = c(H);
      p.G = c(G);
      p.dynamics_of = nullptr;
      p.residual = c(residual);
      p.J_closure_inv = c(J_closure_inv);
      p.J_x = c(J_x);
      p.J_x_inv = c(J_x_inv);
      p.J_theta = c(J_theta);
      p.sin_rel = c(sin_rel);
      p.Psi = c(Psi);
      p.theta_valid = theta_valid;
      p.psi_valid = psi_valid;
      p.dq_dtheta = c(dq_dtheta);
      p.theta_at_q = c(theta_at_q);
      p.X_at_q = c(X_at_q);
      p.dtheta_dX = c(dtheta_dX);
      p.rates_valid = rates_valid;
      return p;
    }
  };

  // `p.tree` must hold a closed tree assembled and checked at home
  // (AssembleClosedTree) with kNumActive actuated joints and at most kMaxQ
  // coordinates.
  explicit TreeMechanism(const RobotParams<T>& p) : p_(p), ct_(p.tree), values_(p.tree_values) {
    assert(ct_ && values_ && ct_->num_active() == kNumActive && ct_->num_q() <= kMaxQ);
  }

  const RobotParams<T>& params() const { return p_; }
  const ClosedTree<T>& closed_tree() const { return *ct_; }
  int num_open() const { return ct_->num_q() + kNumTask; }

  // The task coordinates' names and the robot file's home pose.
  std::vector<std::string> TaskCoordinateNames() const {
    std::vector<std::string> names;
    for (TaskCoordinate c : ct_->coordinates) names.push_back(EnumName(c));
    return names;
  }
  Vec<double, kNumTask> HomeTaskPose() const { return Vec<double, kNumTask>::Map(ct_->home.data()); }
  int num_passive() const { return static_cast<int>(ct_->passive.size()); }

  // Makes *to start its Newton iterations from `from`'s configuration.
  void SeedPose(const Pose& from, Pose* to) const {
    to->q = from.q;
    to->q_valid = from.q_valid;
    to->rates_valid = from.rates_valid;
    if (from.rates_valid) {
      to->dq_dtheta = from.dq_dtheta;
      to->theta_at_q = from.theta_at_q;
      to->X_at_q = from.X_at_q;
      to->dtheta_dX = from.dtheta_dX;
    }
  }

  // ---- Kinematics -------------------------------------------------------

  // Inverse kinematics by Newton from the home configuration; false (chain 0)
  // when Newton does not reach X.
  bool CalcInverseKinematics(const VecX& X, VecA* theta, int* chain = nullptr) const {
    Pose q;
    if (!CalcPoseAtTask(X, nullptr, &q, chain, false)) return false;
    for (int j = 0; j < kNumActive; ++j) (*theta)[j] = q.q[ct_->actuated[j]];
    return true;
  }

  // The configuration at theta: forward kinematics from q->q (or from the
  // inverse kinematics of X when q holds none), the residual X - X(q) and
  // Psi (always: J_x comes with it, so `with_psi` changes nothing here); H
  // and G are made when the dynamics first ask (MakeDynamics).
  void CalcPose(const VecA& theta, const VecX& X, Pose* q, bool with_psi = true) const {
    if constexpr (std::is_floating_point<T>::value) {
      // The configuration the pose has (forward kinematics' second pass):
      // only X and the residual change.
      if (q->q_valid && q->theta_valid && q->psi_valid && q->theta == theta) {
        q->X = X;
        q->residual = X - VecX(CalcTaskPose(*ct_, q->kin));
        return;
      }
    }
    if (!q->q_valid) {
      if (!SolveFromHome(X, &q->q)) q->q = StartQ();
    } else if (q->rates_valid) {
      q->q += q->dq_dtheta.lazyProduct(VecA(theta - q->theta_at_q));
    }
    const bool closed = SolveQ(X, /*fk=*/true, &theta, &q->q, &q->kin);
    q->q_valid = closed;
    q->theta = theta;
    q->theta_valid = true;
    ClosePose(X, q, with_psi, closed);
    if (!closed) q->residual.setConstant(T(std::numeric_limits<double>::quiet_NaN()));
  }

  // Inverse kinematics and the configuration there in one pass, from q->q
  // (or home); theta is set from q (its actuated entries, continuous with
  // the start). False, with *chain = 0, when Newton does not reach X.
  bool CalcPoseAtTask(const VecX& X, const VecA* theta_near, Pose* q, int* chain = nullptr,
                      bool with_psi = true) const {
    bool solved;
    if (!q->q_valid) {
      solved = SolveFromHome(X, &q->q, &q->kin);
    } else {
      if (q->rates_valid) q->q += q->dq_dtheta.lazyProduct(VecA(q->dtheta_dX * TaskDifference(X, q->X_at_q)));
      solved = SolveQ(X, /*fk=*/false, nullptr, &q->q, &q->kin);
    }
    if (!solved) {
      q->q_valid = false;
      if (chain) *chain = 0;
      return false;
    }
    q->q_valid = true;
    for (int j = 0; j < kNumActive; ++j) q->theta[j] = q->q[ct_->actuated[j]];
    q->theta_valid = true;
    ClosePose(X, q, with_psi, true);
    (void)theta_near;
    return true;
  }

  // Completes a pose computed without Psi (nothing if it has it).
  void CalcPsi(Pose* q) const {
    if (q->psi_valid) return;
    FillPsi(Columns(CalcClosureJacobian(*ct_, q->kin), ct_->actuated), q);
  }

  // X - X(q(theta)) with q solved from the home configuration.
  VecA CalcClosureResidual(const VecA& theta, const VecX& X) const {
    VecQ q;
    if (!SolveFromHome(X, &q) || !SolveQ(X, /*fk=*/true, &theta, &q)) {
      return VecA::Constant(T(std::numeric_limits<double>::quiet_NaN()));
    }
    TreeKinematics<T, kMaxQ> kin;
    CalcTreeKinematics(ct_->tree, q, &kin);
    return X - VecX(CalcTaskPose(*ct_, kin));
  }

  // The passive coordinates q_p (theta_O's middle block).
  VecQ CalcPassiveAngles(const Pose& q) const {
    VecQ out(num_passive());
    for (int k = 0; k < num_passive(); ++k) out[k] = q.q[ct_->passive[k]];
    return out;
  }

  // Whether the pose is in the home working mode: inverse kinematics'
  // Jacobian has the sign it has there (ClosedTree::working_mode).
  bool InWorkingMode(const Pose& q) const {
    return WorkingModeSign(q.det_Phi_p, T(q.J_x_inv.determinant())) == ct_->working_mode;
  }

  std::vector<Body> CalcBodies(const Pose& q) const {
    std::vector<Body> bodies;
    for (int i = 0; i < ct_->num_q(); ++i) {
      const SpatialInertia<T>& in = ct_->tree.bodies[i].inertia;
      const Transform<T>& X = q.kin.X_base[i];
      const Vec3<T> moment = X.E.transpose() * in.h + in.m * X.r;
      const Vec3<T> com = in.m > T(0) ? Vec3<T>(moment / in.m) : Vec3<T>(X.r);
      bodies.push_back({com.template head<kSpaceDim>(), in.m});
    }
    return bodies;
  }

  // ---- Dynamics ---------------------------------------------------------

  // H(v, w) = dPsi[v] w, symmetric: h(v) at v = w, else (h(v + w) - h(v - w)) / 4.
  VecO CalcQuadraticAcceleration(const Pose& q, const VecA& v, const VecA& w) const {
    if (v == w) return LoopAcceleration(q, v);
    return T(0.25) * (LoopAcceleration(q, v + w) - LoopAcceleration(q, v - w));
  }

  // M_O x = [H x_q; 0].
  VecO MultiplyMassOpen(const Pose& q, const VecO& x) const {
    MakeDynamics(q);
    return ToOpen(VecQ(q.H.lazyProduct(FromOpen(x))));
  }

  // C_O(u) x, the tree's Christoffel form, symmetric in (u, x):
  // c(u) = C(q, u) u at x = u, else (c(u + x) - c(u - x)) / 4.
  VecO MultiplyCoriolisOpen(const Pose& q, const VecO& u, const VecO& x) const {
    const VecQ uq = FromOpen(u), xq = FromOpen(x);
    if (u == x) return ToOpen(Coriolis(q, uq));
    return ToOpen(VecQ(T(0.25) * (Coriolis(q, uq + xq) - Coriolis(q, uq - xq))));
  }

  VecO CalcGravityOpen(const Pose& q) const {
    MakeDynamics(q);
    return ToOpen(q.G);
  }

 private:
  // Psi from the actuated columns Phi_a of the closure's Jacobian and the
  // pose's factors of its passive ones.
  void FillPsi(const MatQ& Phi_a, Pose* q) const {
    const int n = ct_->num_q(), na = kNumActive, np = num_passive();
    // dq_p/dtheta = -Phi_p^-1 Phi_a; the tree's Psi_q, then X's rows.
    const MatQ dp = -q->Phi_p_lu.Solve(Phi_a);
    MatQ Psi_q = MatQ::Zero(n, na);
    for (int j = 0; j < na; ++j) Psi_q(ct_->actuated[j], j) = T(1);
    for (int k = 0; k < np; ++k) Psi_q.row(ct_->passive[k]) = dp.row(k);
    const MatXX Psi_X = q->J_task.lazyProduct(Psi_q);
    q->Psi.resize(num_open(), na);
    q->Psi.template topRows<kNumActive>().setIdentity();
    q->Psi.middleRows(na, np) = dp;
    q->Psi.template bottomRows<kNumTask>() = Psi_X;
    q->J_x_inv = Psi_X;
    q->J_x = Psi_X.inverse();
    q->psi_valid = true;
    q->dq_dtheta = Psi_q.leftCols(na);
    for (int j = 0; j < na; ++j) q->theta_at_q[j] = q->q[ct_->actuated[j]];
    q->X_at_q = q->X - q->residual;
    q->dtheta_dX = q->J_x;
    q->rates_valid = true;
  }

  // X - X0, its angles wrapped into (-pi, pi].
  VecX TaskDifference(const VecX& X, const VecX& X0) const {
    VecX d = X - X0;
    for (int k = 0; k < kNumTask; ++k) {
      if (IsAngle(ct_->coordinates[k])) d[k] = WrapAngle(d[k]);
    }
    return d;
  }

  // The configuration to start Newton from when a pose holds none.
  VecQ StartQ() const {
    VecQ q(ct_->num_q());
    for (int i = 0; i < ct_->num_q(); ++i) q[i] = T(ct_->home_q[i]);
    return q;
  }

  // Inverse kinematics at X from the home configuration: Newton straight
  // there, or, when that fails (X far from home), along the segment from the
  // home pose to X in 16 steps, each solve starting from the last, so that
  // the configuration stays in the home working and assembly modes.
  bool SolveFromHome(const VecX& X, VecQ* q, TreeKinematics<T, kMaxQ>* kin = nullptr) const {
    *q = StartQ();
    if (SolveQ(X, /*fk=*/false, nullptr, q, kin)) return true;
    constexpr int kSteps = 16;
    const VecX home = HomeTaskPose().template cast<T>();
    const VecX d = TaskDifference(X, home);
    *q = StartQ();
    for (int k = 1; k <= kSteps; ++k) {
      const VecX Xk = k == kSteps ? X : VecX(home + T(double(k) / kSteps) * d);
      if (!SolveQ(Xk, /*fk=*/false, nullptr, q, kin)) return false;
    }
    return true;
  }

  // Newton on values from *q (forward kinematics at theta with `fk`, else
  // inverse kinematics at X), then one step in T for the derivatives. In
  // double, *kin (if given) then holds the kinematics at the solution.
  bool SolveQ(const VecX& X, bool fk, const VecA* theta, VecQ* q, TreeKinematics<T, kMaxQ>* kin = nullptr) const {
    TreeVec<double, kMaxQ> qd(q->size());
    for (int i = 0; i < q->size(); ++i) qd[i] = ValueOf((*q)[i]);
    Vec<double, kNumTask> Xd;
    Vec<double, kNumActive> thd;
    for (int j = 0; j < kNumTask; ++j) Xd[j] = ValueOf(X[j]);
    if (theta) {
      for (int j = 0; j < kNumActive; ++j) thd[j] = ValueOf((*theta)[j]);
    }
    TreeKinematics<double, kMaxQ>* kin_d = nullptr;
    if constexpr (std::is_floating_point<T>::value) kin_d = kin;
    const ClosedTreeNewtonOptions opt;
    const bool ok = fk ? SolveClosure(*values_, thd, &qd, opt, kin_d) : SolveTask(*values_, Xd, &qd, opt, kin_d);
    if (!ok) return false;
    if constexpr (std::is_floating_point<T>::value) {
      *q = qd;
    } else {
      (void)kin;
      *q = qd.template cast<T>();
      fk ? StepClosure(*theta, q) : StepTask(X, q);
    }
    return true;
  }

  // One Newton step in T at a solution: q_p -= Phi_p^-1 Phi(theta, q_p).
  void StepClosure(const VecA& theta, VecQ* q) const {
    for (int j = 0; j < kNumActive; ++j) (*q)[ct_->actuated[j]] = theta[j];
    TreeKinematics<T, kMaxQ> kin;
    CalcTreeKinematics(ct_->tree, *q, &kin);
    const VecQ step =
        SmallLu<T, kMaxQ>(Columns(CalcClosureJacobian(*ct_, kin), ct_->passive)).Solve(fassmc::CalcClosureResidual(*ct_, kin));
    for (int k = 0; k < num_passive(); ++k) (*q)[ct_->passive[k]] -= step[k];
  }
  // One Newton step in T at a solution of inverse kinematics.
  void StepTask(const VecX& X, VecQ* q) const {
    TreeKinematics<T, kMaxQ> kin;
    CalcTreeKinematics(ct_->tree, *q, &kin);
    *q -= SmallLu<T, kMaxQ>(CalcInverseKinematicsJacobian(*ct_, kin)).Solve(CalcTaskResidual(*ct_, kin, X));
  }

  // The kinematics at q (unless `solved` says the double Newton left them
  // there), the residual, the Jacobians and Psi.
  void ClosePose(const VecX& X, Pose* q, bool with_psi, bool solved) const {
    if (!(solved && std::is_floating_point<T>::value)) CalcTreeKinematics(ct_->tree, q->q, &q->kin);
    q->X = X;
    q->residual = X - VecX(CalcTaskPose(*ct_, q->kin));
    q->J_closure_inv.setIdentity();
    q->J_theta.setOnes();
    q->sin_rel.setOnes();
    const MatQ Phi_q = CalcClosureJacobian(*ct_, q->kin);
    q->Phi_p_lu = SmallLu<T, kMaxQ>(Columns(Phi_q, ct_->passive));
    q->det_Phi_p = q->Phi_p_lu.Determinant();
    q->J_task = CalcTaskJacobian(*ct_, q->kin);
    q->dynamics_of = nullptr;
    // J_x, which the joint velocities need, comes with Psi: always made.
    (void)with_psi;
    FillPsi(Columns(Phi_q, ct_->actuated), q);
  }

  // H and G at the pose's q for this model's masses, unless the pose has them.
  void MakeDynamics(const Pose& q) const {
    if (q.dynamics_of == ct_.get()) return;
    CalcTreeInertias(ct_->tree, &q.kin);
    q.H = CalcMassMatrix(ct_->tree, q.kin);
    if (IsZero(ct_->tree.gravity)) {
      q.G.setZero(ct_->num_q());
    } else {
      q.G = CalcGravityForces(ct_->tree, q.kin);
    }
    q.dynamics_of = ct_.get();
  }

  // Whether a double vector is zero (so its terms can be skipped); for a
  // scalar with derivatives, never (a derivative may not be).
  static bool IsZero(const Vec3<T>& v) {
    if constexpr (std::is_floating_point<T>::value) {
      return v.isZero(0);
    } else {
      return false;
    }
  }

  // The pose's kinematics with the velocity pass at dq, made into the pose
  // (once per dq in double).
  const TreeKinematics<T, kMaxQ>& VelocityKinematics(const Pose& q, const VecQ& dq) const {
    if constexpr (std::is_floating_point<T>::value) {
      if (q.kin.has_velocity && q.kin_dq.size() == dq.size() && q.kin_dq == dq) return q.kin;
    }
    CalcTreeVelocities(ct_->tree, dq, &q.kin);
    q.kin_dq = dq;
    return q.kin;
  }

  // h(v): the open-chain acceleration the loops force at theta' = v, theta'' = 0.
  VecO LoopAcceleration(const Pose& q, const VecA& v) const {
    const VecO dq_O = q.Psi.lazyProduct(v);
    const TreeKinematics<T, kMaxQ>& kin = VelocityKinematics(q, FromOpen(dq_O));
    const VecQ dp = -q.Phi_p_lu.Solve(CalcClosureBias(*ct_, kin));
    VecQ qdd = VecQ::Zero(ct_->num_q());
    for (int k = 0; k < num_passive(); ++k) qdd[ct_->passive[k]] = dp[k];
    VecO out = VecO::Zero(num_open());
    out.segment(kNumActive, num_passive()) = dp;
    out.template tail<kNumTask>() = q.J_task.lazyProduct(qdd) + CalcTaskBias(*ct_, kin);
    return out;
  }

  VecQ Coriolis(const Pose& q, const VecQ& dq) const {
    MakeDynamics(q);  // the inertias in base coordinates, for this model's masses
    return CalcCoriolisForces(ct_->tree, VelocityKinematics(q, dq));
  }

  // theta_O's (theta, q_p) part in the tree's order, and back (X's part zero).
  VecQ FromOpen(const VecO& x) const {
    VecQ out(ct_->num_q());
    for (int j = 0; j < kNumActive; ++j) out[ct_->actuated[j]] = x[j];
    for (int k = 0; k < num_passive(); ++k) out[ct_->passive[k]] = x[kNumActive + k];
    return out;
  }
  VecO ToOpen(const VecQ& xq) const {
    VecO out = VecO::Zero(num_open());
    for (int j = 0; j < kNumActive; ++j) out[j] = xq[ct_->actuated[j]];
    for (int k = 0; k < num_passive(); ++k) out[kNumActive + k] = xq[ct_->passive[k]];
    return out;
  }

  RobotParams<T> p_;
  std::shared_ptr<const ClosedTree<T>> ct_;
  std::shared_ptr<const ClosedTree<double>> values_;
};

}  // namespace fassmc
