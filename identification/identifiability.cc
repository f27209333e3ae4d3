// Which parameters a log determines: the rank and condition of the scaled
// torque Jacobian, the greedy choice of the identified (base) parameters in a
// priority order, the choice redone when a base parameter would have to leave
// its bounds, and the combinations the dependent parameters reach the
// torques through.
#include <Eigen/SVD>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "identification/internal.h"

namespace fassmc::identification {

// A hand-written mechanism's parameters: inertias first, then the platform's
// mass, friction, CoM distances, link masses. A URDF robot's: every body's
// inertia about its frame's origin, friction, first moments, masses.
std::vector<std::string> DefaultPriority(const std::vector<std::string>& names) {
  if (names == DynamicParamNames()) return {"I1", "I2", "I_p", "m_p", "b_v", "f_c", "r2", "m2", "r1", "m1"};
  std::vector<std::string> order;
  // By the kinds of LinkParamKind: izz, iyy, ixx, ixy, ixz, iyz; then mx, my, mz, m.
  auto of_kinds = [&](std::initializer_list<int> kinds) {
    for (int kind : kinds) {
      for (const std::string& n : names) {
        if (internal::LinkParamKind(n) == kind) order.push_back(n);
      }
    }
  };
  of_kinds({9, 7, 4, 5, 6, 8});
  for (const char* friction : {"b_v", "f_c"}) order.push_back(friction);
  of_kinds({1, 2, 3, 0});
  return order;
}

namespace {

bool Contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

// The columns of the free parameters, scaled to unit norm (a zero column,
// or one of rounding only, internal::RoundingColumns, is zero).
Eigen::MatrixXd ScaledColumns(const Eigen::MatrixXd& jacobian, const std::vector<std::string>& free,
                              const std::vector<std::string>& names) {
  const std::vector<bool> rounding = internal::RoundingColumns(jacobian, names);
  const int m = static_cast<int>(free.size());
  Eigen::MatrixXd A(jacobian.rows(), m);
  for (int c = 0; c < m; ++c) {
    const int k = internal::ParamIndex(names, free[c]);
    const Eigen::VectorXd col = jacobian.col(k);
    const double norm = col.norm();
    A.col(c) = norm > 0 && !rounding[k] ? Eigen::VectorXd(col / norm) : Eigen::VectorXd(Eigen::VectorXd::Zero(col.size()));
  }
  return A;
}

// The singular values of A, descending, by an SVD of A itself (Eigen's
// Jacobi SVD): their error is about 1e-16 sigma_max, so ratios
// sigma / sigma_max down to about 1e-14 are resolved. The eigenvalues of
// the Gram matrix A^T A carry an error of about 1e-16 sigma_max^2, so their
// square roots lose every singular value below about 1e-8 sigma_max.
Eigen::VectorXd SingularValues(const Eigen::MatrixXd& A) {
  if (A.size() == 0) return Eigen::VectorXd(0);
  return Eigen::JacobiSVD<Eigen::MatrixXd>(A).singularValues();
}

// Greedy selection in priority order: a column joins the base if its
// distance from the span of those already chosen exceeds the tolerance.
// Returns the chosen columns of A, in the order chosen.
std::vector<int> SelectBase(const Eigen::MatrixXd& A, const std::vector<std::string>& priority, double tol,
                            const std::vector<std::string>& names, Identifiability* id) {
  const std::vector<std::string> order = priority.empty() ? DefaultPriority(names) : priority;
  std::vector<std::string> ranked;
  for (const std::string& n : order) {
    if (Contains(id->free, n)) ranked.push_back(n);
  }
  for (const std::string& n : id->free) {  // free parameters the order leaves out come last
    if (!Contains(ranked, n)) ranked.push_back(n);
  }
  std::vector<Eigen::VectorXd> basis;  // orthonormal
  std::vector<int> chosen;
  for (const std::string& n : ranked) {
    const int c = static_cast<int>(std::find(id->free.begin(), id->free.end(), n) - id->free.begin());
    Eigen::VectorXd v = A.col(c);
    if (v.norm() == 0) {
      id->dependent.push_back(n);
      continue;
    }
    for (int pass = 0; pass < 2; ++pass) {
      for (const auto& b : basis) v -= b.dot(v) * b;
    }
    const double dist = v.norm();
    if (dist > tol) {
      basis.push_back(v / dist);
      chosen.push_back(c);
      id->base.push_back(n);
    } else {
      id->dependent.push_back(n);
    }
  }
  return chosen;
}

}  // namespace

Identifiability AnalyzeIdentifiability(const Eigen::MatrixXd& jacobian, const std::vector<std::string>& free,
                                       const std::vector<std::string>& priority, double rank_tolerance,
                                       const std::vector<std::string>& names) {
  Identifiability id;
  for (const std::string& n : names) {
    if (Contains(free, n)) id.free.push_back(n);
  }
  const Eigen::MatrixXd A = ScaledColumns(jacobian, id.free, names);
  // Rank: the singular values above rank_tolerance times the largest.
  const Eigen::VectorXd sv = SingularValues(A);
  const double smax = sv.size() ? sv[0] : 0.0;
  for (int i = 0; i < sv.size(); ++i) {
    id.singular_values.push_back(smax > 0 ? sv[i] / smax : 0.0);
    if (smax > 0 && sv[i] > rank_tolerance * smax) ++id.rank;
  }
  const std::vector<int> chosen = SelectBase(A, priority, rank_tolerance, names, &id);
  // The condition of the chosen columns, sigma_max / sigma_min.
  if (!chosen.empty()) {
    Eigen::MatrixXd B(A.rows(), chosen.size());
    for (size_t k = 0; k < chosen.size(); ++k) B.col(k) = A.col(chosen[k]);
    const Eigen::VectorXd s = SingularValues(B);
    id.condition = s[s.size() - 1] > 0 ? s[0] / s[s.size() - 1] : std::numeric_limits<double>::infinity();
  }
  return id;
}

namespace internal {

std::vector<bool> RoundingColumns(const Eigen::MatrixXd& jacobian, const std::vector<std::string>& names) {
  constexpr double kRoundingShare = 1e-10;
  // The unit of a link's parameter: 0 the mass, 1 a first moment, 2 an inertia; -1 none.
  const auto unit = [](const std::string& name) {
    const int kind = LinkParamKind(name);
    return kind < 0 ? -1 : kind == 0 ? 0 : kind <= 3 ? 1 : 2;
  };
  std::array<double, 3> largest{};
  std::vector<double> norms(names.size());
  for (size_t k = 0; k < names.size(); ++k) {
    norms[k] = jacobian.col(k).norm();
    const int u = unit(names[k]);
    if (u >= 0) largest[u] = std::max(largest[u], norms[k]);
  }
  std::vector<bool> rounding(names.size(), false);
  for (size_t k = 0; k < names.size(); ++k) {
    const int u = unit(names[k]);
    rounding[k] = u >= 0 && norms[k] > 0 && norms[k] <= kRoundingShare * largest[u];
  }
  return rounding;
}

std::vector<std::string> FreeParameters(const IdentifyOptions& opt, const std::vector<std::string>& names) {
  std::vector<std::string> free;
  for (const std::string& name : names) {
    if (opt.free.empty() || Contains(opt.free, name)) free.push_back(name);
  }
  if (free.empty()) throw FieldError("free", "expected at least one parameter to identify");
  return free;
}

// An identified parameter that would have to leave its bounds to carry its
// whole combination with the others held at their priors (an inertia that
// would have to be negative, say) goes to the end of the priority order and
// is held at its prior; the next independent parameter carries the
// combination instead.
bool Reselect(const Eigen::MatrixXd& dtau, const IdentifyOptions& opt, const std::vector<std::string>& blocked,
              Selection* sel, SolveSetup* setup, std::vector<std::string>* warnings) {
  std::vector<std::string> order;
  for (const std::string& n : opt.priority.empty() ? DefaultPriority(setup->names) : opt.priority) {
    if (!Contains(blocked, n) && !Contains(sel->demoted, n)) order.push_back(n);
  }
  for (const std::string& n : sel->demoted) order.push_back(n);
  for (const std::string& n : blocked) order.push_back(n);
  const Identifiability again = AnalyzeIdentifiability(dtau, sel->free, order, opt.rank_tolerance, setup->names);
  if (again.base == sel->analysis.base) return false;
  // Adopt the new base: vary it, keep only its priors.
  for (const std::string& n : blocked) sel->demoted.push_back(n);
  std::string list;
  for (const auto& n : blocked) list += (list.empty() ? "" : ", ") + n;
  warnings->push_back(list + " would leave " + (blocked.size() > 1 ? "their bounds" : "its bounds") + " to carry " +
                      (blocked.size() > 1 ? "their combinations" : "its combination") +
                      " with the others at their priors; held at the prior, other parameters carry it");
  sel->analysis = again;
  setup->vary.clear();
  for (const std::string& n : again.base) setup->vary.push_back(ParamIndex(setup->names, n));
  std::vector<std::pair<int, double>> priors;
  for (const auto& pr : setup->priors) {
    if (std::find(setup->vary.begin(), setup->vary.end(), pr.first) != setup->vary.end()) priors.push_back(pr);
  }
  setup->priors = priors;
  return true;
}

// The torques are linear in most parameters, so one Gauss-Newton step from
// the initial guess tells which base parameters would leave their bounds.
void ReselectByStep(const Eigen::MatrixXd& J0, const Eigen::VectorXd& r0, const IdentifyOptions& opt, Selection* sel,
                    SolveSetup* setup, std::vector<std::string>* warnings) {
  const std::vector<std::string>& names = setup->names;
  for (int round = 0; round < 3 && !sel->analysis.dependent.empty() && !setup->vary.empty(); ++round) {
    Eigen::MatrixXd JB(J0.rows(), setup->vary.size());
    for (size_t c = 0; c < setup->vary.size(); ++c) JB.col(c) = J0.col(setup->vary[c]);
    const Eigen::VectorXd step = -JB.colPivHouseholderQr().solve(r0);
    std::vector<std::string> blocked;
    for (size_t c = 0; c < setup->vary.size(); ++c) {
      const int k = setup->vary[c];
      const double v = setup->initial[k] + step[c];
      if (v < setup->lower[k] || v > setup->upper[k]) blocked.push_back(names[k]);
    }
    if (blocked.empty() || !Reselect(-J0, opt, blocked, sel, setup, warnings)) break;
  }
}

std::vector<std::string> VariedAtBounds(const SolveSetup& setup, const ParamVector& p) {
  std::vector<std::string> at;
  for (int k : setup.vary) {
    if (AtBound(setup, p, k)) at.push_back(setup.names[k]);
  }
  return at;
}

std::vector<Combination> CalcCombinations(const Eigen::MatrixXd& dtau, const std::vector<int>& base,
                                          const std::vector<int>& dependent, const std::vector<bool>& rounding) {
  Eigen::MatrixXd JB(dtau.rows(), base.size());
  for (size_t c = 0; c < base.size(); ++c) JB.col(c) = dtau.col(base[c]);
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(JB);
  std::vector<Combination> out;
  for (int d : dependent) {
    Combination comb;
    comb.dependent = d;
    if (rounding[d] || dtau.col(d).norm() == 0.0) {
      comb.reaches = false;
      out.push_back(comb);
      continue;
    }
    const Eigen::VectorXd c = qr.solve(dtau.col(d));
    for (size_t b = 0; b < base.size(); ++b) {
      const double scale = dtau.col(d).norm() / std::max(dtau.col(base[b]).norm(), 1e-300);
      if (std::abs(c[b]) > 1e-6 * scale) comb.terms.push_back({static_cast<int>(b), c[b]});
    }
    out.push_back(comb);
  }
  return out;
}

}  // namespace internal
}  // namespace fassmc::identification
