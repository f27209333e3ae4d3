#include "identification/recording.h"

#include <algorithm>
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

void CheckSignal(const Recording& rec, const Eigen::MatrixXd& m, const char* name, int rows, int joints) {
  if (m.rows() != rows || m.cols() != joints) {
    throw RecordingError(name, 0, "expected " + std::to_string(rows) + " rows of " + std::to_string(joints) +
                                      " joints, got " + std::to_string(m.rows()) + " of " + std::to_string(m.cols()));
  }
  for (int k = 0; k < m.rows(); ++k) {
    for (int i = 0; i < m.cols(); ++i) {
      if (!std::isfinite(m(k, i))) {
        throw RecordingError(std::string(name) + std::to_string(i + 1), rec.line(k), "expected a finite number, got " + Num(m(k, i)));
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
  CheckSignal(rec, rec.theta, "theta", n, joints);
  if (rec.has_velocity()) CheckSignal(rec, rec.dtheta, "dtheta", n, joints);
  CheckSignal(rec, rec.tau, "tau", n, joints);
  if (rec.has_acceleration()) CheckSignal(rec, rec.ddtheta, "ddtheta", n, joints);
  for (int k = 0; k < n; ++k) {
    if (!std::isfinite(rec.t[k])) {
      throw RecordingError("t", rec.line(k), "expected a finite time, got " + Num(rec.t[k]));
    }
    if (k > 0 && !(rec.t[k] > rec.t[k - 1])) {
      throw RecordingError("t", rec.line(k), std::string(rec.t[k] == rec.t[k - 1] ? "a duplicated time stamp" : "time decreases") +
                                                 " (" + Num(rec.t[k - 1]) + " s, then " + Num(rec.t[k]) + " s)");
    }
  }
  if (!(rec.resolution >= 0) || !std::isfinite(rec.resolution)) {
    throw RecordingError("resolution", 0, "expected a step >= 0 [rad], got " + Num(rec.resolution));
  }
}

void LogFormat::Validate(int num_joints) {
  CheckFields(this, FieldContext{num_joints, 0});
  for (const auto& [name, c] : Channels()) {
    if (c && !c->columns.empty() && static_cast<int>(c->columns.size()) != num_joints) {
      throw FieldError(name + ".columns", "expected " + std::to_string(num_joints) +
                                                           " columns (one per active joint), got " +
                                                           std::to_string(c->columns.size()));
    }
  }
}

std::vector<std::pair<std::string, const LogChannel*>> LogFormat::Channels() const {
  return {{FieldName(*this, theta), &theta},
          {FieldName(*this, dtheta), dtheta ? &*dtheta : nullptr},
          {FieldName(*this, tau), &tau},
          {FieldName(*this, ddtheta), ddtheta ? &*ddtheta : nullptr}};
}

bool Recording::regular() const {
  const double h = period();
  for (size_t k = 1; k < t.size(); ++k) {
    if (std::abs(t[k] - t[k - 1] - h) > 1e-6 * h + 1e-12) return false;
  }
  return true;
}

double Recording::median_step() const {
  if (t.size() < 2) return 0.0;
  std::vector<double> steps(t.size() - 1);
  for (size_t k = 1; k < t.size(); ++k) steps[k - 1] = t[k] - t[k - 1];
  std::nth_element(steps.begin(), steps.begin() + steps.size() / 2, steps.end());
  return steps[steps.size() / 2];
}

}  // namespace fassmc::identification
