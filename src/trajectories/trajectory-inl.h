#pragma once

#include <cmath>

namespace fassmc {

template <typename T>
TaskReference<T> EvalTrajectory(const TrajectoryOptions& opt, const T& t) {
  using std::cos;
  using std::sin;
  const int n = opt.num_task;
  TaskReference<T> r;
  r.X.setZero(n);
  r.dX.setZero(n);
  r.ddX.setZero(n);
  switch (opt.type) {
    case TrajectoryType::kCircle: {
      // x = x_c + R cos(w t + a0), y = y_c + R sin(w t + a0); other coordinates held.
      const T w = T(2.0 * M_PI / opt.period);
      const T a = w * t + T(opt.start_angle_deg * M_PI / 180.0);
      const T R = T(opt.radius);
      const T c = cos(a), s = sin(a);
      for (int j = 0; j < n; ++j) r.X[j] = T(opt.center[j]);
      r.X[0] += R * c;
      r.X[1] += R * s;
      r.dX[0] = -R * w * s;
      r.dX[1] = R * w * c;
      r.ddX[0] = -R * w * w * c;
      r.ddX[1] = -R * w * w * s;
      break;
    }
    case TrajectoryType::kQuintic: {
      // s(u) = 10 u^3 - 15 u^4 + 6 u^5, u = (t - t0) / T_m clamped to [0, 1].
      const T Tm = T(opt.move_time);
      T u = (t - T(opt.start_time)) / Tm;
      const bool moving = u > T(0) && u < T(1);
      if (!(u > T(0))) u = T(0);
      if (!(u < T(1))) u = T(1);
      const T u2 = u * u, u3 = u2 * u;
      const T s = u3 * (T(10) - T(15) * u + T(6) * u2);
      const T ds = moving ? T(30) * u2 * (T(1) - u) * (T(1) - u) / Tm : T(0);
      const T dds = moving ? T(60) * u * (T(1) - u) * (T(1) - T(2) * u) / (Tm * Tm) : T(0);
      for (int j = 0; j < n; ++j) {
        const T d = T(opt.end[j] - opt.start[j]);
        r.X[j] = T(opt.start[j]) + d * s;
        r.dX[j] = d * ds;
        r.ddX[j] = d * dds;
      }
      break;
    }
    case TrajectoryType::kSines: {
      for (int j = 0; j < n; ++j) r.X[j] = T(opt.center[j]);
      for (const SineComponent& c : opt.components) {
        const T w = T(2.0 * M_PI * c.frequency_hz);
        for (int j = 0; j < n; ++j) {
          const T ph = T(c.phase_deg.empty() ? 0.0 : c.phase_deg[j] * M_PI / 180.0);
          const T a = T(c.amplitude[j]);
          const T arg = w * t + ph;
          r.X[j] += a * sin(arg);
          r.dX[j] += a * w * cos(arg);
          r.ddX[j] -= a * w * w * sin(arg);
        }
      }
      break;
    }
  }
  return r;
}

}  // namespace fassmc
