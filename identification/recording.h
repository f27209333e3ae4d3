// A recorded trajectory of the active joints, the input of identification:
// sample times t_k (strictly increasing; a constant rate, or a logger's
// stamps with jitter and gaps), joint angles theta, velocities theta' when
// the log has them, the torques tau_k, and accelerations theta'' when the
// log has them. Rows are samples, columns joints.
//
// LogFormat (the identify config's `log`) says how a user's CSV maps onto
// it: which columns, and value_SI = scale * raw + offset per channel.
#pragma once

#include <optional>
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
  Eigen::MatrixXd dtheta;       // [rad/s]; empty (0 columns) when the log has positions only
  Eigen::MatrixXd tau;          // [N m]
  Eigen::MatrixXd ddtheta;      // [rad/s^2]; empty (0 columns) when the log has none
  double resolution = 0.0;      // the encoder's step [rad]; 0: not quantized (or not known)
  // The file's line of each sample (for messages); empty: sample k is line k + 2.
  std::vector<int> lines;

  int num_samples() const { return static_cast<int>(t.size()); }
  int num_joints() const { return static_cast<int>(theta.cols()); }
  bool has_velocity() const { return dtheta.cols() > 0; }
  bool has_acceleration() const { return ddtheta.cols() > 0; }
  // The mean step.
  double period() const { return t.size() > 1 ? (t.back() - t.front()) / (t.size() - 1) : 0.0; }
  // Every step within 1e-6 (relative) of the mean step.
  bool regular() const;
  // The median step: the nominal rate's, however irregular the log.
  double median_step() const;
  // The file's line of sample k (from 0).
  int line(int k) const { return lines.empty() ? k + 2 : lines[k]; }
};

// Checks what every method relies on: at least 2 samples, the same number
// of rows and joints in every signal, finite values, strictly increasing
// time. Throws RecordingError naming the column and the row (the file's
// line), e.g. column "t", row 17, "time does not increase (0.016 s, then 0.016 s)".
void ValidateRecording(const Recording& rec);

// A channel of a user's log: its columns, one per joint, and
// value_SI = scale * raw + offset (a number, or one per joint).
struct LogChannel {
  std::vector<std::string> columns;  // empty: the standard names (theta1..n, dtheta1..n, tau1..n)
  std::vector<double> scale{1.0};
  std::vector<double> offset{0.0};

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(columns, "the columns, one per joint; empty: theta1..n, dtheta1..n or tau1..n"));
    a->Visit(FASSMC_FIELD(scale, "value_SI = scale * raw + offset: one number, or one per joint").PerJoint()
                 .Within(-1e300, 1e300, false, false, "a finite non-zero number"));
    a->Visit(FASSMC_FIELD(offset, "value_SI = scale * raw + offset: one number, or one per joint").PerJoint());
  }
};

// The time column: t_SI = scale * raw + offset.
struct LogTime {
  std::string column = "t";
  double scale = 1.0;
  double offset = 0.0;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(column, "the time column"));
    a->Visit(FASSMC_FIELD(scale, "t [s] = scale * raw + offset (1e-6 for microseconds)").Positive("number"));
    a->Visit(FASSMC_FIELD(offset, "t [s] = scale * raw + offset"));
  }
};

// How a user's CSV maps onto a Recording (header row; comma, semicolon or
// tab separated; `#` comment lines).
struct LogFormat {
  LogTime time;
  LogChannel theta;
  std::optional<LogChannel> dtheta;  // absent or null: positions only
  LogChannel tau;
  std::optional<LogChannel> ddtheta; // absent or null: none (differentiated)
  double resolution = 0.0;           // the encoder's step [rad]; 0: not quantized
  // A step longer than this many nominal (median) steps is a gap: the log is
  // split there, never differentiated across. Shorter irregular steps are
  // resampled from the real time stamps.
  double gap_factor = 2.5;

  // Checks the fields for a robot of `num_joints` joints (and broadcasts
  // single scales and offsets): FieldError naming the field.
  void Validate(int num_joints);

  // The channels by their field names (theta, dtheta, tau, ddtheta); null
  // for one not given.
  std::vector<std::pair<std::string, const LogChannel*>> Channels() const;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(time, "the time column and its unit"));
    a->Visit(FASSMC_FIELD(theta, "joint angles [rad] from the columns"));
    a->Visit(FASSMC_FIELD(dtheta, "joint velocities [rad/s]; null or absent: positions only, differentiated"));
    a->Visit(FASSMC_FIELD(tau, "joint torques [N m] (currents times torque constants, by scale)"));
    a->Visit(FASSMC_FIELD(ddtheta, "joint accelerations [rad/s^2]; null or absent: differentiated"));
    a->Visit(FASSMC_FIELD(resolution, "the encoder's step [rad]; 0: not quantized").NonNegative("step [rad]"));
    a->Visit(FASSMC_FIELD(gap_factor, "a step longer than this many nominal steps is a gap (the log is split there)")
                 .Within(1.5, 1e6, false, false, "a number >= 1.5"));
  }
};

}  // namespace fassmc::identification
