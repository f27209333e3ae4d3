#include "identification/filter.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace fassmc::identification {

std::vector<Biquad> DesignButterworth(int order, double cutoff_hz, double rate_hz) {
  if (order < 1 || order > 8) throw FieldError("order", "expected 1 to 8, got " + std::to_string(order));
  if (!(cutoff_hz > 0) || !(cutoff_hz < 0.5 * rate_hz)) {
    std::ostringstream s;
    s << "expected a cut-off between 0 and half the sample rate (" << 0.5 * rate_hz << " Hz), got " << cutoff_hz;
    throw FieldError("cutoff_hz", s.str());
  }
  const double w0 = 2.0 * M_PI * cutoff_hz / rate_hz;
  std::vector<Biquad> out;
  // Pole pairs of the analog prototype, each a section with
  // Q_k = 1 / (2 sin((2k + 1) pi / (2 order))), by the pre-warped bilinear transform.
  for (int k = 0; k < order / 2; ++k) {
    const double q = 1.0 / (2.0 * std::sin((2 * k + 1) * M_PI / (2.0 * order)));
    const double alpha = std::sin(w0) / (2.0 * q), c = std::cos(w0), a0 = 1.0 + alpha;
    out.push_back({(1.0 - c) / 2.0 / a0, (1.0 - c) / a0, (1.0 - c) / 2.0 / a0, -2.0 * c / a0, (1.0 - alpha) / a0});
  }
  // The real pole of an odd order: 1 / (s + 1).
  if (order % 2) {
    const double K = std::tan(w0 / 2.0);
    out.push_back({K / (1.0 + K), K / (1.0 + K), 0.0, (K - 1.0) / (K + 1.0), 0.0});
  }
  return out;
}

namespace {

// One pass of the cascade (direct form II transposed), each section started
// in the steady state of a constant input equal to x[0] (unit DC gain).
Eigen::VectorXd Pass(const std::vector<Biquad>& sections, Eigen::VectorXd x) {
  for (const Biquad& s : sections) {
    const double c = x[0];
    double z1 = (s.b1 - s.a1 + s.b2 - s.a2) * c, z2 = (s.b2 - s.a2) * c;
    for (Eigen::Index k = 0; k < x.size(); ++k) {
      const double in = x[k];
      const double y = s.b0 * in + z1;
      z1 = s.b1 * in - s.a1 * y + z2;
      z2 = s.b2 * in - s.a2 * y;
      x[k] = y;
    }
  }
  return x;
}

}  // namespace

Eigen::VectorXd FiltFilt(const std::vector<Biquad>& sections, const Eigen::VectorXd& x, int pad) {
  const Eigen::Index n = x.size();
  if (n < 2) return x;
  pad = static_cast<int>(std::min<Eigen::Index>(pad, n - 1));
  // Odd reflection about both ends keeps the value and the slope continuous.
  Eigen::VectorXd ext(n + 2 * pad);
  for (int k = 0; k < pad; ++k) ext[k] = 2.0 * x[0] - x[pad - k];
  ext.segment(pad, n) = x;
  for (int k = 0; k < pad; ++k) ext[pad + n + k] = 2.0 * x[n - 1] - x[n - 2 - k];
  Eigen::VectorXd y = Pass(sections, ext);
  y.reverseInPlace();
  y = Pass(sections, y);
  y.reverseInPlace();
  return y.segment(pad, n);
}

void PreprocessOptions::Validate() const {
  PreprocessOptions copy = *this;
  CheckFields(&copy, FieldContext{});
}

int MinimumSamples(const PreprocessOptions& opt, double rate_hz) {
  if (opt.cutoff_hz <= 0) return 3;
  return static_cast<int>(std::ceil(3.0 * rate_hz / opt.cutoff_hz)) + 1;
}

namespace {

ZeroPhaseFilter MakeFilter(const PreprocessOptions& opt, double cutoff, double rate, const char* field) {
  ZeroPhaseFilter f;
  if (cutoff <= 0) return f;
  // A state cut-off at or above the Nyquist frequency means: leave the states alone.
  if (cutoff >= 0.5 * rate && std::string(field) == "state_cutoff_hz") return f;
  try {
    f.sections = DesignButterworth(opt.order, cutoff, rate);
  } catch (const FieldError& e) {
    throw FieldError(field, e.message());  // the design's cut-off is this field's
  }
  f.pad = static_cast<int>(std::ceil(3.0 * rate / cutoff));
  return f;
}

}  // namespace

PreparedData Prepare(const Recording& rec, const PreprocessOptions& opt) {
  opt.Validate();
  const int n = rec.num_samples(), joints = rec.num_joints();
  const double h = rec.period(), rate = 1.0 / h;
  const bool filtered = opt.cutoff_hz > 0;
  const double state_cutoff = opt.state_cutoff_hz;
  PreparedData d;
  d.torque_filter = MakeFilter(opt, opt.cutoff_hz, rate, "cutoff_hz");
  const ZeroPhaseFilter state_filter = MakeFilter(opt, filtered ? state_cutoff : 0.0, rate, "state_cutoff_hz");
  const int trim = opt.trim_s >= 0 ? static_cast<int>(std::lround(opt.trim_s * rate))
                                   : (filtered ? static_cast<int>(std::lround(rate / opt.cutoff_hz)) : 1);
  const int need = std::max(MinimumSamples(opt, rate), 2 * trim + 3);
  if (n < need) {
    std::ostringstream s;
    s << "the log has " << n << " samples (" << (n - 1) * h << " s), fewer than the " << need
      << " the preprocessing needs";
    if (filtered) s << " (the " << opt.cutoff_hz << " Hz zero-phase filter spans " << d.torque_filter.pad
                    << " samples, and " << trim << " are trimmed at each end)";
    throw RecordingError("t", 0, s.str());
  }
  TorqueTiming timing = opt.torque_timing;
  if (timing == TorqueTiming::kAuto) {
    timing = rec.has_acceleration() ? TorqueTiming::kInstant : TorqueTiming::kZeroOrderHold;
  }

  d.t = rec.t;
  d.theta.resize(n, joints);
  d.dtheta.resize(n, joints);
  d.ddtheta.resize(n, joints);
  d.tau_filtered.resize(n, joints);
  for (int i = 0; i < joints; ++i) {
    d.theta.col(i) = state_filter.Apply(rec.theta.col(i));
    d.dtheta.col(i) = state_filter.Apply(rec.dtheta.col(i));
    if (rec.has_acceleration()) {
      d.ddtheta.col(i) = state_filter.Apply(rec.ddtheta.col(i));
    } else {
      // Central differences, one-sided at the ends (which are trimmed): the
      // mean acceleration over [t_k-1, t_k+1].
      const Eigen::VectorXd v = d.dtheta.col(i);
      for (int k = 1; k + 1 < n; ++k) d.ddtheta(k, i) = (v[k + 1] - v[k - 1]) / (2.0 * h);
      d.ddtheta(0, i) = (v[1] - v[0]) / h;
      d.ddtheta(n - 1, i) = (v[n - 1] - v[n - 2]) / h;
    }
    // A torque held over [t_k, t_k+1) acts, averaged over [t_k - h/2, t_k + h/2],
    // as the mean of the two samples around t_k.
    Eigen::VectorXd u = rec.tau.col(i);
    if (timing == TorqueTiming::kZeroOrderHold) {
      for (int k = n - 1; k > 0; --k) u[k] = 0.5 * (u[k] + u[k - 1]);
    }
    d.tau_filtered.col(i) = d.torque_filter.Apply(u);
  }
  const int step = opt.decimation > 0 ? opt.decimation
                                      : (filtered ? std::max(1, static_cast<int>(rate / (10.0 * opt.cutoff_hz))) : 1);
  for (int k = trim; k < n - trim; k += step) d.rows.push_back(k);

  std::ostringstream s;
  if (filtered) {
    s << "parallel filtering: measured and model torques through the same zero-phase Butterworth low-pass (order "
      << opt.order << ", forward and backward), cut-off " << opt.cutoff_hz << " Hz, then every " << step
      << " samples kept; angles and velocities ";
    if (state_filter.sections.empty()) s << "unfiltered; ";
    else s << "through the same filter at " << state_cutoff << " Hz; ";
  } else {
    s << "no filtering; ";
  }
  s << (rec.has_acceleration() ? "accelerations from the log" : "accelerations by central differences of the velocities")
    << "; torque timing " << TorqueTimingName(timing) << "; " << trim << " samples (" << trim * h
    << " s) trimmed at each end";
  d.description = s.str();
  return d;
}

}  // namespace fassmc::identification
