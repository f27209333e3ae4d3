// The paper's controllers (section 3, with the corrections of
// docs/controllers.md#corrections-to-the-paper), for n
// active joints, each on the controller's own model M_a, C_a, G_a:
//
//   e_i = theta_i - theta_d_i                                          (eq. 12)
//   eps_i = c_i e_i - c_{i+1} e_{i+1},  c_{n+1} = c_1                  (eq. 16)
//   xi_i = c_i e_i + mu int_0^t (eps_i - eps_{i-1}) dt,  eps_0 = eps_n
//          (corrected: the paper's eq. 17 prints c_1 e_1 for every i)
//   s*_i = s_i / c_i = theta_i' - theta_r_i',  s_i = xi_i' + lambda_i xi_i
//          (corrected: the paper's "xi + Gamma xi'" is not this velocity-level quantity)
//   theta_r_i' = theta_d_i' - (mu (eps_i - eps_{i-1}) + lambda_i xi_i) / c_i,
//   theta_r''  its time derivative, from the measured velocities.
//
//   smc       tau = M theta_r'' + C theta_r' + G + F - Lambda s* - K sign(s*)   (mu = 0, c_i = 1)
//   smc_bl    the same with K sat(s* / phi) for K sign(s*)                      (boundary layer)
//   sync_smc  smc with the coupled s* above
//   fassmc    tau = M theta_r'' + C theta_r' + G + F - Lambda s* + W^T Phi(s*)   (eq. 21)
//             W' = -eta Phi(s*) s*^T - sigma W, W(0) = 0 (or given)             (eq. 28)
//
// F is the model's friction, zero for the nominal robot (so the formulas are
// the paper's); it is there so that an identified friction model is used.
// The integral of the synchronization errors and W are integrated at the
// control rate (explicit Euler over one sample), after the torque of the
// sample has been computed from their current values. sign() has no
// derivative; sat() has a kink at |s*| = phi (one-sided derivatives there).
#pragma once

#include <cmath>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "common/fields.h"
#include "fuzzy/fuzzy_system.h"
#include "models/active_joint_model.h"
#include "sim/controller.h"

namespace fassmc {

enum class SlidingModeKind { kSmc, kSmcBoundaryLayer, kSyncSmc, kFassmc };
template <>
struct EnumTable<SlidingModeKind> {
  static constexpr const char* kNoun = "sliding-mode controller";
  static constexpr std::array<std::pair<SlidingModeKind, const char*>, 4> kEntries{
      {{SlidingModeKind::kSmc, "smc"},
       {SlidingModeKind::kSmcBoundaryLayer, "smc_bl"},
       {SlidingModeKind::kSyncSmc, "sync_smc"},
       {SlidingModeKind::kFassmc, "fassmc"}}};
};
inline const char* SlidingModeKindName(SlidingModeKind k) { return EnumName(k); }

// How a tunable's default bounds and start follow from its resolved value
// (docs/tuning.md, "The tuning file"); every one but the centres is
// searched in log space.
enum class TunableRange {
  kGain,     // a per-joint gain v_i: [v_i / 20, 20 v_i]
  kRate,     // a scalar, from max(v, 1e-3): [v / 20, 20 v]
  kCentres,  // fuzzy centres: within 0.45 of the spacing to the nearer neighbour (they stay ordered); linear
  kWidths,   // fuzzy widths w: [w / 5, 5 w]
};

// A gain a tuning job may move, as SlidingModeOptions::VisitTunables marks
// it: its field's name, its range, whether a job moves it when its file
// lists no tunables, and where it lives. at(g) is, for a gain, the member of
// that name of SlidingModeOptions (double) or SlidingModeGains<T, N> (the
// controller's, in T); for the centres and widths, the member of
// FuzzyOptions or the accessor of FuzzySystem<T>.
template <TunableRange R, class At>
struct TunableMark {
  static constexpr TunableRange kRange = R;
  static constexpr bool kFuzzy = R == TunableRange::kCentres || R == TunableRange::kWidths;
  const char* name;
  bool by_default;
  At at;
};
template <TunableRange R, class At>
TunableMark<R, At> MarkTunable(const char* name, bool by_default, At at) {
  return {name, by_default, at};
}

#define FASSMC_TUNABLE_GAIN(member, range, by_default)                                          \
  ::fassmc::MarkTunable<::fassmc::TunableRange::range>(#member, by_default,                     \
                                                       [](auto& g) -> auto& { return g.member; })
#define FASSMC_TUNABLE_FUZZY(member, range, by_default)                                          \
  ::fassmc::MarkTunable<::fassmc::TunableRange::range>(#member, by_default, [](auto& f) -> auto& { \
    if constexpr (std::is_same_v<std::decay_t<decltype(f)>, ::fassmc::FuzzyOptions>) {            \
      return f.member;                                                                             \
    } else {                                                                                       \
      return f.member();                                                                           \
    }                                                                                              \
  })

// Gains in the names of docs/controllers.md; vectors have one entry per active joint.
struct SlidingModeOptions {
  SlidingModeKind kind = SlidingModeKind::kFassmc;
  std::vector<double> Lambda;          // a_i > 0 [N m s/rad]
  std::vector<double> Gamma;           // lambda_i > 0 [1/s]
  std::vector<double> K;               // k_i > 0 [N m] (smc, smc_bl, sync_smc)
  std::vector<double> boundary_layer;  // phi_i > 0 [rad/s] (smc_bl)
  double mu = 0.0;                     // coupling, >= 0 [1/s] (sync_smc, fassmc)
  std::vector<double> c;               // coupling coefficients c_i > 0 (sync_smc, fassmc)
  double eta = 0.0;                    // adaptation rate, >= 0 (fassmc)
  double leakage = 0.0;                // sigma-modification sigma >= 0 [1/s] (fassmc)
  double w_max = 0.0;                  // projection bound on |W|_F, 0: none (fassmc)
  FuzzyOptions fuzzy;                  // (fassmc)

  // Fills what the kind fixes (smc: mu = 0, c = 1) and the fuzzy defaults,
  // and checks every gain; throws FieldError naming the key.
  void Resolve(int num_joints);

  bool synchronized() const { return kind == SlidingModeKind::kSyncSmc || kind == SlidingModeKind::kFassmc; }

  // The gains of `kind` only (a key of another kind is unknown to it).
  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(Lambda, "a_i, the linear sliding gains [N m s/rad]").PerJoint().Required().Positive("gain [N m s/rad]"));
    a->Visit(FASSMC_FIELD(Gamma, "lambda_i, the sliding-surface slopes [1/s]").PerJoint().Required().Positive("gain [1/s]"));
    if (kind != SlidingModeKind::kFassmc) {
      a->Visit(FASSMC_FIELD(K, "k_i, the switching gains [N m]").PerJoint().Required().Positive("gain [N m]"));
    }
    if (kind == SlidingModeKind::kSmcBoundaryLayer) {
      a->Visit(FASSMC_FIELD(boundary_layer, "phi_i, the boundary-layer widths [rad/s]").PerJoint().Required()
                   .Positive("width [rad/s]"));
    }
    if (synchronized()) {
      a->Visit(FASSMC_FIELD(mu, "coupling of the synchronization errors [1/s]").NonNegative("coupling gain"));
      a->Visit(FASSMC_FIELD(c, "coupling coefficients c_i; default 1").PerJoint().Positive("coupling coefficient"));
    }
    if (kind == SlidingModeKind::kFassmc) {
      a->Visit(FASSMC_FIELD(eta, "adaptation rate of W (eq. 28)").NonNegative("adaptation rate"));
      a->Visit(FASSMC_FIELD(leakage, "sigma-modification of W [1/s]").NonNegative("rate [1/s]"));
      a->Visit(FASSMC_FIELD(w_max, "projection bound on |W|_F; 0: none").NonNegative("bound (0: none)"));
      a->Visit(FASSMC_FIELD(fuzzy, "the fuzzy system whose output weights W adapt"));
    }
  }

  // The tunable gains (docs/tuning.md, "The tuning file"), one line each,
  // in the order their tunables take: visit(mark) for each (TunableMark). A controller kind
  // tunes those whose field its Serialize above declares; adding a tunable
  // is one line here (and its member in SlidingModeGains, for a gain).
  template <class Visit>
  static void VisitTunables(Visit&& visit) {
    visit(FASSMC_TUNABLE_GAIN(Lambda, kGain, true));
    visit(FASSMC_TUNABLE_GAIN(Gamma, kGain, true));
    visit(FASSMC_TUNABLE_GAIN(K, kGain, true));
    visit(FASSMC_TUNABLE_GAIN(boundary_layer, kGain, true));
    visit(FASSMC_TUNABLE_GAIN(mu, kRate, true));
    // c_i scale xi and s*: a common factor changes nothing but the units, so
    // a job leaves them unless its file lists them.
    visit(FASSMC_TUNABLE_GAIN(c, kGain, false));
    visit(FASSMC_TUNABLE_GAIN(eta, kRate, true));
    visit(FASSMC_TUNABLE_FUZZY(centers, kCentres, true));
    // Widths follow the centres' spacing unless listed.
    visit(FASSMC_TUNABLE_FUZZY(widths, kWidths, false));
  }
};

// Copies every gain VisitTunables marks from the options into `gains` (a
// SlidingModeGains<T, N>); a per-joint gain the kind has not (empty) keeps
// its value in `gains`.
template <class Gains>
void CopyTunableGains(const SlidingModeOptions& opt, Gains* gains) {
  SlidingModeOptions::VisitTunables([&](const auto& mark) {
    using Mark = std::decay_t<decltype(mark)>;
    if constexpr (Mark::kRange == TunableRange::kRate) {
      mark.at(*gains) = typename Gains::Scalar(mark.at(opt));
    } else if constexpr (Mark::kRange == TunableRange::kGain) {
      const std::vector<double>& v = mark.at(opt);
      for (int i = 0; i < static_cast<int>(v.size()) && i < Gains::kN; ++i) mark.at(*gains)[i] = typename Gains::Scalar(v[i]);
    }
  });
}

// The gains as the scalar T (what tuning differentiates).
// The gains as the scalar T (what tuning differentiates); K and the
// boundary layer of a kind without them are 0 and 1 (never used).
template <typename T, int N>
struct SlidingModeGains {
  using Scalar = T;
  static constexpr int kN = N;
  Vec<T, N> Lambda, Gamma, c;
  Vec<T, N> K = Vec<T, N>::Constant(T(0.0));
  Vec<T, N> boundary_layer = Vec<T, N>::Constant(T(1.0));
  T mu, eta, leakage;
};

template <class Mech>
class SlidingModeController final : public Controller<Mech> {
 public:
  using T = typename Mech::Scalar;
  using Model = ActiveJointModel<Mech>;
  static constexpr int kN = Mech::kNumActive;
  using VecA = Vec<T, kN>;
  using Gains = SlidingModeGains<T, kN>;

  // `opt` must have been resolved for kN joints.
  SlidingModeController(const Model& model, const SlidingModeOptions& opt)
      : model_(model), opt_(opt) {
    CopyTunableGains(opt, &gains_);
    gains_.leakage = T(opt.leakage);
    if (opt.kind == SlidingModeKind::kFassmc) {
      fuzzy_ = FuzzySystem<T>(opt.fuzzy, kN);
      phi_.resize(fuzzy_.num_rules());
      W_.resize(fuzzy_.num_rules(), kN);
    }
    Reset();
  }

  // Gains and fuzzy parameters, to be set by tuning before Reset().
  Gains& gains() { return gains_; }
  FuzzySystem<T>& fuzzy() { return fuzzy_; }
  const FuzzySystem<T>& fuzzy() const { return fuzzy_; }
  const SlidingModeOptions& options() const { return opt_; }
  const Eigen::Matrix<T, Eigen::Dynamic, kN>& W() const { return W_; }

  void Reset() override {
    sync_integral_.setZero();
    W_.setZero();
    const auto& w0 = opt_.fuzzy.initial_weights;  // W(0), zero unless given
    for (size_t k = 0; k < w0.size(); ++k) {
      for (int i = 0; i < kN; ++i) W_(k, i) = T(w0[k][i]);
    }
    pose_.Reset();
  }

  // The internal state as numbers, for replaying single samples (the
  // discrete adjoint of tuning): the synchronization integrals, W column by
  // column, then the model pose tracker's state.
  int StateSize() const { return kN + static_cast<int>(W_.size()) + ModelPoseTracker<Mech>::kStateSize; }
  void SaveState(T* out) const {
    for (int i = 0; i < kN; ++i) out[i] = sync_integral_[i];
    for (Eigen::Index k = 0; k < W_.size(); ++k) out[kN + k] = W_.data()[k];
    pose_.SaveState(out + kN + W_.size());
  }
  void LoadState(const T* in) {
    for (int i = 0; i < kN; ++i) sync_integral_[i] = in[i];
    for (Eigen::Index k = 0; k < W_.size(); ++k) W_.data()[k] = in[kN + k];
    pose_.LoadState(model_, in + kN + W_.size());
  }

  const char* name() const override { return SlidingModeKindName(opt_.kind); }

  std::vector<std::string> LogNames() const override {
    std::vector<std::string> names;
    for (int i = 0; i < kN; ++i) names.push_back("s_star" + std::to_string(i + 1));
    if (opt_.kind == SlidingModeKind::kSyncSmc || opt_.kind == SlidingModeKind::kFassmc) {
      for (int i = 0; i < kN; ++i) names.push_back("sync_int" + std::to_string(i + 1));
    }
    if (opt_.kind == SlidingModeKind::kFassmc) names.push_back("W_norm");
    return names;
  }

  // s*, then the synchronization integrals (sync_smc, fassmc), then |W|_F (fassmc).
  int WeightNormIndex() const override {
    if (opt_.kind != SlidingModeKind::kFassmc) return -1;
    return 2 * kN;
  }

  void LogValues(std::vector<T>* v) const override {
    using std::sqrt;
    v->clear();
    for (int i = 0; i < kN; ++i) v->push_back(s_star_[i]);
    if (opt_.kind == SlidingModeKind::kSyncSmc || opt_.kind == SlidingModeKind::kFassmc) {
      for (int i = 0; i < kN; ++i) v->push_back(sync_integral_[i]);
    }
    if (opt_.kind == SlidingModeKind::kFassmc) v->push_back(sqrt(W_.squaredNorm()));
  }

  // The torque of one sample, as a short driver over the stages below: the
  // coupled errors and the reference velocity (eq. 12, 16, corrected 17),
  // s* = theta' - theta_r', the model's equivalent control and linear
  // sliding term (eq. 19-21), the kind's robust term (sign, sat, or the fuzzy
  // term with the adaptation of W, eq. 21, 28), then the integral of the
  // synchronization errors over the sample.
  bool Compute(const ControlInput<Mech>& in, VecA* tau) override {
    // Errors, synchronization errors (eq. 12, 16) and their rates.
    const VecA e = in.theta - in.theta_d;
    const VecA de = in.dtheta - in.dtheta_d;
    VecA coupling, dcoupling;  // eps_i - eps_{i-1} and its rate
    CalcCoupling(e, de, &coupling, &dcoupling);
    // Cross-coupling error (corrected eq. 17) and the reference velocity.
    VecA dtheta_r, ddtheta_r;
    CalcReference(in, e, de, coupling, dcoupling, &dtheta_r, &ddtheta_r);
    s_star_ = in.dtheta - dtheta_r;

    // The model at the measured configuration (its own forward kinematics).
    if (!pose_.Update(model_, in.theta, in.X_d, &this->error_)) return false;
    CalcEquivalentControl(in, dtheta_r, ddtheta_r, tau);

    switch (opt_.kind) {
      case SlidingModeKind::kSmc:
      case SlidingModeKind::kSyncSmc:
        AddSwitching(tau);
        break;
      case SlidingModeKind::kSmcBoundaryLayer:
        AddBoundaryLayer(tau);
        break;
      case SlidingModeKind::kFassmc:
        AddFuzzyAndAdapt(in.dt, tau);
        break;
    }
    // Integral of the synchronization errors, at the control rate.
    sync_integral_ += in.dt * coupling;
    return true;
  }

 private:
  using MatAA = Mat<T, kN, kN>;
  static T Sign(const T& s) { return s > T(0) ? T(1) : (s < T(0) ? T(-1) : T(0)); }
  static T Saturate(const T& s) { return s > T(1) ? T(1) : (s < T(-1) ? T(-1) : s); }

  // The synchronization errors eps_i = c_i e_i - c_{i+1} e_{i+1} (eq. 16,
  // c_{n+1} = c_1) and, in *coupling, eps_i - eps_{i-1} (eps_0 = eps_n), with
  // the same of the rates e' in *dcoupling.
  void CalcCoupling(const VecA& e, const VecA& de, VecA* coupling, VecA* dcoupling) const {
    const Gains& g = gains_;
    VecA eps, deps;
    for (int i = 0; i < kN; ++i) {
      const int next = (i + 1) % kN;
      eps[i] = g.c[i] * e[i] - g.c[next] * e[next];
      deps[i] = g.c[i] * de[i] - g.c[next] * de[next];
    }
    for (int i = 0; i < kN; ++i) {
      const int prev = (i + kN - 1) % kN;
      (*coupling)[i] = eps[i] - eps[prev];
      (*dcoupling)[i] = deps[i] - deps[prev];
    }
  }

  // The cross-coupling error xi_i = c_i e_i + mu int (eps_i - eps_{i-1}) dt
  // (corrected eq. 17, docs/controllers.md#corrections-to-the-paper), its
  // rate, and the reference velocity and acceleration
  //   theta_r_i' = theta_d_i' - (mu (eps_i - eps_{i-1}) + lambda_i xi_i) / c_i,
  //   theta_r_i'' = theta_d_i'' - (mu (eps_i' - eps_{i-1}') + lambda_i xi_i') / c_i.
  void CalcReference(const ControlInput<Mech>& in, const VecA& e, const VecA& de, const VecA& coupling,
                     const VecA& dcoupling, VecA* dtheta_r, VecA* ddtheta_r) const {
    const Gains& g = gains_;
    for (int i = 0; i < kN; ++i) {
      const T xi = g.c[i] * e[i] + g.mu * sync_integral_[i];
      const T dxi = g.c[i] * de[i] + g.mu * coupling[i];
      (*dtheta_r)[i] = in.dtheta_d[i] - (g.mu * coupling[i] + g.Gamma[i] * xi) / g.c[i];
      (*ddtheta_r)[i] = in.ddtheta_d[i] - (g.mu * dcoupling[i] + g.Gamma[i] * dxi) / g.c[i];
    }
  }

  // Equivalent control and the linear sliding term (eq. 19-21) on the
  // controller's model at the pose just updated:
  //   tau = M theta_r'' + C(theta, theta') theta_r' + G + F(theta') - Lambda s*.
  void CalcEquivalentControl(const ControlInput<Mech>& in, const VecA& dtheta_r, const VecA& ddtheta_r,
                             VecA* tau) const {
    const typename Model::Pose& q = pose_.pose();
    const MatAA M = model_.CalcMassMatrix(q);
    const VecA C_dr = model_.CalcCoriolisTimes(q, in.dtheta, dtheta_r);
    const VecA G = model_.CalcGravity(q);
    const VecA F = model_.CalcFriction(in.dtheta);
    *tau = M * ddtheta_r + C_dr + G + F - gains_.Lambda.cwiseProduct(s_star_);
  }

  // smc, sync_smc: tau_i -= k_i sign(s*_i).
  void AddSwitching(VecA* tau) const {
    for (int i = 0; i < kN; ++i) (*tau)[i] -= gains_.K[i] * Sign(s_star_[i]);
  }

  // smc_bl: tau_i -= k_i sat(s*_i / phi_i), the boundary layer's continuous switching.
  void AddBoundaryLayer(VecA* tau) const {
    for (int i = 0; i < kN; ++i) (*tau)[i] -= gains_.K[i] * Saturate(s_star_[i] / gains_.boundary_layer[i]);
  }

  // fassmc: tau += W^T Phi(s*) (eq. 11, 21), then one explicit Euler step of
  // W' = -eta Phi s*^T - sigma W (eq. 28) over the sample h, and the
  // projection onto |W|_F <= w_max.
  void AddFuzzyAndAdapt(const T& dt, VecA* tau) {
    using std::sqrt;
    const Gains& g = gains_;
    // Both column by column (a dot product and an axpy, no temporary for
    // the outer product), as two functions a scalar with derivatives may
    // differentiate by hand (fuzzy/fuzzy_system.h).
    const T h = dt;
    VecA tau_fuzzy;
    int stride = 0;
    const T* basis = fuzzy_.CalcBases(s_star_.data(), phi_.data(), &stride);
    FuzzyWeightedOutputs(basis, stride, W_, tau_fuzzy.data());
    *tau += tau_fuzzy;
    FuzzyAdaptWeights(basis, stride, s_star_.data(), T(g.eta * h), &W_);
    // Leakage (sigma-modification), decided by the gain, so a sigma set
    // through gains() acts whatever the option was. At sigma = 0 the scale
    // is skipped (it would be exactly 1), and with it the derivative with
    // respect to sigma there: sigma is not a tunable. Then the projection
    // onto |W|_F <= w_max (a setting, not a gain).
    if (g.leakage != T(0)) W_ *= T(1) - g.leakage * h;
    if (opt_.w_max > 0) {
      const T norm = sqrt(W_.squaredNorm());
      if (norm > T(opt_.w_max)) W_ *= T(opt_.w_max) / norm;
    }
  }

  const Model& model_;
  SlidingModeOptions opt_;
  Gains gains_;
  FuzzySystem<T> fuzzy_;
  Eigen::Matrix<T, Eigen::Dynamic, 1> phi_;
  Eigen::Matrix<T, Eigen::Dynamic, kN> W_;
  VecA sync_integral_ = VecA::Zero();
  VecA s_star_ = VecA::Zero();
  ModelPoseTracker<Mech> pose_;
};

}  // namespace fassmc
