// What a recording holds: the sensor noise and, for a logger's file, its
// stamps, encoders and currents (docs/formats.md, recording.csv). The
// simulator's samples are exact; a recording is what sensors would have
// written of them, for identification. Settings only, no I/O.
#pragma once

#include <array>
#include <cstdint>
#include <utility>
#include <vector>

#include "common/fields.h"

namespace fassmc {

// How recording.csv is written: in SI units at the control rate (the
// simulator's own columns), or as a real robot's logger writes it.
enum class RecordingFormat { kSi, kRobot };
template <>
struct EnumTable<RecordingFormat> {
  static constexpr const char* kNoun = "recording format";
  static constexpr std::array<std::pair<RecordingFormat, const char*>, 2> kEntries{
      {{RecordingFormat::kSi, "si"}, {RecordingFormat::kRobot, "robot"}}};
};

// A span of time the logger lost: no stamp in [t, t + duration).
struct Dropout {
  double t = 0.0;         // [s]
  double duration = 0.0;  // [s]

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(t, "start [s]").NonNegative("time [s]"));
    a->Visit(FASSMC_FIELD(duration, "length [s]").Positive("time [s]"));
  }
};

// The scenario's `recording`: what recording.csv holds. Noise is added to
// the recording only (never to the state, nor to what the controller sees:
// that is plant.noise). "si": the log's samples with Gaussian noise of the
// given standard deviations (all zero: the log's columns exactly). "robot":
// a logger's file (`stamp`, `enc1..n`, `cur1..n`): integer stamps of
// `time_unit` at `rate_hz` with `jitter`, `dropouts` lost, encoder counts of
// `counts_per_rev` from `encoder_offset`, currents tau / torque_constant
// with `current_std` noise.
struct RecordingOptions {
  RecordingFormat format = RecordingFormat::kSi;
  double theta_std = 0.0;    // [rad]
  double dtheta_std = 0.0;   // [rad/s]
  double tau_std = 0.0;      // [N m]
  std::uint64_t seed = 1;    // of the std::mt19937_64 the noise is drawn from
  // "robot"
  double rate_hz = 0.0;                   // logging rate; 0: the control rate
  double jitter = 0.0;                    // stamp k at (k + u_k jitter) / rate_hz, u_k uniform in [-1/2, 1/2]
  std::vector<Dropout> dropouts;
  double counts_per_rev = 0.0;            // 0: angles in radians, not quantized
  std::vector<double> encoder_offset{0.0};   // the angle at count 0 [rad], per joint
  std::vector<double> torque_constant{1.0};  // [N m / A], per joint
  std::vector<double> current_std{0.0};   // [A], per joint
  double time_unit = 1e-6;                // the stamps' unit [s]

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(format, "si (the simulator's columns, SI units) or robot (a logger's file)"));
    a->Visit(FASSMC_FIELD(theta_std, "si: angle noise [rad]").NonNegative("standard deviation [rad]"));
    a->Visit(FASSMC_FIELD(dtheta_std, "si: velocity noise [rad/s]").NonNegative("standard deviation [rad/s]"));
    a->Visit(FASSMC_FIELD(tau_std, "si: torque noise [N m]").NonNegative("standard deviation [N m]"));
    a->Visit(FASSMC_FIELD(seed, "seed of the noise generator"));
    a->Visit(FASSMC_FIELD(rate_hz, "robot: logging rate [Hz]; 0: the control rate").NonNegative("rate [Hz]"));
    a->Visit(FASSMC_FIELD(jitter, "robot: stamp jitter, a fraction of the logging step (uniform, peak to peak)")
                 .Within(0, 0.9, false, false, "a fraction from 0 to 0.9"));
    a->Visit(FASSMC_FIELD(dropouts, "robot: spans the logger lost, [{\"t\": s, \"duration\": s}]"));
    a->Visit(FASSMC_FIELD(counts_per_rev, "robot: encoder counts per revolution; 0: angles in radians")
                 .NonNegative("number of counts"));
    a->Visit(FASSMC_FIELD(encoder_offset, "robot: the angle at count 0 [rad], one or one per joint").PerJoint());
    a->Visit(FASSMC_FIELD(torque_constant, "robot: torque per current [N m/A], one or one per joint").PerJoint()
                 .Positive("torque constant [N m/A]"));
    a->Visit(FASSMC_FIELD(current_std, "robot: current noise [A], one or one per joint").PerJoint()
                 .NonNegative("standard deviation [A]"));
    a->Visit(FASSMC_FIELD(time_unit, "robot: the unit of the integer stamps [s]").Positive("time [s]"));
  }
};

}  // namespace fassmc
