#include "metrics/metrics.h"

namespace fassmc {

ErrorStats CalcErrorStats(const std::vector<double>& x) {
  ErrorStats s;
  if (x.empty()) return s;
  double sum = 0.0;
  for (double v : x) {
    sum += v * v;
    s.max = std::max(s.max, std::abs(v));
  }
  s.rms = std::sqrt(sum / x.size());
  return s;
}

}  // namespace fassmc
