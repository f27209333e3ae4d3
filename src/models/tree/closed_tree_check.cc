#include "models/tree/closed_tree_check.h"

#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <limits>
#include <string>

namespace fassmc {
namespace {

// Capacity for the checks: a robot fassmc computes with has fewer coordinates.
constexpr int kCheckQ = 64;
using CheckKinematics = TreeKinematics<double, kCheckQ>;

// Every closure row, for assembly before the independent ones are known.
std::vector<int> AllRows(const ClosedTree<double>& ct) {
  std::vector<int> rows;
  for (size_t k = 0; k < 3 * ct.closures.size(); ++k) rows.push_back(static_cast<int>(k));
  return rows;
}

// Newton in least squares from q on the closures and, with `home`, on
// X(q) - home; the largest residual left.
double Close(const ClosedTree<double>& ct, const Eigen::VectorXd* home, TreeVec<double, kCheckQ>* q) {
  CheckKinematics kin;
  auto residual = [&]() -> Eigen::VectorXd {
    if (home) return CalcTaskResidual(ct, kin, *home);
    return CalcClosureResidual(ct, kin);
  };
  for (int it = 0; it < 50; ++it) {
    CalcTreeKinematics(ct.tree, *q, &kin);
    Eigen::MatrixXd J(ct.rows.size() + (home ? ct.coordinates.size() : 0), ct.num_q());
    if (home) {
      J << CalcClosureJacobian(ct, kin), CalcTaskJacobian(ct, kin);
    } else {
      J = CalcClosureJacobian(ct, kin);
    }
    const Eigen::VectorXd step = J.colPivHouseholderQr().solve(residual());
    *q -= step;
    if (!step.allFinite()) return std::numeric_limits<double>::infinity();
    if (step.lpNorm<Eigen::Infinity>() < 1e-13) break;
  }
  CalcTreeKinematics(ct.tree, *q, &kin);
  return residual().size() ? residual().lpNorm<Eigen::Infinity>() : 0.0;
}

// The independent rows of the closure's Jacobian, by QR with pivoting of
// its transpose: rank decided relative to its largest entry.
std::vector<int> IndependentRows(const Eigen::MatrixXd& Phi_q) {
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(Phi_q.transpose());
  qr.setThreshold(1e-9);
  std::vector<int> rows;
  for (int k = 0; k < qr.rank(); ++k) rows.push_back(static_cast<int>(qr.colsPermutation().indices()[k]));
  std::sort(rows.begin(), rows.end());
  return rows;
}

// The smallest singular value over the largest: 0 for a singular matrix.
double Conditioning(const Eigen::MatrixXd& m) {
  if (m.size() == 0) return 1.0;
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(m);
  const Eigen::VectorXd s = svd.singularValues();
  return s[0] > 0 ? s[s.size() - 1] / s[0] : 0.0;
}

void CheckMobility(const ClosedTree<double>& ct, int rank) {
  const int mobility = ct.num_q() - rank;
  const std::string counts = "the mechanism's mobility is " + std::to_string(mobility) + " (" +
                             std::to_string(ct.num_q()) + " joint coordinates, closures of rank " + std::to_string(rank) + ")";
  if (mobility != ct.num_active()) {
    throw FieldError("actuated", counts + ", but " + std::to_string(ct.num_active()) + " joints are actuated");
  }
  if (mobility != static_cast<int>(ct.coordinates.size())) {
    throw FieldError("task", counts + ", but the task has " + std::to_string(ct.coordinates.size()) + " coordinates");
  }
}

}  // namespace

Eigen::VectorXd AssembleClosedTree(ClosedTree<double>* ct, const Eigen::VectorXd& home, const Eigen::VectorXd& q0) {
  if (ct->num_q() > kCheckQ) throw FieldError("urdf", "more than " + std::to_string(kCheckQ) + " joint coordinates");
  // The loops closed near the start, where the closures' rank gives the
  // mobility; then the robot at its home pose.
  ct->rows = AllRows(*ct);
  TreeVec<double, kCheckQ> q = q0;
  const double open = Close(*ct, nullptr, &q);
  if (!(open < 1e-9)) {
    throw FieldError("closures", "the loops cannot be closed from the starting joints (Newton leaves " +
                                     std::to_string(open) + " m)");
  }
  CheckKinematics kin;
  CalcTreeKinematics(ct->tree, q, &kin);
  ct->rows = IndependentRows(CalcClosureJacobian(*ct, kin));
  CheckMobility(*ct, static_cast<int>(ct->rows.size()));
  const double left = Close(*ct, &home, &q);
  if (!(left < 1e-9)) {
    throw FieldError("home", "the loops cannot be closed at the home pose (Newton from the starting joints leaves " +
                                 std::to_string(left) + " m or rad)");
  }
  CalcTreeKinematics(ct->tree, q, &kin);
  const Eigen::MatrixXd Phi_q = CalcClosureJacobian(*ct, kin);
  if (Conditioning(Columns(TreeMat<double, kCheckQ>(Phi_q), ct->passive)) < 1e-9) {
    throw FieldError("actuated", "the actuated joints do not determine the passive ones at the home pose");
  }
  const Eigen::MatrixXd J = CalcInverseKinematicsJacobian(*ct, kin);
  if (Conditioning(J) < 1e-9) throw FieldError("task", "the task coordinates do not determine the pose at home");
  ct->working_mode = WorkingModeOf(*ct, kin);
  return q;
}

}  // namespace fassmc
