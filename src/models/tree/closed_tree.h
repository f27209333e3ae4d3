// A parallel robot as a tree with loop closures (docs/urdf.md#closures): the
// tree a URDF describes, the pairs of frames whose origins the loops keep
// together, the actuated joints and the task frame. Here are its kinematics
// in all the tree's coordinates q: the closure residual Phi(q) and its
// Jacobian, the task pose X(q) and its Jacobian, forward kinematics
// (theta -> q by Newton on Phi) and inverse kinematics (X -> q by Newton on
// Phi and X(q) - X), the loop-constraint Jacobian Psi = dq/dtheta and the
// closure's quadratic term. Templated on the scalar; Newton itself runs in
// the caller's scalar (double for values, see the generic mechanism).
#pragma once

#include <array>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/LU>

#include "common/fields.h"
#include "models/tree/small_lu.h"
#include "models/tree/tree_dynamics.h"

namespace fassmc {

// A task coordinate of the task frame's pose: its origin's x, y, z, or the
// angles of R = Rz(yaw) Ry(pitch) Rx(roll).
enum class TaskCoordinate { kX, kY, kZ, kRoll, kPitch, kYaw };

template <>
struct EnumTable<TaskCoordinate> {
  static constexpr const char* kNoun = "task coordinate";
  static constexpr std::array<std::pair<TaskCoordinate, const char*>, 6> kEntries{
      {{TaskCoordinate::kX, "x"},
       {TaskCoordinate::kY, "y"},
       {TaskCoordinate::kZ, "z"},
       {TaskCoordinate::kRoll, "roll"},
       {TaskCoordinate::kPitch, "pitch"},
       {TaskCoordinate::kYaw, "yaw"}}};
};

inline bool IsAngle(TaskCoordinate c) { return c == TaskCoordinate::kRoll || c == TaskCoordinate::kPitch || c == TaskCoordinate::kYaw; }

// A point closure: the origins of frames a and b coincide (a ball joint).
template <typename T>
struct TreeClosure {
  TreeFrame<T> a, b;

  template <typename U>
  TreeClosure<U> Cast() const {
    return {a.template Cast<U>(), b.template Cast<U>()};
  }
};

template <typename T>
struct ClosedTree {
  KinematicTree<T> tree;
  std::vector<TreeClosure<T>> closures;
  std::vector<int> actuated;                 // q index of each actuated joint, in the order of theta
  std::vector<int> passive;                  // the other q indices, in order
  TreeFrame<T> task;                         // the task frame
  std::vector<TaskCoordinate> coordinates;   // X, in order
  // The closure rows kept (row 3 k + d: component d of closure k's
  // a - b), independent where the robot was checked: a planar robot's
  // out-of-plane rows, zero everywhere, are left out.
  std::vector<int> rows;
  std::vector<double> home;    // the home task pose, where the robot was checked
  std::vector<double> home_q;  // the configuration there: Newton's start when there is no other
  // The sign of det d(Phi, X)/dq at home: inverse kinematics' Jacobian, which
  // changes sign only through an inverse singularity, so a pose with the
  // other sign has left the home working mode (docs/urdf.md#closures).
  int working_mode = 1;

  int num_q() const { return tree.num_q(); }
  int num_active() const { return static_cast<int>(actuated.size()); }

  template <typename U>
  ClosedTree<U> Cast() const {
    ClosedTree<U> c;
    c.tree = tree.template Cast<U>();
    for (const auto& k : closures) c.closures.push_back(k.template Cast<U>());
    c.actuated = actuated;
    c.passive = passive;
    c.task = task.template Cast<U>();
    c.coordinates = coordinates;
    c.rows = rows;
    c.home = home;
    c.home_q = home_q;
    c.working_mode = working_mode;
    return c;
  }
};

// A point mass added at the task frame's origin (a payload at P), to the
// body that carries it; nothing for a task frame on the base.
template <typename T>
void AddTaskPointMass(ClosedTree<T>* ct, const T& mass) {
  if (ct->task.body < 0) return;
  SpatialInertia<T>& in = ct->tree.bodies[ct->task.body].inertia;
  in = in + SpatialInertia<T>::FromMassCom(mass, ct->task.X.r, Mat3<T>::Zero());
}

// One angle of the task frame's rotation R = Rz(yaw) Ry(pitch) Rx(roll),
// pitch in [-pi/2, pi/2].
template <typename T>
T TaskAngle(const Mat3<T>& R, TaskCoordinate c) {
  using std::atan2;
  using std::sqrt;
  if (c == TaskCoordinate::kRoll) return atan2(R(2, 1), R(2, 2));
  if (c == TaskCoordinate::kPitch) return atan2(-R(2, 0), sqrt(R(0, 0) * R(0, 0) + R(1, 0) * R(1, 0)));
  return atan2(R(1, 0), R(0, 0));
}

// The map between the angular velocity omega (base frame) and the angle
// rates, omega = E(rpy) rpy' with
//   E = [cy cp, -sy, 0; sy cp, cy, 0; -sp, 0, 1],
// its cosines and sines read from R itself (cp = |(R00, R10)| >= 0,
// sp = -R20, (cy, sy) = (R00, R10) / cp): no trigonometric call.
template <typename T>
struct RpyRateMap {
  T cp, sp, cy, sy;

  explicit RpyRateMap(const Mat3<T>& R) {
    using std::sqrt;
    cp = sqrt(R(0, 0) * R(0, 0) + R(1, 0) * R(1, 0));
    sp = -R(2, 0);
    cy = R(0, 0) / cp;
    sy = R(1, 0) / cp;
  }
  // rpy' = E^-1 omega: roll' = (cy wx + sy wy) / cp, pitch' = cy wy - sy wx,
  // yaw' = wz + sp roll'.
  Vec3<T> Rates(const Vec3<T>& w) const {
    const T roll = (cy * w[0] + sy * w[1]) / cp;
    return Vec3<T>(roll, cy * w[1] - sy * w[0], w[2] + sp * roll);
  }
  // E' rpy' at the rates rpy' (E' the time derivative of E).
  Vec3<T> RateTerm(const Vec3<T>& rpy_dot) const {
    const T dr = rpy_dot[0], dp = rpy_dot[1], dy = rpy_dot[2];
    return Vec3<T>((-cy * sp * dp - sy * cp * dy) * dr - cy * dy * dp, (-sy * sp * dp + cy * cp * dy) * dr - sy * dy * dp,
                   -cp * dp * dr);
  }
};

// Whether the task has an angle among its coordinates.
inline bool HasAngle(const std::vector<TaskCoordinate>& coordinates) {
  for (TaskCoordinate c : coordinates) {
    if (IsAngle(c)) return true;
  }
  return false;
}

// d wrapped into (-pi, pi] (d itself when it is there): the difference of
// two angles. The shift is a multiple of 2 pi chosen on the value, so a
// derivative passes unchanged.
template <typename T>
T WrapAngle(const T& d) {
  constexpr double kPi = 3.141592653589793, kTwoPi = 6.283185307179586;
  const double v = ValueOf(d);
  if (v > -kPi && v <= kPi) return d;
  double k = std::round(v / kTwoPi);
  if (v - k * kTwoPi <= -kPi) k -= 1;
  if (v - k * kTwoPi > kPi) k += 1;
  return d - T(k * kTwoPi);
}

// The kept rows of per_closure(closure), a 3-vector for each closure.
// The kept rows come closure by closure, so each closure's vector is made once.
template <int kMaxQ, typename T, class F>
TreeVec<T, kMaxQ> ClosureRows(const ClosedTree<T>& ct, F&& per_closure) {
  TreeVec<T, kMaxQ> r(ct.rows.size());
  int closure = -1;
  Vec3<T> v;
  for (size_t k = 0; k < ct.rows.size(); ++k) {
    if (ct.rows[k] / 3 != closure) {
      closure = ct.rows[k] / 3;
      v = per_closure(ct.closures[closure]);
    }
    r[k] = v[ct.rows[k] % 3];
  }
  return r;
}

// The closure residual Phi(q): the kept rows of a - b for every closure.
template <int kMaxQ, typename T>
TreeVec<T, kMaxQ> CalcClosureResidual(const ClosedTree<T>& ct, const TreeKinematics<T, kMaxQ>& kin) {
  return ClosureRows<kMaxQ>(ct, [&](const TreeClosure<T>& c) -> Vec3<T> {
    return CalcFrameOrigin(kin, c.a) - CalcFrameOrigin(kin, c.b);
  });
}

// dPhi/dq, and the closure's acceleration at q'' = 0 (Phi_q' q'): with q''
// the accelerations, Phi_q q'' + (this) = 0 keeps the loops closed.
template <int kMaxQ, typename T>
TreeMat<T, kMaxQ> CalcClosureJacobian(const ClosedTree<T>& ct, const TreeKinematics<T, kMaxQ>& kin) {
  TreeMat<T, kMaxQ> J(ct.rows.size(), ct.num_q());
  int closure = -1;
  Eigen::Matrix<T, 3, Eigen::Dynamic, 0, 3, kMaxQ> d(3, ct.num_q());
  for (size_t k = 0; k < ct.rows.size(); ++k) {
    if (ct.rows[k] / 3 != closure) {
      closure = ct.rows[k] / 3;
      d.setZero();
      AddOriginJacobian(ct.tree, kin, ct.closures[closure].a, 1.0, &d);
      AddOriginJacobian(ct.tree, kin, ct.closures[closure].b, -1.0, &d);
    }
    J.row(k) = d.row(ct.rows[k] % 3);
  }
  return J;
}
template <int kMaxQ, typename T>
TreeVec<T, kMaxQ> CalcClosureBias(const ClosedTree<T>& ct, const TreeKinematics<T, kMaxQ>& kin) {
  return ClosureRows<kMaxQ>(ct, [&](const TreeClosure<T>& c) -> Vec3<T> {
    return (CalcFrameBiasAcceleration(ct.tree, kin, c.a) - CalcFrameBiasAcceleration(ct.tree, kin, c.b)).template tail<3>();
  });
}

// The task pose X(q): the chosen coordinates of the task frame's pose.
template <int kMaxQ, typename T>
TreeVec<T, kMaxQ> CalcTaskPose(const ClosedTree<T>& ct, const TreeKinematics<T, kMaxQ>& kin) {
  const Transform<T> X = CalcFramePose(kin, ct.task);
  TreeVec<T, kMaxQ> x(ct.coordinates.size());
  for (size_t k = 0; k < ct.coordinates.size(); ++k) {
    const TaskCoordinate c = ct.coordinates[k];
    x[k] = IsAngle(c) ? TaskAngle(Mat3<T>(X.Rotation()), c) : X.Origin()[static_cast<int>(c)];
  }
  return x;
}

// dX/dq: the task frame's Jacobian, its angular rows turned into angle rates
// by E(rpy)^-1.
template <int kMaxQ, typename T>
TreeMat<T, kMaxQ> CalcTaskJacobian(const ClosedTree<T>& ct, const TreeKinematics<T, kMaxQ>& kin) {
  const FrameJacobian<T, kMaxQ> J = CalcFrameJacobian(ct.tree, kin, ct.task);
  Eigen::Matrix<T, 3, Eigen::Dynamic, 0, 3, kMaxQ> J_rpy(3, J.cols());
  if (HasAngle(ct.coordinates)) {
    const RpyRateMap<T> E(CalcFramePose(kin, ct.task).Rotation());
    for (int j = 0; j < J.cols(); ++j) J_rpy.col(j) = E.Rates(Vec3<T>(J.col(j).template head<3>()));
  }
  TreeMat<T, kMaxQ> out(ct.coordinates.size(), ct.num_q());
  for (size_t k = 0; k < ct.coordinates.size(); ++k) {
    const int c = static_cast<int>(ct.coordinates[k]);
    if (c < 3) {
      out.row(k) = J.row(3 + c);
    } else {
      out.row(k) = J_rpy.row(c - 3);
    }
  }
  return out;
}

// Inverse kinematics' Jacobian d(Phi, X)/dq: the closure rows, then the
// task's (square: the rows number the coordinates at a checked robot).
template <int kMaxQ, typename T>
TreeMat<T, kMaxQ> CalcInverseKinematicsJacobian(const ClosedTree<T>& ct, const TreeKinematics<T, kMaxQ>& kin) {
  TreeMat<T, kMaxQ> J(ct.rows.size() + ct.coordinates.size(), ct.num_q());
  J << CalcClosureJacobian(ct, kin), CalcTaskJacobian(ct, kin);
  return J;
}

// The working mode from det(Phi_p), Phi_p = dPhi/dq_p, and det(Psi_X),
// Psi_X = dX/dtheta: their product is the determinant of inverse kinematics'
// Jacobian with its columns ordered (q_p, theta) (the Schur complement:
// det [Phi_p Phi_a; J_p J_a] = det(Phi_p) det(J_a - J_p Phi_p^-1 Phi_a)),
// whose sign changes only through an inverse singularity.
template <typename T>
int WorkingModeSign(const T& det_Phi_p, const T& det_Psi_X) {
  return det_Phi_p * det_Psi_X < T(0) ? -1 : 1;
}

// X'' at q'' = 0: the frame's bias acceleration, its angular part as angle
// accelerations, rpy'' = E^-1 (omega' - E' rpy').
template <int kMaxQ, typename T>
TreeVec<T, kMaxQ> CalcTaskBias(const ClosedTree<T>& ct, const TreeKinematics<T, kMaxQ>& kin) {
  const Vec6<T> a = CalcFrameBiasAcceleration(ct.tree, kin, ct.task);
  Vec3<T> rpy_ddot = Vec3<T>::Zero();
  if (HasAngle(ct.coordinates)) {
    const RpyRateMap<T> E(CalcFramePose(kin, ct.task).Rotation());
    const Vec3<T> omega =
        ct.task.body < 0 ? Vec3<T>(Vec3<T>::Zero()) : Vec3<T>(kin.v[ct.task.body].template head<3>());
    const Vec3<T> rpy_dot = E.Rates(omega);
    rpy_ddot = E.Rates(Vec3<T>(a.template head<3>() - E.RateTerm(rpy_dot)));
  }
  TreeVec<T, kMaxQ> out(ct.coordinates.size());
  for (size_t k = 0; k < ct.coordinates.size(); ++k) {
    const int c = static_cast<int>(ct.coordinates[k]);
    out[k] = c < 3 ? a[3 + c] : rpy_ddot[c - 3];
  }
  return out;
}

// The columns of `m` at `indices`.
template <int kMaxQ, typename T>
TreeMat<T, kMaxQ> Columns(const TreeMat<T, kMaxQ>& m, const std::vector<int>& indices) {
  TreeMat<T, kMaxQ> out(m.rows(), indices.size());
  for (size_t k = 0; k < indices.size(); ++k) out.col(k) = m.col(indices[k]);
  return out;
}

// The loop-constraint Jacobian in the tree's coordinates, Psi_q = dq/dtheta:
// the actuated rows the identity, the passive ones -Phi_p^-1 Phi_a (the
// closure's Jacobian split by columns). The kinematics must be at a closed
// configuration away from a direct singularity (Phi_p regular).
template <int kMaxQ, typename T>
TreeMat<T, kMaxQ> CalcPsiTree(const ClosedTree<T>& ct, const TreeMat<T, kMaxQ>& Phi_q) {
  const int n = ct.num_q(), na = ct.num_active();
  const TreeMat<T, kMaxQ> Phi_p = Columns(Phi_q, ct.passive);
  const TreeMat<T, kMaxQ> dp = -SmallLu<T, kMaxQ>(Phi_p).Solve(Columns(Phi_q, ct.actuated));
  TreeMat<T, kMaxQ> Psi = TreeMat<T, kMaxQ>::Zero(n, na);
  for (int j = 0; j < na; ++j) Psi(ct.actuated[j], j) = T(1);
  for (size_t k = 0; k < ct.passive.size(); ++k) Psi.row(ct.passive[k]) = dp.row(k);
  return Psi;
}

// The working mode of the configuration in kin (ClosedTree::working_mode).
template <int kMaxQ, typename T>
int WorkingModeOf(const ClosedTree<T>& ct, const TreeKinematics<T, kMaxQ>& kin) {
  const TreeMat<T, kMaxQ> Phi_q = CalcClosureJacobian(ct, kin);
  const TreeMat<T, kMaxQ> Psi_X = CalcTaskJacobian(ct, kin) * CalcPsiTree(ct, Phi_q);
  return WorkingModeSign(SmallLu<T, kMaxQ>(Columns(Phi_q, ct.passive)).Determinant(),
                         SmallLu<T, kMaxQ>(Psi_X).Determinant());
}

// The passive accelerations the loops force when theta'' = 0 at the
// kinematics' velocity: q_p'' = -Phi_p^-1 (Phi_q' q'), q_a'' = 0.
template <int kMaxQ, typename T>
TreeVec<T, kMaxQ> CalcClosureAcceleration(const ClosedTree<T>& ct, const TreeMat<T, kMaxQ>& Phi_q,
                                          const TreeKinematics<T, kMaxQ>& kin) {
  const TreeVec<T, kMaxQ> dp = -SmallLu<T, kMaxQ>(Columns(Phi_q, ct.passive)).Solve(CalcClosureBias(ct, kin));
  TreeVec<T, kMaxQ> qdd = TreeVec<T, kMaxQ>::Zero(ct.num_q());
  for (size_t k = 0; k < ct.passive.size(); ++k) qdd[ct.passive[k]] = dp[k];
  return qdd;
}

struct ClosedTreeNewtonOptions {
  int max_iterations = 30;
  double tolerance = 1e-12;           // on the largest step [rad, m]
  double residual_tolerance = 1e-15;  // or on the largest residual [m, rad]
};

namespace internal {

// The largest |v_k|; NaN when v holds one.
template <typename T, int kMaxQ>
T LargestEntry(const TreeVec<T, kMaxQ>& v) {
  using std::abs;
  T largest = T(0);
  for (int k = 0; k < v.size(); ++k) {
    if (!(abs(v[k]) <= largest)) largest = abs(v[k]);
  }
  return largest;
}

// Newton on residual(kin) = 0 from *q: the kinematics at q, and while the
// residual is above its tolerance, q -= step(kin, residual). It stops at
// the kinematics after a step below the step tolerance (quadratic
// convergence leaves an error of its square) or at a residual below its
// own, so that on true *kin holds the kinematics at the solution *q for the
// caller to reuse. False when Newton meets a non-finite value or does not
// converge.
template <int kMaxQ, typename T, class Residual, class Step>
bool Newton(const KinematicTree<T>& tree, const ClosedTreeNewtonOptions& opt, TreeVec<T, kMaxQ>* q,
            TreeKinematics<T, kMaxQ>* kin, Residual&& residual, Step&& step) {
  bool converged = false;
  for (int it = 0;; ++it) {
    CalcTreeKinematics(tree, *q, kin);
    const TreeVec<T, kMaxQ> r = residual(*kin);
    const T largest = LargestEntry(r);
    if (!(largest == largest)) return false;
    if (converged || largest < T(opt.residual_tolerance)) return true;
    if (it == opt.max_iterations) return false;
    const TreeVec<T, kMaxQ> dq = step(*kin, r);
    const T size = LargestEntry(dq);
    if (!(size == size)) return false;
    *q -= dq;
    converged = size < T(opt.tolerance);
  }
}

}  // namespace internal

// Forward kinematics: the passive coordinates that close the loops with the
// actuated ones at theta, by Newton from *q (its actuated entries are set
// to theta). False, *q then unspecified, when Newton does not converge or
// meets a non-finite value. On true, *kin (if given) holds the kinematics
// at the solution.
template <int kMaxQ, typename T, typename DerivedTheta>
bool SolveClosure(const ClosedTree<T>& ct, const Eigen::MatrixBase<DerivedTheta>& theta, TreeVec<T, kMaxQ>* q,
                  const ClosedTreeNewtonOptions& opt = {}, TreeKinematics<T, kMaxQ>* kin = nullptr) {
  for (int j = 0; j < ct.num_active(); ++j) (*q)[ct.actuated[j]] = theta[j];
  TreeKinematics<T, kMaxQ> local;
  return internal::Newton(
      ct.tree, opt, q, kin ? kin : &local, [&](const auto& k) { return CalcClosureResidual(ct, k); },
      [&](const auto& k, const TreeVec<T, kMaxQ>& r) {
        const TreeVec<T, kMaxQ> step = SmallLu<T, kMaxQ>(Columns(CalcClosureJacobian(ct, k), ct.passive)).Solve(r);
        TreeVec<T, kMaxQ> dq = TreeVec<T, kMaxQ>::Zero(ct.num_q());
        for (size_t i = 0; i < ct.passive.size(); ++i) dq[ct.passive[i]] = step[i];
        return dq;
      });
}

// The residual of inverse kinematics at q for the task pose X: the closure
// rows, then X(q) - X (angles wrapped into (-pi, pi]).
template <int kMaxQ, typename T, typename DerivedX>
TreeVec<T, kMaxQ> CalcTaskResidual(const ClosedTree<T>& ct, const TreeKinematics<T, kMaxQ>& kin,
                                   const Eigen::MatrixBase<DerivedX>& X) {
  const TreeVec<T, kMaxQ> phi = CalcClosureResidual(ct, kin);
  const TreeVec<T, kMaxQ> x = CalcTaskPose(ct, kin);
  TreeVec<T, kMaxQ> r(phi.size() + x.size());
  r << phi, x;
  for (int k = 0; k < x.size(); ++k) {
    const T d = x[k] - T(X[k]);
    r[phi.size() + k] = IsAngle(ct.coordinates[k]) ? WrapAngle(d) : d;
  }
  return r;
}

// Inverse kinematics: every coordinate q at the task pose X, by Newton on
// the closures and X(q) = X from *q (the branch Newton stays on). False when
// it does not converge or meets a singular or non-finite step. On true,
// *kin (if given) holds the kinematics at the solution.
template <int kMaxQ, typename T, typename DerivedX>
bool SolveTask(const ClosedTree<T>& ct, const Eigen::MatrixBase<DerivedX>& X, TreeVec<T, kMaxQ>* q,
               const ClosedTreeNewtonOptions& opt = {}, TreeKinematics<T, kMaxQ>* kin = nullptr) {
  TreeKinematics<T, kMaxQ> local;
  return internal::Newton(
      ct.tree, opt, q, kin ? kin : &local, [&](const auto& k) { return CalcTaskResidual(ct, k, X); },
      [&](const auto& k, const TreeVec<T, kMaxQ>& r) {
        return TreeVec<T, kMaxQ>(SmallLu<T, kMaxQ>(CalcInverseKinematicsJacobian(ct, k)).Solve(r));
      });
}

}  // namespace fassmc
