// A recorded trajectory of the active joints, the input of identification:
// sample times t_k at a constant rate, joint angles theta, velocities theta',
// the torques tau_k held from t_k to t_{k+1} (zero-order hold), and, when the
// log has them, accelerations theta''. Rows are samples, columns joints.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Dense>

#include "common/fields.h"

namespace fassmc::identification {

// A bad value of a log: the column (field()), the data row it is in (from 1;
// 0 when it concerns the log as a whole) and what is wrong (message()).
class RecordingError : public FieldError {
 public:
  RecordingError(const std::string& column, int row, const std::string& message)
      : FieldError(column, row > 0 ? "row " + std::to_string(row) + ": " + message : message), row_(row),
        what_(message) {}
  int row() const { return row_; }
  const std::string& complaint() const { return what_; }

 private:
  int row_;
  std::string what_;
};

struct Recording {
  std::vector<double> t;        // [s]
  Eigen::MatrixXd theta;        // [rad]
  Eigen::MatrixXd dtheta;       // [rad/s]
  Eigen::MatrixXd tau;          // [N m]
  Eigen::MatrixXd ddtheta;      // [rad/s^2]; empty (0 columns) when the log has none

  int num_samples() const { return static_cast<int>(t.size()); }
  int num_joints() const { return static_cast<int>(theta.cols()); }
  bool has_acceleration() const { return ddtheta.cols() > 0; }
  double period() const { return t.size() > 1 ? (t.back() - t.front()) / (t.size() - 1) : 0.0; }
};

// Checks what every method relies on: at least 2 samples, the same number
// of rows and joints in every signal, finite values, strictly increasing
// time at a constant rate (each step within 1e-6 relative of the mean).
// Throws RecordingError naming the column and the row (1-based data row),
// e.g. column "t", row 17, "time does not increase (0.016 s, then 0.0155 s)".
void ValidateRecording(const Recording& rec);

}  // namespace fassmc::identification
