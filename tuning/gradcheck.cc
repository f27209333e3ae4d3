#include "tuning/gradcheck.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace fassmc::tuning {

std::vector<double> CalcCentralDifferences(const GradcheckCost& cost, const std::vector<double>& x, double step) {
  std::vector<double> fd(x.size());
  for (size_t k = 0; k < x.size(); ++k) {
    // A step relative to the component's size, absolute below 1.
    const double h = step * std::max(1.0, std::abs(x[k]));
    std::vector<double> xp = x, xm = x;
    xp[k] += h;
    xm[k] -= h;
    const double j_plus = cost(xp);
    const double j_minus = cost(xm);
    fd[k] = (j_plus - j_minus) / (2 * h);
  }
  return fd;
}

GradcheckResult CompareGradients(const std::vector<double>& ad, const std::vector<double>& fd) {
  if (ad.size() != fd.size()) {
    throw std::invalid_argument("gradcheck: " + std::to_string(ad.size()) + " exact derivatives against " +
                                std::to_string(fd.size()) + " central differences");
  }
  GradcheckResult r;
  for (size_t k = 0; k < ad.size(); ++k) {
    GradcheckEntry e;
    e.ad = ad[k];
    e.fd = fd[k];
    e.abs_error = std::abs(ad[k] - fd[k]);
    // Relative to the larger of the two; nearly vanishing differences agree.
    e.rel_error = e.abs_error <= kGradcheckAbsoluteFloor ? 0.0 : e.abs_error / std::max(std::abs(fd[k]), std::abs(ad[k]));
    r.max_rel_error = std::max(r.max_rel_error, e.rel_error);
    r.entries.push_back(e);
  }
  return r;
}

GradcheckResult CalcGradcheck(const GradcheckCost& cost, const std::vector<double>& x, const std::vector<double>& ad,
                              double step) {
  if (ad.size() != x.size()) {
    throw std::invalid_argument("gradcheck: " + std::to_string(ad.size()) + " exact derivatives at a point of " +
                                std::to_string(x.size()) + " components");
  }
  return CompareGradients(ad, CalcCentralDifferences(cost, x, step));
}

double RelativeDifference(double a, double b) {
  const double scale = std::max(std::abs(a), std::abs(b));
  return scale > 0 ? std::abs(a - b) / scale : 0.0;
}

}  // namespace fassmc::tuning
