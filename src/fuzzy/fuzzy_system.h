// The fuzzy logic system of the paper (eq. 7-11, docs/controllers.md#corrections-to-the-paper): singleton
// fuzzifier, product inference, centre-average defuzzifier, with adaptive
// output weights W (M rules x m outputs):
//   y = W^T Phi(x),  Phi_k(x) = prod_i mu_ik(x_i) / sum_l prod_i mu_il(x_i).
// Rules lie on a grid over the inputs (M = prod_i m_i, e.g. 5 memberships on
// each of 3 inputs: 125 rules), or, in the per-joint structure, joint j has a
// small system of its own on input j alone.
//
// Evaluation never builds a rule's product from scratch: on a grid the
// denominator factorizes, sum_l prod_i mu_il = prod_i sum_j mu_ij, so
// Phi_k = prod_i nu_{i,k_i} with the normalized 1-D memberships
// nu_ij = mu_ij / sum_j mu_ij, computed once per input; the products are then
// built input by input (M + M / m_n + ... multiplications).
//
// Memberships: Gaussian exp(-((x - c) / sigma)^2 / 2) (default), or
// triangular max(0, 1 - |x - c| / sigma) with shoulders (the outermost sets
// stay at 1 beyond their centres, so every x belongs somewhere). Triangles have
// kinks, where derivatives are one-sided. Gaussians are normalized in a
// shifted form, exp(a_j - max_j a_j), so that no input underflows them all.
#pragma once

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/eigen_types.h"
#include "common/fields.h"

namespace fassmc {

enum class MembershipType { kGaussian, kTriangular };
enum class FuzzyStructure { kGrid, kPerJoint };
enum class FuzzyInputs { kSlidingVariables };  // the inputs are s* (eq. 21)

template <>
struct EnumTable<MembershipType> {
  static constexpr const char* kNoun = "membership";
  static constexpr std::array<std::pair<MembershipType, const char*>, 2> kEntries{
      {{MembershipType::kGaussian, "gaussian"}, {MembershipType::kTriangular, "triangular"}}};
};
template <>
struct EnumTable<FuzzyStructure> {
  static constexpr const char* kNoun = "structure";
  static constexpr std::array<std::pair<FuzzyStructure, const char*>, 2> kEntries{
      {{FuzzyStructure::kGrid, "grid"}, {FuzzyStructure::kPerJoint, "per_joint"}}};
};
template <>
struct EnumTable<FuzzyInputs> {
  static constexpr const char* kNoun = "input";
  static constexpr std::array<std::pair<FuzzyInputs, const char*>, 1> kEntries{{{FuzzyInputs::kSlidingVariables, "s_star"}}};
};

// Settings; centres and widths are the tunable parameters.
struct FuzzyOptions {
  MembershipType membership = MembershipType::kGaussian;
  FuzzyStructure structure = FuzzyStructure::kGrid;
  FuzzyInputs inputs = FuzzyInputs::kSlidingVariables;
  int count = 5;                            // memberships per input
  double range = 0.5;                       // default centres evenly on [-range, range]
  std::vector<std::vector<double>> centers; // per input, `count` increasing values; empty: from range
  std::vector<std::vector<double>> widths;  // per input; empty: the centre spacing (see Resolve)
  // W(0): one row per rule (NumRules), one weight per output; empty: zero
  // (the paper's W(0) = 0).
  std::vector<std::vector<double>> initial_weights;
  // A .fis or .fll file the memberships and W(0) come from; the commands read
  // it (relative to the scenario's folder) and fill the fields above, so the
  // core never sees a path it has to open.
  std::string import;

  // Fills default centres and widths for `num_inputs` inputs and checks
  // them; throws FieldError ("widths[1][2]", "expected a positive width, got 0").
  // A default width is the spacing to the nearer neighbouring centre for a
  // Gaussian, to the farther one for a triangle (so that default triangles
  // always overlap; where given widths leave a gap, w_j + w_j+1 <= c_j+1 -
  // c_j, no set holds the input and the basis there is 0 / 0).
  void Resolve(int num_inputs);
  // Rules of one output's system: count^num_inputs on a grid, count per joint.
  int NumRules(int num_inputs) const;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(membership, "membership shape: gaussian or triangular (with shoulders)"));
    a->Visit(FASSMC_FIELD(structure, "grid (rules over all inputs) or per_joint (one small system per joint)"));
    a->Visit(FASSMC_FIELD(inputs, "what the fuzzy system reads: the sliding variables s*"));
    a->Visit(FASSMC_FIELD(count, "memberships per input").Within(2, 15, false, false, "2 to 15 memberships per input"));
    a->Visit(FASSMC_FIELD(range, "default centres lie evenly on [-range, range]").Positive("number"));
    a->Visit(FASSMC_FIELD(centers, "per input, `count` increasing centres; default: from range"));
    a->Visit(FASSMC_FIELD(widths, "per input, `count` widths; default: the centre spacing").Positive("width"));
    a->Visit(FASSMC_FIELD(initial_weights, "W(0): one row per rule, one weight per joint; default: zero"));
    a->Visit(FASSMC_FIELD(import, "a .fis or .fll file (relative to this file) giving the memberships and W(0)"));
  }
};

// A fixed fuzzy system: FASSMC's memberships with the weights W it had at
// time t of a run (W adapts online, so a fixed system is a snapshot of one).
// What fuzzy_final.json holds, and what the .fis and .fll files carry.
struct FuzzySnapshot {
  std::string controller = "fassmc";   // the run's controller
  double t = 0.0;                      // the sample time [s]
  int inputs = 3;                      // n: inputs s1..sn, outputs u1..un
  FuzzyOptions fuzzy;                  // memberships (centres and widths given)
  std::vector<std::vector<double>> W;  // fuzzy.NumRules(inputs) rows of n weights

  // Resolves the memberships for `inputs` and checks W's shape; FieldError.
  void Resolve();
  int num_rules() const { return fuzzy.NumRules(inputs); }

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(controller, "the controller of the run"));
    a->Visit(FASSMC_FIELD(t, "the time of the sample whose weights these are [s]").NonNegative("time [s]"));
    a->Visit(FASSMC_FIELD(inputs, "inputs s1..sn, and as many outputs u1..un").Within(1, 12, false, false, "1 to 12 inputs"));
    a->Visit(MakeField("membership", &fuzzy.membership, "membership shape: gaussian or triangular (with shoulders)"));
    a->Visit(MakeField("structure", &fuzzy.structure, "grid (rules over all inputs) or per_joint (one system per output)"));
    a->Visit(MakeField("count", &fuzzy.count, "memberships per input").Within(2, 15, false, false, "2 to 15 memberships per input"));
    a->Visit(MakeField("centers", &fuzzy.centers, "per input, `count` increasing centres").Required());
    a->Visit(MakeField("widths", &fuzzy.widths, "per input, `count` widths").Required().Positive("width"));
    a->Visit(FASSMC_FIELD(W, "the weights: one row per rule (rule k has membership k_i = (k / count^(n-1-i)) mod count "
                             "of input i on a grid, membership k of input i per joint), one weight per output").Required());
  }
};

inline const char* MembershipName(MembershipType t) { return EnumName(t); }
inline const char* FuzzyStructureName(FuzzyStructure s) { return EnumName(s); }

// The fuzzy system's two operations on its weights, both linear in W
// (num_rules rows, one column per output; output i's basis phi_i is
// basis + i * stride, see FuzzySystem::CalcBases):
//   y_i = W_i^T phi_i (eq. 11),   W_i -= step s_i phi_i (eq. 28, one Euler step).
// Called unqualified, so a scalar with derivatives may overload them (found
// by argument-dependent lookup) and differentiate them by hand, as tuning's
// reverse mode does: their structure makes that far cheaper than recording
// each product.
template <typename T, int N>
void FuzzyWeightedOutputs(const T* basis, int stride, const Eigen::Matrix<T, Eigen::Dynamic, N>& W, T* y) {
  const Eigen::Index rules = W.rows();
  for (Eigen::Index i = 0; i < W.cols(); ++i) {
    const Eigen::Map<const Eigen::Matrix<T, Eigen::Dynamic, 1>> phi(basis + i * stride, rules);
    y[i] = W.col(i).dot(phi);
  }
}
template <typename T, int N>
void FuzzyAdaptWeights(const T* basis, int stride, const T* s, const T& step,
                       Eigen::Matrix<T, Eigen::Dynamic, N>* W) {
  const Eigen::Index rules = W->rows();
  for (Eigen::Index i = 0; i < W->cols(); ++i) {
    const Eigen::Map<const Eigen::Matrix<T, Eigen::Dynamic, 1>> phi(basis + i * stride, rules);
    W->col(i) -= (step * s[i]) * phi;
  }
}

template <typename T>
class FuzzySystem {
 public:
  using VecT = Eigen::Matrix<T, Eigen::Dynamic, 1>;

  FuzzySystem() = default;
  // `opt` must have been resolved for `num_inputs`.
  FuzzySystem(const FuzzyOptions& opt, int num_inputs) : opt_(opt), n_(num_inputs) {
    m_ = opt.count;
    centers_.resize(n_ * m_);
    widths_.resize(n_ * m_);
    for (int i = 0; i < n_; ++i) {
      for (int j = 0; j < m_; ++j) {
        centers_[i * m_ + j] = T(opt.centers[i][j]);
        widths_[i * m_ + j] = T(opt.widths[i][j]);
      }
    }
    num_rules_ = opt.NumRules(n_);
    nu_.resize(n_ * m_);
  }

  int num_inputs() const { return n_; }
  int count() const { return m_; }
  // Rules of one system: M on a grid, `count` per joint.
  int num_rules() const { return num_rules_; }
  FuzzyStructure structure() const { return opt_.structure; }
  const FuzzyOptions& options() const { return opt_; }

  // Tunable parameters, input-major: centre j of input i at [i * count + j].
  std::vector<T>& centers() { return centers_; }
  std::vector<T>& widths() { return widths_; }
  const std::vector<T>& centers() const { return centers_; }
  const std::vector<T>& widths() const { return widths_; }

  // Membership of x in set j of input i (unnormalized).
  T Membership(int i, int j, const T& x) const {
    using std::abs;
    using std::exp;
    const T c = centers_[i * m_ + j], w = widths_[i * m_ + j];
    if (opt_.membership == MembershipType::kGaussian) {
      const T z = (x - c) / w;
      return exp(T(-0.5) * z * z);
    }
    if (j == 0 && x <= c) return T(1);
    if (j == m_ - 1 && x >= c) return T(1);
    const T v = T(1) - abs(x - c) / w;
    return v > T(0) ? v : T(0);
  }

  // The normalized 1-D memberships nu_ij of every input (internal buffer).
  void CalcNormalizedMemberships(const T* x) const {
    using std::exp;
    for (int i = 0; i < n_; ++i) {
      T* nu = &nu_[i * m_];
      if (opt_.membership == MembershipType::kGaussian) {
        // exp(a_j) / sum exp(a_l) computed as exp(a_j - max a): no underflow.
        T amax = T(0);
        for (int j = 0; j < m_; ++j) {
          const T z = (x[i] - centers_[i * m_ + j]) / widths_[i * m_ + j];
          nu[j] = T(-0.5) * z * z;
          if (j == 0 || nu[j] > amax) amax = nu[j];
        }
        T sum = T(0);
        for (int j = 0; j < m_; ++j) {
          nu[j] = exp(nu[j] - amax);
          sum += nu[j];
        }
        for (int j = 0; j < m_; ++j) nu[j] /= sum;
      } else {
        T sum = T(0);
        for (int j = 0; j < m_; ++j) {
          nu[j] = Membership(i, j, x[i]);
          sum += nu[j];
        }
        for (int j = 0; j < m_; ++j) nu[j] /= sum;
      }
    }
  }

  // Grid structure: the basis Phi (M values, positive, summing to one) at x
  // (n inputs). Rule k has membership index k_i = (k / m^(n-1-i)) mod m.
  void CalcBasis(const T* x, T* phi) const {
    CalcNormalizedMemberships(x);
    // Products built input by input: after input i, phi holds m^(i+1) values.
    int size = 1;
    phi[0] = T(1);
    for (int i = 0; i < n_; ++i) {
      const T* nu = &nu_[i * m_];
      for (int k = size - 1; k >= 0; --k) {
        const T base = phi[k];
        for (int j = m_ - 1; j >= 0; --j) phi[k * m_ + j] = base * nu[j];
      }
      size *= m_;
    }
  }

  // Per-joint structure: the basis of joint i's own system (count values),
  // from the memberships of the last CalcNormalizedMemberships.
  const T* PerJointBasis(int i) const { return &nu_[i * m_]; }

  // The outputs y = W^T Phi(x) (eq. 11), one per column of W (num_rules()
  // rows, num_inputs() columns): on a grid every output shares the basis,
  // which `phi` (num_rules() values) holds after the call; per joint,
  // output i is input i's own system, whose basis is PerJointBasis(i).
  template <int N>
  void CalcOutputs(const T* x, const Eigen::Matrix<T, Eigen::Dynamic, N>& W, T* phi, T* y) const {
    int stride = 0;
    const T* basis = CalcBases(x, phi, &stride);
    FuzzyWeightedOutputs(basis, stride, W, y);
  }

  // The bases of every output at x: output i's is basis + i * stride (the
  // returned pointer and *stride), on a grid `phi` itself (num_rules()
  // values, filled here) for every output (stride 0), per joint each
  // joint's own (stride count()).
  const T* CalcBases(const T* x, T* phi, int* stride) const {
    if (opt_.structure == FuzzyStructure::kGrid) {
      CalcBasis(x, phi);
      *stride = 0;
      return phi;
    }
    CalcNormalizedMemberships(x);
    *stride = m_;
    return nu_.data();
  }

  // The same grid basis rule by rule, straight from eq. 10, for checks.
  void CalcBasisNaive(const T* x, T* phi) const {
    T den = T(0);
    for (int k = 0; k < num_rules_; ++k) {
      T prod = T(1);
      int rest = k;
      for (int i = n_ - 1; i >= 0; --i) {
        prod *= Membership(i, rest % m_, x[i]);
        rest /= m_;
      }
      phi[k] = prod;
      den += prod;
    }
    for (int k = 0; k < num_rules_; ++k) phi[k] /= den;
  }

 private:
  FuzzyOptions opt_;
  int n_ = 0, m_ = 0, num_rules_ = 0;
  std::vector<T> centers_, widths_;
  mutable std::vector<T> nu_;
};

}  // namespace fassmc
