#include "identification/filter.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

namespace fassmc::identification {
namespace {

Eigen::VectorXd Sine(double f, double rate, int n, double phase = 0.3) {
  Eigen::VectorXd x(n);
  for (int k = 0; k < n; ++k) x[k] = std::sin(2 * M_PI * f * k / rate + phase);
  return x;
}

// Amplitude of a sine in the middle half of a signal, by projection.
double Amplitude(const Eigen::VectorXd& y, double f, double rate) {
  const int n = static_cast<int>(y.size());
  double s = 0, c = 0;
  int m = 0;
  for (int k = n / 4; k < 3 * n / 4; ++k, ++m) {
    s += y[k] * std::sin(2 * M_PI * f * k / rate);
    c += y[k] * std::cos(2 * M_PI * f * k / rate);
  }
  return 2.0 * std::hypot(s, c) / m;
}

TEST(FilterTest, ButterworthSectionsHaveUnitDcGain) {
  for (int order : {1, 2, 3, 4, 5, 8}) {
    const auto sections = DesignButterworth(order, 10.0, 1000.0);
    EXPECT_EQ(sections.size(), static_cast<size_t>((order + 1) / 2));
    for (const Biquad& b : sections) EXPECT_NEAR((b.b0 + b.b1 + b.b2) / (1 + b.a1 + b.a2), 1.0, 1e-12);
  }
}

TEST(FilterTest, ForwardBackwardSquaresTheButterworthMagnitudeWithoutPhase) {
  const double rate = 1000, fc = 10;
  const auto sections = DesignButterworth(4, fc, rate);
  for (double f : {2.0, 10.0, 20.0}) {
    const Eigen::VectorXd x = Sine(f, rate, 8000);
    const Eigen::VectorXd y = FiltFilt(sections, x, 300);
    // |H|^2 = 1 / (1 + (f / fc)^8): 0.5 at the cut-off.
    const double want = 1.0 / (1.0 + std::pow(f / fc, 8));
    EXPECT_NEAR(Amplitude(y, f, rate), want, 2e-3) << f << " Hz";
  }
  // Zero phase: a slow sine comes out where it went in.
  const Eigen::VectorXd x = Sine(1.0, rate, 8000);
  const Eigen::VectorXd y = FiltFilt(sections, x, 300);
  EXPECT_LT((y - x).segment(1000, 6000).cwiseAbs().maxCoeff(), 1e-4);
  // A ramp passes unchanged up to its ends: odd reflection continues it, and
  // the steady-state start leaves a transient that the padding (3 / fc) has
  // decayed to about 1e-5 of the ramp's rise (2).
  Eigen::VectorXd ramp(2000);
  for (int k = 0; k < 2000; ++k) ramp[k] = 0.5 + 1e-3 * k;
  EXPECT_LT((FiltFilt(sections, ramp, 300) - ramp).cwiseAbs().maxCoeff(), 5e-5);
  EXPECT_LT((FiltFilt(sections, ramp, 300) - ramp).segment(300, 1400).cwiseAbs().maxCoeff(), 1e-7);
}

TEST(FilterTest, RejectsACutOffAboveNyquist) {
  EXPECT_THROW(DesignButterworth(4, 600.0, 1000.0), std::invalid_argument);
  EXPECT_THROW(DesignButterworth(0, 10.0, 1000.0), std::invalid_argument);
}

Recording Ramp(int n, double h) {
  Recording r;
  r.theta = Eigen::MatrixXd::Zero(n, 1);
  r.dtheta.resize(n, 1);
  r.tau.resize(n, 1);
  for (int k = 0; k < n; ++k) {
    r.t.push_back(k * h);
    r.dtheta(k, 0) = 2.0 * k * h;   // theta'' = 2
    r.tau(k, 0) = 3.0 * k;          // held over [t_k, t_k+1)
  }
  return r;
}

TEST(FilterTest, ZeroOrderHoldTorquesActAtTheMidpointOfTheirNeighbours) {
  PreprocessOptions opt;
  opt.cutoff_hz = 0;  // no filter: see the alignment alone
  const PreparedData d = Prepare(Ramp(50, 1e-3), opt);
  for (int k : d.rows) {
    EXPECT_NEAR(d.tau_filtered(k, 0), 3.0 * k - 1.5, 1e-12);
    EXPECT_NEAR(d.ddtheta(k, 0), 2.0, 1e-9);
  }
  opt.torque_timing = TorqueTiming::kInstant;
  const PreparedData e = Prepare(Ramp(50, 1e-3), opt);
  for (int k : e.rows) EXPECT_NEAR(e.tau_filtered(k, 0), 3.0 * k, 1e-12);
}

TEST(FilterTest, ALogShorterThanTheFilterIsRejected) {
  PreprocessOptions opt;  // 3 Hz at 1 kHz needs 1001 samples
  EXPECT_THROW(Prepare(Ramp(500, 1e-3), opt), std::invalid_argument);
  EXPECT_NO_THROW(Prepare(Ramp(1500, 1e-3), opt));
}

TEST(RecordingTest, ValidationNamesTheRowAndColumn) {
  Recording r = Ramp(20, 1e-3);
  EXPECT_NO_THROW(ValidateRecording(r));
  auto message = [](const Recording& bad) {
    try {
      ValidateRecording(bad);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  // Rows are the file's lines: sample k is line k + 2 (the header is line 1)
  // unless the recording says otherwise.
  Recording back = r;
  std::swap(back.t[5], back.t[6]);
  EXPECT_EQ(message(back).rfind("t: row 8: time decreases", 0), 0u) << message(back);
  Recording twice = r;
  twice.t[9] = twice.t[8];
  EXPECT_EQ(message(twice).rfind("t: row 11: a duplicated time stamp", 0), 0u) << message(twice);
  twice.lines.resize(20);
  for (int k = 0; k < 20; ++k) twice.lines[k] = 3 * k + 5;  // comments between the rows
  EXPECT_EQ(message(twice).rfind("t: row 32: a duplicated time stamp", 0), 0u) << message(twice);
  Recording uneven = r;  // a logger's jitter is not an error
  uneven.t[8] += 4e-4;
  EXPECT_EQ(message(uneven), "no error");
  EXPECT_FALSE(uneven.regular());
  EXPECT_TRUE(r.regular());
  Recording nan = r;
  nan.tau(3, 0) = std::nan("");
  EXPECT_EQ(message(nan).rfind("tau1: row 5", 0), 0u) << message(nan);
}

// A positions-only log of theta = A sin(w t) + B sin(3 w t) per joint,
// stamped at `stamps`, quantized to `q` rad (0: exact), torque = the
// acceleration (so the torque filter's output is known too).
Recording PositionsOnly(const std::vector<double>& stamps, double q) {
  const int n = static_cast<int>(stamps.size());
  const double w = 2 * M_PI * 0.7, A = 0.4, B = 0.05;
  Recording r;
  r.t = stamps;
  r.theta.resize(n, 1);
  r.tau.resize(n, 1);
  r.resolution = q;
  for (int k = 0; k < n; ++k) {
    const double t = stamps[k], th = A * std::sin(w * t) + B * std::sin(3 * w * t);
    r.theta(k, 0) = q > 0 ? q * std::round(th / q) : th;
    r.tau(k, 0) = -A * w * w * std::sin(w * t) - 9 * B * w * w * std::sin(3 * w * t);
  }
  return r;
}

// The differentiator for quantized encoders: a clean 500 Hz log quantized
// to 2^17 counts per revolution. The raw derivatives carry the quantization
// as noise (the accelerations about 1 % of their RMS at the 30 Hz angle
// filter, as the description's estimate says); through the torque filter F,
// which the equation error applies to the model's torques, the acceleration
// is within 0.1 % of the true one filtered alike. Without quantization the
// error is the differences' own, far smaller.
TEST(FilterTest, PositionsOnlyAreDifferentiatedWithSmallBiasOnAQuantizedLog) {
  std::vector<double> stamps;
  for (int k = 0; k < 6000; ++k) stamps.push_back(k * 0.002);
  PreprocessOptions opt;  // torque filter 3 Hz, angles at 30 Hz
  const double w = 2 * M_PI * 0.7, A = 0.4, B = 0.05;
  struct Errors {
    double velocity, acceleration, filtered;  // RMS error over RMS value, on the fitted rows
  };
  auto errors = [&](double q) {
    const PreparedData d = Prepare(PositionsOnly(stamps, q), opt);
    EXPECT_NE(d.description.find("positions only"), std::string::npos) << d.description;
    Eigen::VectorXd a_true(d.num_samples());
    for (int k = 0; k < d.num_samples(); ++k) {
      a_true[k] = -A * w * w * std::sin(w * d.t[k]) - 9 * B * w * w * std::sin(3 * w * d.t[k]);
    }
    const Eigen::VectorXd fa = d.FilterTorque(d.ddtheta.col(0)), fa_true = d.FilterTorque(a_true);
    double sv = 0, sa = 0, sf = 0, rv = 0, ra = 0, rf = 0;
    for (int k : d.rows) {
      const double t = d.t[k];
      const double v = A * w * std::cos(w * t) + 3 * B * w * std::cos(3 * w * t);
      sv += std::pow(d.dtheta(k, 0) - v, 2);
      sa += std::pow(d.ddtheta(k, 0) - a_true[k], 2);
      sf += std::pow(fa[k] - fa_true[k], 2);
      rv += v * v;
      ra += a_true[k] * a_true[k];
      rf += fa_true[k] * fa_true[k];
    }
    return Errors{std::sqrt(sv / rv), std::sqrt(sa / ra), std::sqrt(sf / rf)};
  };
  const Errors quantized = errors(2 * M_PI / 131072), exact = errors(0.0);
  EXPECT_LT(quantized.velocity, 1e-3);
  EXPECT_LT(quantized.acceleration, 2e-2);
  EXPECT_LT(quantized.filtered, 1e-3);
  EXPECT_LT(exact.velocity, 1e-4);
  EXPECT_LT(exact.acceleration, 1e-3);
  EXPECT_LT(exact.filtered, 1e-3);
  EXPECT_GT(quantized.acceleration, 2 * exact.acceleration) << "the quantization must show";
  std::cout << "relative RMS errors, quantized / exact: velocity " << quantized.velocity << " / " << exact.velocity
            << ", acceleration " << quantized.acceleration << " / " << exact.acceleration << ", filtered acceleration "
            << quantized.filtered << " / " << exact.filtered << "\n";
}

// Stamps with jitter are resampled onto the nominal step; steps above
// gap_factor nominal ones split the log, shorter gaps are bridged; the
// states of every segment follow the true signal.
TEST(FilterTest, GapsSplitTheLogAndJitterIsResampled) {
  std::vector<double> stamps;
  uint64_t state = 7;
  auto uniform = [&] {  // a small LCG: the test's own reproducible jitter
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return (state >> 11) * (1.0 / 9007199254740992.0) - 0.5;
  };
  for (int k = 0; k < 6000; ++k) {
    const double t = k * 0.002 + 0.2 * 0.002 * uniform();
    const bool dropped = (t > 4.0 && t < 4.05) || (k == 3000);  // a 50 ms dropout, one lost sample
    if (!dropped && t >= 0) stamps.push_back(t);
  }
  PreprocessOptions opt;
  const PreparedData d = Prepare(PositionsOnly(stamps, 0.0), opt);
  ASSERT_EQ(d.segments.size(), 2u);
  EXPECT_TRUE(d.segments[0].resampled);
  EXPECT_GT(d.segments[1].samples, 0);
  int splits = 0, bridged = 0;
  for (const TimeGap& g : d.gaps) (g.split ? splits : bridged) += 1;
  EXPECT_EQ(splits, 1);
  EXPECT_EQ(bridged, 1) << "the lost sample at 6 s";
  EXPECT_NEAR(d.step, 0.002, 1e-4);
  const double w = 2 * M_PI * 0.7, A = 0.4, B = 0.05;
  double worst = 0;
  for (int k : d.rows) {
    const double t = d.t[k];
    const double a = -A * w * w * std::sin(w * t) - 9 * B * w * w * std::sin(3 * w * t);
    worst = std::max(worst, std::abs(d.ddtheta(k, 0) - a));
    // No fitted row lies in the dropout.
    EXPECT_FALSE(t > 4.0 && t < 4.05) << t;
  }
  EXPECT_LT(worst, 0.01 * A * w * w);
}

// A logger slower than the controller samples each held torque at its
// start: with torque_hold_s the torque is taken half a hold later.
TEST(FilterTest, TorqueHoldShiftsTheTorqueByHalfAHold) {
  Recording r = Ramp(2000, 2e-3);
  for (int k = 0; k < 2000; ++k) r.tau(k, 0) = r.t[k];  // tau = t
  PreprocessOptions opt;
  opt.cutoff_hz = 0;
  opt.torque_timing = TorqueTiming::kZeroOrderHold;
  const PreparedData plain = Prepare(r, opt);
  opt.torque_hold_s = 1e-3;
  const PreparedData held = Prepare(r, opt);
  for (int k : held.rows) {
    EXPECT_NEAR(plain.tau_filtered(k, 0), plain.t[k] - 1e-3, 1e-12) << "half the log's step";
    EXPECT_NEAR(held.tau_filtered(k, 0), held.t[k] - 0.5e-3, 1e-12) << "half the hold";
  }
}

}  // namespace
}  // namespace fassmc::identification
