#pragma once

#include <cmath>

namespace fassmc {
namespace internal {

// The quintic smoothstep s(u) = 10 u^3 - 15 u^4 + 6 u^5 of u = (t - t0) / duration,
// clamped to [0, 1], and its first and second time derivatives (zero outside
// the move; at u = 0 and u = 1 both vanish, so the clamp is C2).
template <typename T>
void Smoothstep(const T& t, double t0, double duration, T* s, T* ds, T* dds) {
  const T Tm = T(duration);
  T u = (t - T(t0)) / Tm;
  const bool moving = u > T(0) && u < T(1);
  if (!(u > T(0))) u = T(0);
  if (!(u < T(1))) u = T(1);
  const T u2 = u * u, u3 = u2 * u;
  *s = u3 * (T(10) - T(15) * u + T(6) * u2);
  *ds = moving ? T(30) * u2 * (T(1) - u) * (T(1) - u) / Tm : T(0);
  *dds = moving ? T(60) * u * (T(1) - u) * (T(1) - T(2) * u) / (Tm * Tm) : T(0);
}

// The stages of EvalTrajectory, one per trajectory type. Each writes the
// pose and its derivatives into *r, whose X, dX, ddX hold opt.num_task zeros.

// The circle: x = x_c + R cos(w t + a0), y = y_c + R sin(w t + a0), w = 2 pi /
// period, the other coordinates held at the centre's; dX and ddX its exact
// derivatives, (-R w sin, R w cos) and -R w^2 (cos, sin).
template <typename T>
inline void CalcCircle(const TrajectoryOptions& opt, const T& t, TaskReference<T>* r) {
  using std::cos;
  using std::sin;
  const int n = opt.num_task;
  const T w = T(2.0 * M_PI / opt.period);
  const T a = w * t + T(opt.start_angle_deg * M_PI / 180.0);
  const T R = T(opt.radius);
  const T c = cos(a), s = sin(a);
  for (int j = 0; j < n; ++j) r->X[j] = T(opt.center[j]);
  r->X[0] += R * c;
  r->X[1] += R * s;
  r->dX[0] = -R * w * s;
  r->dX[1] = R * w * c;
  r->ddX[0] = -R * w * w * c;
  r->ddX[1] = -R * w * w * s;
}

// The quintic move: X = start + (end - start) s(u), dX = (end - start) s',
// ddX = (end - start) s'', with s(u) = 10 u^3 - 15 u^4 + 6 u^5 of
// u = (t - t0) / T_m clamped to [0, 1] (Smoothstep).
template <typename T>
inline void CalcQuintic(const TrajectoryOptions& opt, const T& t, TaskReference<T>* r) {
  const int n = opt.num_task;
  T s, ds, dds;
  Smoothstep(t, opt.start_time, opt.move_time, &s, &ds, &dds);
  for (int j = 0; j < n; ++j) {
    const T d = T(opt.end[j] - opt.start[j]);
    r->X[j] = T(opt.start[j]) + d * s;
    r->dX[j] = d * ds;
    r->ddX[j] = d * dds;
  }
}

// The waypoints: X = points[0] + sum_k (points[k+1] - points[k]) s((t - t_k) / durations[k]),
// t_k = start_time + sum_{j<k} (durations[j] - blend), the segments' displacements
// each scaled by its own smoothstep, added in the order of the segments.
template <typename T>
inline void CalcWaypoints(const TrajectoryOptions& opt, const T& t, TaskReference<T>* r) {
  const int n = opt.num_task;
  for (int j = 0; j < n; ++j) r->X[j] = T(opt.points[0][j]);
  double t0 = opt.start_time;
  for (size_t k = 0; k + 1 < opt.points.size(); ++k) {
    T s, ds, dds;
    Smoothstep(t, t0, opt.durations[k], &s, &ds, &dds);
    for (int j = 0; j < n; ++j) {
      const T d = T(opt.points[k + 1][j] - opt.points[k][j]);
      r->X[j] += d * s;
      r->dX[j] += d * ds;
      r->ddX[j] += d * dds;
    }
    t0 += opt.durations[k] - opt.blend;
  }
}

// The sum of sines S(t) = sum_c a_c sin(w_c t + ph_c), w_c = 2 pi f_c, and its
// derivatives in closed form, S' = sum a w cos(.), S'' = -sum a w^2 sin(.),
// into *sum (which holds zeros on entry), component by component.
template <typename T>
inline void CalcSineSum(const TrajectoryOptions& opt, const T& t, TaskReference<T>* sum) {
  using std::cos;
  using std::sin;
  const int n = opt.num_task;
  for (const SineComponent& c : opt.components) {
    const T w = T(2.0 * M_PI * c.frequency_hz);
    for (int j = 0; j < n; ++j) {
      const T ph = T(c.phase_deg.empty() ? 0.0 : c.phase_deg[j] * M_PI / 180.0);
      const T a = T(c.amplitude[j]);
      const T arg = w * t + ph;
      sum->X[j] += a * sin(arg);
      sum->dX[j] += a * w * cos(arg);
      sum->ddX[j] -= a * w * w * sin(arg);
    }
  }
}

// The sines: the sum S(t) (CalcSineSum), the fade-in envelope e(t) (the
// smoothstep over ramp_time, 1 without a ramp), then X = center + e S with
// the product rule: dX = e' S + e S', ddX = e'' S + 2 e' S' + e S''.
template <typename T>
inline void CalcSines(const TrajectoryOptions& opt, const T& t, TaskReference<T>* r) {
  const int n = opt.num_task;
  TaskReference<T> sum;
  sum.X.setZero(n);
  sum.dX.setZero(n);
  sum.ddX.setZero(n);
  CalcSineSum(opt, t, &sum);
  T e = T(1), de = T(0), dde = T(0);
  if (opt.ramp_time > 0) Smoothstep(t, 0.0, opt.ramp_time, &e, &de, &dde);
  for (int j = 0; j < n; ++j) {
    r->X[j] = T(opt.center[j]) + e * sum.X[j];
    r->dX[j] = de * sum.X[j] + e * sum.dX[j];
    r->ddX[j] = dde * sum.X[j] + T(2) * de * sum.dX[j] + e * sum.ddX[j];
  }
}

}  // namespace internal

// The reference at t: zeros of the task's size, then the stage of the type.
template <typename T>
TaskReference<T> EvalTrajectory(const TrajectoryOptions& opt, const T& t) {
  const int n = opt.num_task;
  TaskReference<T> r;
  r.X.setZero(n);
  r.dX.setZero(n);
  r.ddX.setZero(n);
  switch (opt.type) {
    case TrajectoryType::kCircle:
      internal::CalcCircle(opt, t, &r);
      break;
    case TrajectoryType::kQuintic:
      internal::CalcQuintic(opt, t, &r);
      break;
    case TrajectoryType::kWaypoints:
      internal::CalcWaypoints(opt, t, &r);
      break;
    case TrajectoryType::kSines:
      internal::CalcSines(opt, t, &r);
      break;
  }
  return r;
}

}  // namespace fassmc
