#include "trajectories/trajectory.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace fassmc {
namespace {

void RequireSize(const std::string& field, const std::vector<double>& v, int n) {
  if (static_cast<int>(v.size()) != n) {
    std::ostringstream os;
    os << field << ": expected " << n << " numbers (one per task coordinate), got " << v.size();
    throw std::invalid_argument(os.str());
  }
  for (double x : v) {
    if (!std::isfinite(x)) throw std::invalid_argument(field + ": expected finite numbers");
  }
}

void RequirePositive(const std::string& field, double v) {
  if (!(std::isfinite(v) && v > 0)) {
    std::ostringstream os;
    os << field << ": expected a positive number, got " << v;
    throw std::invalid_argument(os.str());
  }
}

}  // namespace

const char* TrajectoryTypeName(TrajectoryType t) {
  switch (t) {
    case TrajectoryType::kCircle: return "circle";
    case TrajectoryType::kQuintic: return "quintic";
    case TrajectoryType::kSines: return "sines";
  }
  return "?";
}

void TrajectoryOptions::Validate() const {
  if (num_task < 2 || num_task > 6) throw std::invalid_argument("num_task: expected 2 to 6");
  switch (type) {
    case TrajectoryType::kCircle:
      RequireSize("center", center, num_task);
      RequirePositive("radius", radius);
      RequirePositive("period", period);
      if (!std::isfinite(start_angle_deg)) throw std::invalid_argument("start_angle_deg: expected a finite angle");
      break;
    case TrajectoryType::kQuintic:
      RequireSize("start", start, num_task);
      RequireSize("end", end, num_task);
      RequirePositive("move_time", move_time);
      if (!(std::isfinite(start_time) && start_time >= 0)) throw std::invalid_argument("start_time: expected a non-negative time [s]");
      break;
    case TrajectoryType::kSines:
      RequireSize("center", center, num_task);
      if (components.empty()) throw std::invalid_argument("components: expected at least one sine component");
      for (size_t k = 0; k < components.size(); ++k) {
        const std::string f = "components[" + std::to_string(k) + "].";
        RequireSize(f + "amplitude", components[k].amplitude, num_task);
        if (!components[k].phase_deg.empty()) RequireSize(f + "phase_deg", components[k].phase_deg, num_task);
        RequirePositive(f + "frequency_hz", components[k].frequency_hz);
      }
      if (!(std::isfinite(ramp_time) && ramp_time >= 0)) {
        throw std::invalid_argument("ramp_time: expected a non-negative time [s] (0: no fade-in)");
      }
      break;
  }
}

void ResolveTrajectory(const std::vector<double>& home_pose, TrajectoryOptions* opt) {
  opt->num_task = static_cast<int>(home_pose.size());
  if (opt->center.empty()) opt->center = home_pose;
}

template TaskReference<double> EvalTrajectory<double>(const TrajectoryOptions&, const double&);

}  // namespace fassmc
