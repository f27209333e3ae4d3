#include "identification/filter.h"

#include <gtest/gtest.h>

#include <cmath>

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

}  // namespace
}  // namespace fassmc::identification
