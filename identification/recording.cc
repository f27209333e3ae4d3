#include "identification/recording.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace fassmc::identification {
namespace {

std::string Num(double v) {
  std::ostringstream s;
  s.precision(9);
  s << v;
  return s.str();
}

void CheckSignal(const Eigen::MatrixXd& m, const char* name, int rows, int joints) {
  if (m.rows() != rows || m.cols() != joints) {
    throw RecordingError(name, 0, "expected " + std::to_string(rows) + " rows of " + std::to_string(joints) +
                                      " joints, got " + std::to_string(m.rows()) + " of " + std::to_string(m.cols()));
  }
  for (int k = 0; k < m.rows(); ++k) {
    for (int i = 0; i < m.cols(); ++i) {
      if (!std::isfinite(m(k, i))) {
        throw RecordingError(std::string(name) + std::to_string(i + 1), k + 1, "expected a finite number, got " + Num(m(k, i)));
      }
    }
  }
}

}  // namespace

void ValidateRecording(const Recording& rec) {
  const int n = rec.num_samples();
  if (n < 2) throw RecordingError("t", 0, "expected at least 2 samples, got " + std::to_string(n));
  const int joints = rec.num_joints();
  if (joints < 1) throw RecordingError("theta", 0, "expected at least one joint");
  CheckSignal(rec.theta, "theta", n, joints);
  CheckSignal(rec.dtheta, "dtheta", n, joints);
  CheckSignal(rec.tau, "tau", n, joints);
  if (rec.has_acceleration()) CheckSignal(rec.ddtheta, "ddtheta", n, joints);
  for (int k = 0; k < n; ++k) {
    if (!std::isfinite(rec.t[k])) {
      throw RecordingError("t", k + 1, "expected a finite time, got " + Num(rec.t[k]));
    }
    if (k > 0 && !(rec.t[k] > rec.t[k - 1])) {
      throw RecordingError("t", k + 1, "time does not increase (" + Num(rec.t[k - 1]) + " s, then " + Num(rec.t[k]) + " s)");
    }
  }
  // A constant rate: every step within 1e-6 (relative) of the mean step.
  const double h = rec.period();
  for (int k = 1; k < n; ++k) {
    const double step = rec.t[k] - rec.t[k - 1];
    if (std::abs(step - h) > 1e-6 * h + 1e-12) {
      throw RecordingError("t", k + 1, "irregular sampling, a step of " + Num(step) + " s where the log's mean step is " +
                                           Num(h) + " s (identification needs a constant rate)");
    }
  }
}

}  // namespace fassmc::identification
