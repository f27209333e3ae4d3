// The reverse-mode tape: every operation's derivative equals forward mode's
// (ceres::Jet) at several points, for inputs on either side and constants
// mixed in; a composite through Eigen (a 3x3 inverse, products, norms) gives
// the Jet gradient in one sweep; seeds combine linearly; constants and
// structural zeros and ones leave no record; a scope restores the tape before
// it; scaling a range of partials changes exactly that range's share; the
// fuzzy weights' hand-written blocks give the Jet gradient on a grid and per
// joint, with constants mixed in, and scale with their range.
#include <gtest/gtest.h>

#include <ceres/jet.h>

#include <cmath>
#include <functional>
#include <vector>

#include "common/eigen_types.h"
#include "fuzzy/fuzzy_system.h"
#include "tuning/reverse.h"
#include "tuning/reverse_fuzzy.h"

namespace fassmc {
namespace {

using ad::Tape;
using ad::TapeScope;
using ad::Var;
using Jet2 = ceres::Jet<double, 2>;

// d f / d(x, y) at (x, y), by one sweep of the tape.
template <class F>
std::vector<double> TapeGradient(F&& f, double x, double y) {
  Tape tape;
  TapeScope scope(&tape);
  const Var vx = Var::Input(x), vy = Var::Input(y);
  const Var r = f(vx, vy);
  std::vector<double> adj(tape.size(), 0.0);
  if (!r.constant()) adj[r.index()] = 1.0;
  tape.Sweep(&adj);
  return {adj[vx.index()], adj[vy.index()]};
}

template <class F>
std::vector<double> JetGradient(F&& f, double x, double y) {
  Jet2 jx(x, 0), jy(y, 1);
  const Jet2 r = f(jx, jy);
  return {r.v[0], r.v[1]};
}

// f written once for both scalars, as the core's templates are.
#define EXPECT_SAME_GRADIENT(expr, x, y)                                                             \
  do {                                                                                               \
    auto f = [](const auto& a, const auto& b) {                                                      \
      using std::abs, std::acos, std::asin, std::atan, std::atan2, std::cos, std::exp, std::log,     \
          std::pow, std::sin, std::sqrt, std::tan, std::tanh;                                        \
      using ceres::abs, ceres::acos, ceres::asin, ceres::atan, ceres::atan2, ceres::cos, ceres::exp, \
          ceres::log, ceres::pow, ceres::sin, ceres::sqrt, ceres::tan, ceres::tanh;                  \
      return (expr);                                                                                 \
    };                                                                                               \
    const auto t = TapeGradient(f, x, y);                                                            \
    const auto j = JetGradient(f, x, y);                                                             \
    for (int k = 0; k < 2; ++k) EXPECT_NEAR(t[k], j[k], 1e-14 * (1 + std::abs(j[k]))) << #expr;     \
  } while (0)

TEST(ReverseTest, EveryOperationHasForwardModesDerivative) {
  for (const auto& p : std::vector<std::pair<double, double>>{{0.3, -0.7}, {1.7, 0.4}, {-0.2, 2.5}}) {
    const double x = p.first, y = p.second;
    EXPECT_SAME_GRADIENT(a + b, x, y);
    EXPECT_SAME_GRADIENT(a - b, x, y);
    EXPECT_SAME_GRADIENT(a * b, x, y);
    EXPECT_SAME_GRADIENT(a / b, x, y);
    EXPECT_SAME_GRADIENT(-a + 2.0 * b - b * 3.0 + 1.0 - (4.0 - a) + a / 5.0 + 6.0 / b, x, y);
    EXPECT_SAME_GRADIENT(sqrt(a * a + b * b), x, y);
    EXPECT_SAME_GRADIENT(exp(a) * log(b * b), x, y);
    EXPECT_SAME_GRADIENT(sin(a) * cos(b) + tan(a * b), x, y);
    EXPECT_SAME_GRADIENT(tanh(a / b), x, y);
    EXPECT_SAME_GRADIENT(acos(a / 3.0) + asin(b / 3.0) + atan(a * b), x, y);
    EXPECT_SAME_GRADIENT(atan2(a, b) + atan2(b, a), x, y);
    EXPECT_SAME_GRADIENT(abs(a) * abs(b), x, y);
    EXPECT_SAME_GRADIENT(pow(a * a + 1.0, 1.5) * b, x, y);
    EXPECT_SAME_GRADIENT(a * a * a / (b * b + 0.5), x, y);
  }
  // Compound assignment.
  EXPECT_SAME_GRADIENT(([&] { auto r = a; r += b; r *= a; r -= b * b; r /= b; r *= 2.0; r /= 3.0; r += 1.0; return r; })(), 0.8, -1.3);
}

// A composite through Eigen: r = |M(x)^-1 v(x)|^2 with a 3x3 M.
template <typename T>
T Composite(const std::vector<T>& x) {
  using std::cos;
  using std::sin;
  Mat<T, 3, 3> M;
  M << T(2) + x[0], sin(x[1]), T(0.3), cos(x[2]), T(3) + x[1] * x[0], T(0), T(0.1), x[2], T(4);
  Vec<T, 3> v(x[0], T(1), x[1] * x[2]);
  const Vec<T, 3> w = M.inverse() * v;
  return w.squaredNorm() + (M.transpose() * w).dot(v);
}

TEST(ReverseTest, ACompositeThroughEigenGivesTheJetGradientInOneSweep) {
  const std::vector<double> x0{0.4, -0.9, 1.3};
  Tape tape;
  TapeScope scope(&tape);
  std::vector<Var> x;
  for (double v : x0) x.push_back(Var::Input(v));
  const Var r = Composite(x);
  std::vector<double> adj(tape.size(), 0.0);
  adj[r.index()] = 1.0;
  tape.Sweep(&adj);
  using Jet3 = ceres::Jet<double, 3>;
  std::vector<Jet3> xj;
  for (int k = 0; k < 3; ++k) xj.emplace_back(x0[k], k);
  const Jet3 rj = Composite(xj);
  EXPECT_NEAR(r.value(), rj.a, 1e-15 * std::abs(rj.a));
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(adj[x[k].index()], rj.v[k], 1e-13 * (1 + std::abs(rj.v[k]))) << k;
}

TEST(ReverseTest, SeedsCombineLinearly) {
  Tape tape;
  TapeScope scope(&tape);
  const Var x = Var::Input(0.7), y = Var::Input(-1.1);
  const Var f = sin(x) * y, g = x * x + exp(y);
  std::vector<double> adj(tape.size(), 0.0);
  adj[f.index()] = 2.0;
  adj[g.index()] = -3.0;
  tape.Sweep(&adj);
  EXPECT_NEAR(adj[x.index()], 2.0 * std::cos(0.7) * -1.1 - 3.0 * 2 * 0.7, 1e-15);
  EXPECT_NEAR(adj[y.index()], 2.0 * std::sin(0.7) - 3.0 * std::exp(-1.1), 1e-15);
}

TEST(ReverseTest, ConstantsAndStructuralZerosAndOnesLeaveNoRecord) {
  Tape tape;
  TapeScope scope(&tape);
  const Var x = Var::Input(2.0);
  const int after_input = tape.size();
  const Var c = Var(3.0) * Var(4.0) + sin(Var(1.0));  // constants only
  EXPECT_TRUE(c.constant());
  EXPECT_EQ((x * Var(1.0)).index(), x.index());
  EXPECT_EQ((Var(1.0) * x).index(), x.index());
  EXPECT_EQ((x + Var(0.0)).index(), x.index());
  EXPECT_EQ((Var(0.0) + x).index(), x.index());
  EXPECT_EQ((x - Var(0.0)).index(), x.index());
  EXPECT_TRUE((x * Var(0.0)).constant());
  EXPECT_EQ((x * Var(0.0)).value(), 0.0);
  EXPECT_EQ(tape.size(), after_input);
  EXPECT_FALSE((x * Var(2.0)).constant());
  EXPECT_EQ(tape.size(), after_input + 1);
  // Clear forgets the records; constants stay usable.
  tape.Clear();
  EXPECT_EQ(tape.size(), 1);
  EXPECT_DOUBLE_EQ((c * Var(2.0)).value(), 2.0 * (12.0 + std::sin(1.0)));
}

TEST(ReverseTest, AScopeRestoresTheTapeBeforeIt) {
  Tape outer, inner;
  EXPECT_EQ(Tape::Active(), nullptr);
  {
    TapeScope a(&outer);
    {
      TapeScope b(&inner);
      EXPECT_EQ(Tape::Active(), &inner);
    }
    EXPECT_EQ(Tape::Active(), &outer);
  }
  EXPECT_EQ(Tape::Active(), nullptr);
}

TEST(ReverseTest, ScalingARangeOfPartialsScalesItsShareOnly) {
  Tape tape;
  TapeScope scope(&tape);
  const Var x = Var::Input(1.5);
  const int begin = tape.size();
  const Var y = x * x;  // dy/dx = 3
  const int end = tape.size();
  const Var z = y + sin(x);
  tape.ScalePartials(begin, end, 2.0);
  std::vector<double> adj(tape.size(), 0.0);
  adj[z.index()] = 1.0;
  tape.Sweep(&adj);
  EXPECT_NEAR(adj[x.index()], 2.0 * 3.0 + std::cos(1.5), 1e-15);
}

// One sample of the fuzzy weights as the controller makes it, y = W^T phi
// then W -= step s phi^T, and a scalar of both outputs: x holds the basis
// values, s, step and W (column-major) in that order. Column 1 of W is made
// of constants (as a W(0) given in a file would be on the first sample).
template <typename T>
T WeightsSample(const std::vector<T>& x, int rules, int stride, int n) {
  const int nb = stride == 0 ? rules : stride * (n - 1) + rules;
  std::vector<T> basis(x.begin(), x.begin() + nb), s(x.begin() + nb, x.begin() + nb + n);
  const T step = x[nb + n];
  Eigen::Matrix<T, Eigen::Dynamic, 3> W(rules, n);
  for (int k = 0; k < rules * n; ++k) W.data()[k] = x[nb + n + 1 + k];
  for (int r = 0; r < rules; ++r) W(r, 1) = T(0.1 * r - 0.2);
  T y[3];
  FuzzyWeightedOutputs(basis.data(), stride, W, y);
  FuzzyAdaptWeights(basis.data(), stride, s.data(), step, &W);
  using std::sin;
  T r = sin(y[0]) + y[1] * y[2];
  for (int k = 0; k < W.size(); ++k) r += T(0.3 + 0.1 * k) * W.data()[k] * W.data()[k];
  return r;
}

TEST(ReverseTest, TheFuzzyWeightBlocksGiveTheJetGradient) {
  const int rules = 4, n = 3;
  for (const int stride : {0, rules}) {
    const int nb = stride == 0 ? rules : stride * (n - 1) + rules;
    const int size = nb + n + 1 + rules * n;
    std::vector<double> x0(size);
    for (int k = 0; k < size; ++k) x0[k] = 0.3 * std::sin(1.7 * k + 0.4) + (k == nb + n ? 0.5 : 0.0);
    Tape tape;
    TapeScope scope(&tape);
    std::vector<Var> x;
    for (double v : x0) x.push_back(Var::Input(v));
    const int before = tape.size();
    const Var r = WeightsSample(x, rules, stride, n);
    // Two blocks, not a record per product.
    EXPECT_LT(tape.size() - before, n + rules * n + 3 * rules * n + 10);
    std::vector<double> adj(tape.size(), 0.0);
    adj[r.index()] = 1.0;
    tape.Sweep(&adj);
    using JetN = ceres::Jet<double, 40>;
    ASSERT_LE(size, 40);
    std::vector<JetN> xj;
    for (int k = 0; k < size; ++k) xj.emplace_back(x0[k], k);
    const JetN rj = WeightsSample(xj, rules, stride, n);
    EXPECT_NEAR(r.value(), rj.a, 1e-14 * std::abs(rj.a));
    for (int k = 0; k < size; ++k) {
      EXPECT_NEAR(adj[x[k].index()], rj.v[k], 1e-13 * (1 + std::abs(rj.v[k]))) << "stride " << stride << ", input " << k;
    }
    // Every other entry is left zero, as after any sweep.
    for (int i = before; i < tape.size(); ++i) EXPECT_EQ(adj[i], 0.0) << i;
  }
}

TEST(ReverseTest, ScalingARangeScalesAHandWrittenBlockInsideIt) {
  Tape tape;
  TapeScope scope(&tape);
  std::vector<Var> phi{Var::Input(0.25), Var::Input(0.75)};
  Eigen::Matrix<Var, Eigen::Dynamic, 1> W(2, 1);
  W << Var::Input(2.0), Var::Input(-1.0);
  const int begin = tape.size();
  Var y;
  FuzzyWeightedOutputs(phi.data(), 0, W, &y);  // y = 0.5 - 0.75
  const int end = tape.size();
  const Var z = y * y;
  tape.ScalePartials(begin, end, 3.0);
  std::vector<double> adj(tape.size(), 0.0);
  adj[z.index()] = 1.0;
  tape.Sweep(&adj);
  EXPECT_NEAR(adj[W(0).index()], 3.0 * 2 * y.value() * 0.25, 1e-15);
  EXPECT_NEAR(adj[phi[1].index()], 3.0 * 2 * y.value() * -1.0, 1e-15);
}

TEST(ReverseTest, ValueOfAndConstantStripDerivatives) {
  Tape tape;
  TapeScope scope(&tape);
  const Var x = Var::Input(0.25);
  EXPECT_EQ(ValueOf(x), 0.25);
  EXPECT_TRUE(Constant(x).constant());
  EXPECT_EQ(ValueOf(Jet2(0.5, 1)), 0.5);
  EXPECT_EQ(Constant(Jet2(0.5, 1)).v.norm(), 0.0);
  EXPECT_EQ(ValueOf(0.75), 0.75);
}

}  // namespace
}  // namespace fassmc
