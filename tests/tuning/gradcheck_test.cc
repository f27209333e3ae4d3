// The gradient check on costs with known derivatives: the central
// differences step where the rule says and are exact for a quadratic, the
// comparison is the relative error with its absolute floor, and a wrong
// gradient fails where the right one passes.
#include "tuning/gradcheck.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

namespace fassmc::tuning {
namespace {

// J(x) = sum_k (k + 1) x_k^2 + x_0 x_1, dJ/dx_k = 2 (k + 1) x_k + [k == 0] x_1 + [k == 1] x_0.
double Quadratic(const std::vector<double>& x) {
  double J = x[0] * x[1];
  for (size_t k = 0; k < x.size(); ++k) J += (k + 1) * x[k] * x[k];
  return J;
}

std::vector<double> QuadraticGradient(const std::vector<double>& x) {
  std::vector<double> g(x.size());
  for (size_t k = 0; k < x.size(); ++k) g[k] = 2.0 * (k + 1) * x[k];
  g[0] += x[1];
  g[1] += x[0];
  return g;
}

TEST(GradcheckTest, CentralDifferencesStepRelativeToTheComponentAndAbsoluteBelowOne) {
  const std::vector<double> x{0.5, -200.0, 3.0};
  const double step = 1e-4;
  std::vector<std::vector<double>> points;
  const std::vector<double> fd = CalcCentralDifferences(
      [&](const std::vector<double>& p) {
        points.push_back(p);
        return Quadratic(p);
      },
      x, step);
  ASSERT_EQ(points.size(), 2 * x.size());
  const double h[] = {step, step * 200.0, step * 3.0};
  for (size_t k = 0; k < x.size(); ++k) {
    for (size_t j = 0; j < x.size(); ++j) {
      EXPECT_EQ(points[2 * k][j], j == k ? x[j] + h[k] : x[j]) << k << " " << j;
      EXPECT_EQ(points[2 * k + 1][j], j == k ? x[j] - h[k] : x[j]) << k << " " << j;
    }
  }
  // Central differences of a quadratic are exact up to rounding.
  const std::vector<double> g = QuadraticGradient(x);
  for (size_t k = 0; k < x.size(); ++k) EXPECT_NEAR(fd[k], g[k], 1e-7 * std::max(1.0, std::abs(g[k]))) << k;
}

TEST(GradcheckTest, RelativeErrorIsAgainstTheLargerWithAnAbsoluteFloor) {
  const GradcheckResult r = CompareGradients({1.0, -2.0, 1e-10, 0.0, 3.0}, {1.001, -2.0, -1e-10, 2e-9, 1.5});
  ASSERT_EQ(r.entries.size(), 5u);
  EXPECT_DOUBLE_EQ(r.entries[0].rel_error, std::abs(1.0 - 1.001) / 1.001);
  EXPECT_DOUBLE_EQ(r.entries[0].abs_error, std::abs(1.0 - 1.001));
  EXPECT_EQ(r.entries[1].rel_error, 0.0);
  // Both nearly zero: a ratio of 2 between them, but under the floor.
  EXPECT_EQ(r.entries[2].rel_error, 0.0);
  EXPECT_DOUBLE_EQ(r.entries[2].abs_error, 2e-10);
  // Over the floor, the relative error of a zero derivative is 1.
  EXPECT_DOUBLE_EQ(r.entries[3].rel_error, 1.0);
  EXPECT_DOUBLE_EQ(r.entries[4].rel_error, 0.5);
  EXPECT_EQ(r.entries[4].ad, 3.0);
  EXPECT_EQ(r.entries[4].fd, 1.5);
  EXPECT_DOUBLE_EQ(r.max_rel_error, 1.0);
  EXPECT_EQ(CompareGradients({}, {}).max_rel_error, 0.0);
}

TEST(GradcheckTest, TheRightGradientPassesAndAWrongOneFails) {
  const std::vector<double> x{0.3, -1.2, 2.5, 4.0};
  const std::vector<double> g = QuadraticGradient(x);
  EXPECT_LT(CalcGradcheck(Quadratic, x, g, 1e-5).max_rel_error, 1e-6);
  // Negative control: one component off by 1e-3 relative.
  for (size_t k = 0; k < x.size(); ++k) {
    std::vector<double> wrong = g;
    wrong[k] *= 1 + 1e-3;
    const GradcheckResult r = CalcGradcheck(Quadratic, x, wrong, 1e-5);
    EXPECT_GT(r.max_rel_error, 1e-6) << k;
    EXPECT_NEAR(r.entries[k].rel_error, 1e-3, 1e-5) << k;
  }
}

TEST(GradcheckTest, MismatchedSizesAreRefused) {
  EXPECT_THROW(CompareGradients({1.0, 2.0}, {1.0}), std::invalid_argument);
  EXPECT_THROW(CalcGradcheck(Quadratic, {1.0, 2.0}, {1.0}, 1e-6), std::invalid_argument);
}

}  // namespace
}  // namespace fassmc::tuning
