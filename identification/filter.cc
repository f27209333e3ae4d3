#include "identification/filter.h"

#include <algorithm>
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


// Positions only: the angles' low-pass before differences [Hz] (0: none).
double PositionCutoff(const PreprocessOptions& opt, double rate) {
  if (opt.position_cutoff_hz > 0) return opt.position_cutoff_hz;
  return opt.cutoff_hz > 0 ? std::min(10.0 * opt.cutoff_hz, 0.45 * rate) : 0.0;
}

// The states a segment's model torques are computed from: angles and
// velocities through the state filter, or, positions only, the angles
// through the position filter and their differences; accelerations from the
// log, or differentiated.
void PrepareStates(const Recording& rec, const ZeroPhaseFilter& state_filter, const ZeroPhaseFilter& position_filter,
                   Eigen::MatrixXd* theta_out, Eigen::MatrixXd* dtheta_out, Eigen::MatrixXd* ddtheta_out) {
  const int n = rec.num_samples(), joints = rec.num_joints();
  const double h = rec.period();
  Eigen::MatrixXd& theta = *theta_out;
  Eigen::MatrixXd& dtheta = *dtheta_out;
  Eigen::MatrixXd& ddtheta = *ddtheta_out;
  theta.resize(n, joints);
  dtheta.resize(n, joints);
  ddtheta.resize(n, joints);
  for (int i = 0; i < joints; ++i) {
    if (rec.has_velocity()) {
      theta.col(i) = state_filter.Apply(rec.theta.col(i));
      dtheta.col(i) = state_filter.Apply(rec.dtheta.col(i));
    } else {
      // theta' by central differences of the low-passed angles.
      theta.col(i) = position_filter.Apply(rec.theta.col(i));
      const Eigen::VectorXd q = theta.col(i);
      for (int k = 1; k + 1 < n; ++k) dtheta(k, i) = (q[k + 1] - q[k - 1]) / (2.0 * h);
      dtheta(0, i) = (q[1] - q[0]) / h;
      dtheta(n - 1, i) = (q[n - 1] - q[n - 2]) / h;
    }
    if (rec.has_acceleration()) {
      ddtheta.col(i) = state_filter.Apply(rec.ddtheta.col(i));
    } else if (!rec.has_velocity()) {
      // The second difference of the low-passed angles.
      const Eigen::VectorXd q = theta.col(i);
      for (int k = 1; k + 1 < n; ++k) ddtheta(k, i) = (q[k + 1] - 2.0 * q[k] + q[k - 1]) / (h * h);
      ddtheta(0, i) = ddtheta(1, i);
      ddtheta(n - 1, i) = ddtheta(n - 2, i);
    } else {
      // Central differences, one-sided at the ends (which are trimmed): the
      // mean acceleration over [t_k-1, t_k+1].
      const Eigen::VectorXd v = dtheta.col(i);
      for (int k = 1; k + 1 < n; ++k) ddtheta(k, i) = (v[k + 1] - v[k - 1]) / (2.0 * h);
      ddtheta(0, i) = (v[1] - v[0]) / h;
      ddtheta(n - 1, i) = (v[n - 1] - v[n - 2]) / h;
    }
  }
}

// A logged torque as it acts at its sample instant: held over [t_k, t_k+1)
// it acts, averaged over [t_k - h/2, t_k + h/2], as the mean of the two
// samples around t_k; held for another period, as the logged torque half
// that period earlier (linearly between the samples around it).
Eigen::VectorXd AlignTorque(Eigen::VectorXd u, TorqueTiming timing, double hold_s, double h) {
  const int m = static_cast<int>(u.size());
  if (timing == TorqueTiming::kZeroOrderHold && hold_s <= 0) {
    for (int k = m - 1; k > 0; --k) u[k] = 0.5 * (u[k] + u[k - 1]);
  } else if (timing == TorqueTiming::kZeroOrderHold) {
    const double delay = 0.5 * hold_s / h;
    const int whole = static_cast<int>(std::floor(delay));
    const double frac = delay - whole;
    const Eigen::VectorXd v = u;
    for (int k = 0; k < m; ++k) {
      const int a = std::max(0, k - whole), b = std::max(0, k - whole - 1);
      u[k] = (1.0 - frac) * v[a] + frac * v[b];
    }
  }
  return u;
}

// What PrepareRegular did, in words.
struct Preparation {
  const Recording& rec;
  const PreprocessOptions& opt;
  const ZeroPhaseFilter& state_filter;
  double position_cutoff;
  TorqueTiming timing;
  int step, cut, trim;

  std::string Describe() const {
    const double h = rec.period(), rate = 1.0 / h;
    std::ostringstream s;
    if (opt.cutoff_hz > 0) {
      s << "parallel filtering: measured and model torques through the same zero-phase Butterworth low-pass (order "
        << opt.order << ", forward and backward), cut-off " << opt.cutoff_hz << " Hz, then every " << step
        << " samples kept; ";
      if (rec.has_velocity()) {
        s << "angles and velocities ";
        if (state_filter.sections.empty()) s << "unfiltered; ";
        else s << "through the same filter at " << opt.state_cutoff_hz << " Hz; ";
      }
    } else {
      s << "no filtering; ";
    }
    if (!rec.has_velocity()) {
      s << "positions only: angles through the zero-phase Butterworth low-pass at " << position_cutoff
        << " Hz, velocities by central differences and accelerations by the second difference";
      if (rec.resolution > 0) {
        // White quantization noise q^2 / 12 over [0, rate / 2], band-limited to
        // f_c and differentiated twice: (2 pi)^4 q^2 / 12 f_c^5 / (5 rate / 2).
        const double var = std::pow(2.0 * M_PI, 4) * rec.resolution * rec.resolution / 12.0 *
                           std::pow(position_cutoff, 5) / (2.5 * rate);
        s << " (the encoder's step of " << rec.resolution << " rad leaves about " << std::sqrt(var)
          << " rad/s^2 of noise on the accelerations)";
      }
    } else {
      s << (rec.has_acceleration() ? "accelerations from the log" : "accelerations by central differences of the velocities");
    }
    s << "; torque timing " << TorqueTimingName(timing);
    if (timing == TorqueTiming::kZeroOrderHold && opt.torque_hold_s > 0) s << " (held " << opt.torque_hold_s << " s)";
    s << "; ";
    if (cut > 0) s << cut << " samples (" << cut * h << " s, the angles' filter) cut and ";
    s << trim << " samples (" << trim * h << " s) trimmed at each end";
    return s.str();
  }
};

// One segment on a constant step, as Prepare: filtered states and torque,
// the fitted rows. `resampled`: its stamps were a logger's (torque timing).
PreparedData PrepareRegular(const Recording& rec, const PreprocessOptions& opt, bool resampled) {
  const int n = rec.num_samples(), joints = rec.num_joints();
  const double h = rec.period(), rate = 1.0 / h;
  const bool filtered = opt.cutoff_hz > 0;
  PreparedData d;
  d.torque_filter = MakeFilter(opt, opt.cutoff_hz, rate, "cutoff_hz");
  const ZeroPhaseFilter state_filter = MakeFilter(opt, filtered ? opt.state_cutoff_hz : 0.0, rate, "state_cutoff_hz");
  const double position_cutoff = PositionCutoff(opt, rate);
  const ZeroPhaseFilter position_filter =
      rec.has_velocity() ? ZeroPhaseFilter{} : MakeFilter(opt, position_cutoff, rate, "position_cutoff_hz");
  const int trim = opt.trim_s >= 0 ? static_cast<int>(std::lround(opt.trim_s * rate))
                                   : (filtered ? static_cast<int>(std::lround(rate / opt.cutoff_hz)) : 1);
  TorqueTiming timing = opt.torque_timing;
  if (timing == TorqueTiming::kAuto) {
    // A logger's stamps (resampled) sample the torque where they fall.
    timing = rec.has_acceleration() || resampled ? TorqueTiming::kInstant : TorqueTiming::kZeroOrderHold;
  }

  d.step = h;
  Eigen::MatrixXd theta, dtheta, ddtheta;
  PrepareStates(rec, state_filter, position_filter, &theta, &dtheta, &ddtheta);
  // Positions only: the low-pass of the angles bends their curvature near the
  // segment's ends (the padding), so its span is cut before the torque filter
  // sees the states; F would spread the model's error there into the fit.
  const int cut = rec.has_velocity() ? 0 : std::min(position_filter.pad, (n - 3) / 2);
  const int m = n - 2 * cut;
  d.t.assign(rec.t.begin() + cut, rec.t.begin() + cut + m);
  d.theta = theta.middleRows(cut, m);
  d.dtheta = dtheta.middleRows(cut, m);
  d.ddtheta = ddtheta.middleRows(cut, m);
  d.tau_filtered.resize(m, joints);
  for (int i = 0; i < joints; ++i) {
    d.tau_filtered.col(i) = d.torque_filter.Apply(AlignTorque(rec.tau.col(i).segment(cut, m), timing, opt.torque_hold_s, h));
  }
  const int step = opt.decimation > 0 ? opt.decimation
                                      : (filtered ? std::max(1, static_cast<int>(rate / (10.0 * opt.cutoff_hz))) : 1);
  for (int k = trim; k < m - trim; k += step) d.rows.push_back(k);
  for (int k = 0; k < m; ++k) d.lines.push_back(rec.line(cut + k));
  d.description = Preparation{rec, opt, state_filter, position_cutoff, timing, step, cut, trim}.Describe();
  return d;
}

// Samples [first, end) of rec.
Recording Slice(const Recording& rec, int first, int end) {
  Recording r;
  const int n = end - first;
  r.t.assign(rec.t.begin() + first, rec.t.begin() + end);
  r.theta = rec.theta.middleRows(first, n);
  if (rec.has_velocity()) r.dtheta = rec.dtheta.middleRows(first, n);
  r.tau = rec.tau.middleRows(first, n);
  if (rec.has_acceleration()) r.ddtheta = rec.ddtheta.middleRows(first, n);
  r.resolution = rec.resolution;
  for (int k = first; k < end; ++k) r.lines.push_back(rec.line(k));
  return r;
}

// rec on the step h from its first stamp: angles, velocities and
// accelerations by the cubic through the four samples nearest each new
// instant (three or two near the ends of a short log), torques linearly;
// each new sample takes the line of the log's sample before it.
Recording Resample(const Recording& rec, double h) {
  const int n = rec.num_samples();
  const int m = static_cast<int>(std::floor((rec.t.back() - rec.t.front()) / h + 1e-9)) + 1;
  Recording r;
  r.resolution = rec.resolution;
  r.theta.resize(m, rec.num_joints());
  if (rec.has_velocity()) r.dtheta.resize(m, rec.num_joints());
  if (rec.has_acceleration()) r.ddtheta.resize(m, rec.num_joints());
  r.tau.resize(m, rec.num_joints());
  int i = 0;  // rec.t[i] <= t < rec.t[i + 1]
  for (int j = 0; j < m; ++j) {
    const double t = rec.t.front() + j * h;
    while (i + 2 < n && rec.t[i + 1] <= t) ++i;
    r.t.push_back(t);
    r.lines.push_back(rec.line(i));
    const int width = std::min(4, n);
    const int a = std::clamp(i - 1, 0, n - width);
    double w[4];
    for (int p = 0; p < width; ++p) {  // Lagrange weights
      w[p] = 1.0;
      for (int q = 0; q < width; ++q) {
        if (q != p) w[p] *= (t - rec.t[a + q]) / (rec.t[a + p] - rec.t[a + q]);
      }
    }
    auto cubic = [&](const Eigen::MatrixXd& x, Eigen::MatrixXd* out) {
      for (Eigen::Index c = 0; c < x.cols(); ++c) {
        double v = 0.0;
        for (int p = 0; p < width; ++p) v += w[p] * x(a + p, c);
        (*out)(j, c) = v;
      }
    };
    cubic(rec.theta, &r.theta);
    if (rec.has_velocity()) cubic(rec.dtheta, &r.dtheta);
    if (rec.has_acceleration()) cubic(rec.ddtheta, &r.ddtheta);
    const double u = std::clamp((t - rec.t[i]) / (rec.t[i + 1] - rec.t[i]), 0.0, 1.0);
    r.tau.row(j) = (1.0 - u) * rec.tau.row(i) + u * rec.tau.row(i + 1);
  }
  return r;
}

}  // namespace

Eigen::VectorXd PreparedData::FilterTorque(const Eigen::VectorXd& x) const {
  if (segments.size() <= 1) return torque_filter.Apply(x);
  Eigen::VectorXd y(x.size());
  for (const LogSegment& g : segments) {
    if (g.samples > 0) y.segment(g.begin, g.samples) = torque_filter.Apply(x.segment(g.begin, g.samples));
  }
  return y;
}

std::vector<RegularSegment> RegularSegments(const Recording& rec, double gap_factor, std::vector<TimeGap>* gaps) {
  const int n = rec.num_samples();
  const double h = rec.median_step();
  // Steps above 1.5 nominal ones are gaps; above gap_factor, splits.
  std::vector<int> starts{0};
  for (int k = 1; k < n; ++k) {
    const double step = rec.t[k] - rec.t[k - 1];
    if (step > 1.5 * h) {
      const bool split = step > gap_factor * h;
      if (gaps) gaps->push_back({rec.t[k - 1], step, split});
      if (split) starts.push_back(k);
    }
  }
  starts.push_back(n);
  const int num_segments = static_cast<int>(starts.size()) - 1;
  std::vector<RegularSegment> out(num_segments);
  for (int g = 0; g < num_segments; ++g) {
    LogSegment& seg = out[g].info;
    seg.t_begin = rec.t[starts[g]];
    seg.t_end = rec.t[starts[g + 1] - 1];
    seg.raw_samples = starts[g + 1] - starts[g];
    out[g].rec = num_segments == 1 ? rec : Slice(rec, starts[g], starts[g + 1]);
    seg.resampled = out[g].rec.num_samples() > 1 && !out[g].rec.regular();
    if (seg.resampled) out[g].rec = Resample(out[g].rec, h);
  }
  return out;
}

namespace {

// What a segment on a constant step needs before it is prepared: its rate,
// the samples trimmed at each end, and its least number of samples,
// max(MinimumSamples, 2 trim + 3) + 2 cut with cut the positions-only span
// of the angles' filter, ceil(3 rate / f_pos) (as PrepareRegular's).
struct SegmentNeeds {
  double rate;
  int trim;
  int samples;
};
SegmentNeeds CalcSegmentNeeds(const Recording& part, const PreprocessOptions& opt, double h) {
  const int m = part.num_samples();
  const double rate = m > 1 ? 1.0 / part.period() : 1.0 / h;
  const int trim = opt.trim_s >= 0 ? static_cast<int>(std::lround(opt.trim_s * rate))
                                   : (opt.cutoff_hz > 0 ? static_cast<int>(std::lround(rate / opt.cutoff_hz)) : 1);
  const double pc = part.has_velocity() ? 0.0 : PositionCutoff(opt, rate);
  const int cut = pc > 0 ? static_cast<int>(std::ceil(3.0 * rate / pc)) : 0;  // as PrepareRegular's
  const int need = std::max(MinimumSamples(opt, rate), 2 * trim + 3) + 2 * cut;
  return {rate, trim, need};
}

// Why a segment of m samples is too short for the preprocessing (`several`:
// the log has more than one segment).
std::string DescribeShortSegment(int m, const SegmentNeeds& need, const PreprocessOptions& opt, bool several) {
  std::ostringstream s;
  s << (several ? "a segment of the log has " : "the log has ") << m << " samples (" << (m - 1) / need.rate
    << " s), fewer than the " << need.samples << " the preprocessing needs";
  if (opt.cutoff_hz > 0) {
    s << " (the " << opt.cutoff_hz << " Hz zero-phase filter spans " << static_cast<int>(std::ceil(3.0 * need.rate / opt.cutoff_hz))
      << " samples, and " << need.trim << " are trimmed at each end)";
  }
  return s.str();
}

// The prepared segments one after the other, copied once (one segment:
// moved): the first's filter, step and description, the states, torques,
// stamps and lines of all, and their fitted rows offset by where each
// segment begins. `total`: the samples of all.
PreparedData JoinSegments(std::vector<PreparedData>* pieces, int total) {
  if (pieces->size() == 1) return std::move((*pieces)[0]);
  PreparedData d = (*pieces)[0];
  const int joints = (*pieces)[0].theta.cols();
  for (Eigen::MatrixXd* m : {&d.theta, &d.dtheta, &d.ddtheta, &d.tau_filtered}) m->resize(total, joints);
  d.t.clear();
  d.lines.clear();
  d.rows.clear();
  int begin = 0;
  for (const PreparedData& piece : *pieces) {
    const int m = piece.num_samples();
    for (int r : piece.rows) d.rows.push_back(r + begin);
    d.t.insert(d.t.end(), piece.t.begin(), piece.t.end());
    d.lines.insert(d.lines.end(), piece.lines.begin(), piece.lines.end());
    d.theta.middleRows(begin, m) = piece.theta;
    d.dtheta.middleRows(begin, m) = piece.dtheta;
    d.ddtheta.middleRows(begin, m) = piece.ddtheta;
    d.tau_filtered.middleRows(begin, m) = piece.tau_filtered;
    begin += m;
  }
  return d;
}

// The time stamps in words, for a log with gaps, several segments or
// resampled stamps: the nominal step h, the gaps (splitting or bridged),
// the segments used and those resampled.
std::string DescribeTime(const PreparedData& d, double h, int num_segments) {
  int used = 0, resampled = 0, splits = 0;
  for (const LogSegment& g : d.segments) {
    used += g.samples > 0;
    resampled += g.resampled && g.samples > 0;
  }
  for (const TimeGap& g : d.gaps) splits += g.split;
  std::ostringstream s;
  s << "; time: nominal step " << h << " s, " << d.gaps.size() << " gaps (" << splits << " splitting the log, "
    << d.gaps.size() - splits << " bridged), " << used << " of " << num_segments << " segments used, " << resampled
    << " resampled from their time stamps";
  return s.str();
}

}  // namespace

// The driver: the log's regular segments (RegularSegments), each long
// enough one prepared on its own (PrepareRegular), the others listed
// unused, then the pieces joined and the time stamps described.
PreparedData Prepare(const Recording& rec, const PreprocessOptions& opt) {
  opt.Validate();
  const double h = rec.median_step();
  std::vector<TimeGap> gaps;
  std::vector<RegularSegment> parts = RegularSegments(rec, opt.gap_factor, &gaps);
  std::string first_error;
  std::vector<LogSegment> segments;
  std::vector<PreparedData> pieces;
  int total = 0;
  const int num_segments = static_cast<int>(parts.size());
  for (int g = 0; g < num_segments; ++g) {
    LogSegment seg = parts[g].info;
    const Recording& part = parts[g].rec;
    const int m = part.num_samples();
    const SegmentNeeds need = CalcSegmentNeeds(part, opt, h);
    if (m < need.samples) {
      // Too short: listed, not used; the first one's shortfall is the error when none is long enough.
      if (first_error.empty()) first_error = DescribeShortSegment(m, need, opt, num_segments > 1);
      segments.push_back(seg);
      continue;
    }
    pieces.push_back(PrepareRegular(part, opt, seg.resampled));
    seg.begin = total;
    seg.samples = pieces.back().num_samples();
    total += seg.samples;
    segments.push_back(seg);
  }
  if (pieces.empty()) throw RecordingError("t", 0, first_error);
  PreparedData d = JoinSegments(&pieces, total);
  d.segments = std::move(segments);
  d.gaps = std::move(gaps);
  if (num_segments > 1 || !d.gaps.empty() || d.segments[0].resampled) d.description += DescribeTime(d, h, num_segments);
  return d;
}

}  // namespace fassmc::identification
