// The check of an exact gradient against central differences, independent
// of the problem: for a cost J(x) and a step s, each component k is
//   h_k  = s * max(1, |x_k|),
//   fd_k = (J(x + h_k e_k) - J(x - h_k e_k)) / (2 h_k),
// compared with the exact (automatic-differentiation) component ad_k by
//   abs_k = |ad_k - fd_k|,
//   rel_k = abs_k / max(|ad_k|, |fd_k|), counted as 0 where abs_k <= 1e-9
// (two derivatives that both nearly vanish agree whatever their ratio).
// The check passes a tolerance when max_k rel_k is below it.
#pragma once

#include <functional>
#include <vector>

namespace fassmc::tuning {

// Absolute differences at or under this count as agreement (rel_error 0).
inline constexpr double kGradcheckAbsoluteFloor = 1e-9;

// One component of the check.
struct GradcheckEntry {
  double ad = 0.0;         // the exact derivative
  double fd = 0.0;         // the central difference
  double rel_error = 0.0;  // rel_k above (0 under the absolute floor)
  double abs_error = 0.0;  // |ad - fd|
};

struct GradcheckResult {
  std::vector<GradcheckEntry> entries;  // one per component of x
  double max_rel_error = 0.0;
};

// A cost J(x) as the check calls it.
using GradcheckCost = std::function<double(const std::vector<double>& x)>;

// The central differences fd_k of `cost` at x with relative step `step`
// (2 n evaluations: x + h_0 e_0, x - h_0 e_0, x + h_1 e_1, ...).
std::vector<double> CalcCentralDifferences(const GradcheckCost& cost, const std::vector<double>& x, double step);

// |a - b| / max(|a|, |b|), 0 when both are 0: how two exact derivatives of
// one computation (adjoint and forward mode) differ.
double RelativeDifference(double a, double b);

// The component-wise comparison of an exact gradient with central
// differences. Throws std::invalid_argument when the sizes differ.
GradcheckResult CompareGradients(const std::vector<double>& ad, const std::vector<double>& fd);

// Both: the central differences of `cost` at x compared with `ad`, the exact
// gradient at x. Throws std::invalid_argument when the sizes differ.
GradcheckResult CalcGradcheck(const GradcheckCost& cost, const std::vector<double>& x, const std::vector<double>& ad,
                              double step);

}  // namespace fassmc::tuning
