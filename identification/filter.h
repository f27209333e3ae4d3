// Preparing a recording for identification: a zero-phase low-pass filter
// (Butterworth, run forward and backward), derivatives of the filtered
// signals by central differences, and the alignment of zero-order-hold
// torques with the sample instants.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Dense>

#include "common/fields.h"
#include "identification/recording.h"

namespace fassmc::identification {

// One second-order (or, with b2 = a2 = 0, first-order) section,
// y = (b0 + b1 z^-1 + b2 z^-2) / (1 + a1 z^-1 + a2 z^-2) x.
struct Biquad {
  double b0, b1, b2, a1, a2;
};

// A Butterworth low-pass of `order` (1 to 8) with its -3 dB cut-off at
// cutoff_hz, by the bilinear transform with pre-warping, as cascaded sections.
// Throws std::invalid_argument unless 0 < cutoff_hz < rate_hz / 2.
std::vector<Biquad> DesignButterworth(int order, double cutoff_hz, double rate_hz);

// Zero-phase filtering: the cascade forward, then backward, so the phase
// cancels and the magnitude is squared (|H|^2 = 1 / (1 + (f / f_c)^(2 order))).
// The ends are padded with `pad` samples of odd reflection and every section
// starts in its steady state, so no start-up transient is left.
Eigen::VectorXd FiltFilt(const std::vector<Biquad>& sections, const Eigen::VectorXd& x, int pad);

// When a torque acts, relative to its sample instant.
enum class TorqueTiming {
  kAuto,           // zero-order hold if accelerations are differentiated, instant if the log has them
  kZeroOrderHold,  // tau_k is held over [t_k, t_k + hold): it acts as the torque at t_k + hold / 2
  kInstant,        // tau_k is the torque at t_k itself
};
}  // namespace fassmc::identification

template <>
struct fassmc::EnumTable<fassmc::identification::TorqueTiming> {
  using E = fassmc::identification::TorqueTiming;
  static constexpr const char* kNoun = "torque timing";
  static constexpr std::array<std::pair<E, const char*>, 3> kEntries{
      {{E::kAuto, "auto"}, {E::kZeroOrderHold, "zoh"}, {E::kInstant, "instant"}}};
};

namespace fassmc::identification {
inline const char* TorqueTimingName(TorqueTiming t) { return EnumName(t); }

// The equation error is filtered in parallel (the same linear filter F on
// the measured and on the model torques, so F(tau_meas) - F(tau_model) =
// F(tau_meas - tau_model) and filtering adds no bias), then decimated. The
// states the model sees are filtered too, at a cut-off far enough above F's
// that F removes whatever that filter changed.
struct PreprocessOptions {
  double cutoff_hz = 3.0;         // F, the torque filter; 0: no filtering
  double state_cutoff_hz = 0.0;   // angles and velocities; 0: unfiltered. For noisy velocities, about 20 x cutoff_hz
  int order = 4;                  // Butterworth order of each pass
  int decimation = 0;             // keep every k-th filtered sample; 0: rate / (10 cutoff_hz), at least 1
  TorqueTiming torque_timing = TorqueTiming::kAuto;
  double trim_s = -1.0;           // dropped at each end [s]; negative: 1 / cutoff_hz (or one sample unfiltered)
  // zoh: how long each torque was held [s] (the controller's period); 0:
  // the log's step. A logger slower than the controller (500 Hz against
  // 1 kHz) samples each held torque at its start: it acts half a hold later.
  double torque_hold_s = 0.0;
  // Positions-only logs: the angles' low-pass before central differences
  // [Hz]; 0: 10 x cutoff_hz (below the Nyquist frequency).
  double position_cutoff_hz = 0.0;
  // A time step longer than this many nominal (median) steps is a gap: the
  // log is split there into segments, each prepared on its own.
  double gap_factor = 2.5;

  void Validate() const;          // throws FieldError

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(cutoff_hz, "cut-off of the zero-phase torque filter [Hz]; 0: no filtering")
                 .NonNegative("cut-off frequency [Hz] (0: no filter)"));
    a->Visit(FASSMC_FIELD(state_cutoff_hz, "cut-off for angles and velocities [Hz]; 0: unfiltered")
                 .NonNegative("cut-off frequency [Hz] (0: no state filter)"));
    a->Visit(FASSMC_FIELD(order, "Butterworth order of each pass").Within(1, 8, false, false, "an order from 1 to 8"));
    a->Visit(FASSMC_FIELD(decimation, "keep every k-th filtered sample; 0: automatic")
                 .Within(0, 1e9, false, false, "a non-negative integer (0: automatic)"));
    a->Visit(FASSMC_FIELD(trim_s, "dropped at each end [s]; negative: 1 / cutoff_hz").Finite("a finite time [s]"));
    a->Visit(FASSMC_FIELD(torque_timing, "auto, zoh (torques held from their sample on) or instant"));
    a->Visit(FASSMC_FIELD(torque_hold_s, "zoh: how long each logged torque was held [s] (the control period); 0: the log's step")
                 .NonNegative("time [s]"));
    a->Visit(FASSMC_FIELD(position_cutoff_hz, "positions-only logs: the angles' low-pass before differences [Hz]; 0: 10 x cutoff_hz")
                 .NonNegative("cut-off frequency [Hz] (0: automatic)"));
    a->Visit(FASSMC_FIELD(gap_factor, "a time step longer than this many nominal steps splits the log")
                 .Within(1.5, 1e6, false, false, "a number >= 1.5"));
  }
};

// A zero-phase filter with its padding; the identity when `sections` is empty.
struct ZeroPhaseFilter {
  std::vector<Biquad> sections;
  int pad = 0;
  Eigen::VectorXd Apply(const Eigen::VectorXd& x) const { return sections.empty() ? x : FiltFilt(sections, x, pad); }
};

// A step of the time stamps longer than 1.5 nominal steps: bridged (within
// a segment, resampled across) or a split between two segments.
struct TimeGap {
  double t = 0.0;         // the stamp before it [s]
  double duration = 0.0;  // the step [s]
  bool split = false;
};

// A stretch of the log without gaps, prepared on its own.
struct LogSegment {
  double t_begin = 0.0, t_end = 0.0;  // [s]
  int raw_samples = 0;                // the log's samples in it
  int samples = 0;                    // prepared samples (0: too short, not used)
  bool resampled = false;             // irregular stamps, resampled onto the nominal step
  int begin = 0;                      // its first prepared sample
};

// A stretch of the log between gaps on a constant step (resampled from its
// stamps when they were irregular), and what it was.
struct RegularSegment {
  Recording rec;
  LogSegment info;  // begin and samples are Prepare's
};

// The log split where a step exceeds gap_factor nominal (median) steps,
// each irregular segment resampled onto the nominal step (see Prepare); the
// steps above 1.5 nominal ones into *gaps when given.
std::vector<RegularSegment> RegularSegments(const Recording& rec, double gap_factor, std::vector<TimeGap>* gaps);

// A recording made ready for the equation error: the states at every
// sample, the filtered measured torque, and the rows the fit uses. The
// samples are those of every usable segment, one after the other, each
// segment on a constant step.
struct PreparedData {
  std::vector<double> t;
  Eigen::MatrixXd theta, dtheta, ddtheta;  // every sample, states filtered
  Eigen::MatrixXd tau_filtered;            // F(tau), every sample, aligned with the sample instants
  ZeroPhaseFilter torque_filter;           // F, to apply to the model's torques, segment by segment
  std::vector<int> rows;                   // the samples fitted: trimmed ends, decimated
  std::vector<int> lines;                  // the log's line nearest each sample (for messages)
  std::vector<LogSegment> segments;
  std::vector<TimeGap> gaps;
  double step = 0.0;                       // the nominal step [s]
  std::string description;                 // what was done, for the output file

  int num_samples() const { return static_cast<int>(t.size()); }
  // F applied to a series of every sample, segment by segment.
  Eigen::VectorXd FilterTorque(const Eigen::VectorXd& x) const;
};

// The number of samples the filter needs: its padding, 3 / cutoff_hz seconds.
int MinimumSamples(const PreprocessOptions& opt, double rate_hz);

// Splits the log at gaps (steps above gap_factor nominal steps), resamples
// each irregular segment onto the nominal step from its real time stamps
// (angles, velocities and accelerations by cubic interpolation through the
// four nearest samples, torques linearly), and prepares each segment long
// enough for the filter; shorter ones are reported and left out.
// Positions-only logs are differentiated after a zero-phase low-pass of the
// angles at position_cutoff_hz: theta' by central differences, theta'' by
// the second difference. Throws RecordingError when no segment is long
// enough ("t: the log has 200 samples ...").
PreparedData Prepare(const Recording& rec, const PreprocessOptions& opt);

}  // namespace fassmc::identification
