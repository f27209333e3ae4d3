#include "trajectories/trajectory.h"

#include <string>


namespace fassmc {
void TrajectoryOptions::Validate() const {
  if (num_task < 2 || num_task > 6) throw FieldError("num_task", "expected 2 to 6");
  TrajectoryOptions copy = *this;
  CheckFields(&copy, FieldContext{0, num_task});
  if (type == TrajectoryType::kWaypoints) {
    ValidateWaypoints();
    return;
  }
  const std::vector<double>& pose = type == TrajectoryType::kQuintic ? start : center;
  if (static_cast<int>(pose.size()) != num_task) {
    throw FieldError(type == TrajectoryType::kQuintic ? "start" : "center",
                     "expected " + std::to_string(num_task) + " numbers (one per task coordinate), got " +
                         std::to_string(pose.size()));
  }
  if (type == TrajectoryType::kSines && components.empty()) {
    throw FieldError("components", "expected at least one sine component");
  }
}

void TrajectoryOptions::ValidateWaypoints() const {
  if (points.size() < 2) {
    throw FieldError("points", "expected at least two poses, got " + std::to_string(points.size()));
  }
  for (size_t k = 0; k < points.size(); ++k) {
    if (static_cast<int>(points[k].size()) != num_task) {
      throw FieldError("points[" + std::to_string(k) + "]", "expected " + std::to_string(num_task) +
                                                             " numbers (one per task coordinate), got " +
                                                             std::to_string(points[k].size()));
    }
  }
  if (durations.size() != points.size() - 1) {
    throw FieldError("durations", "expected " + std::to_string(points.size() - 1) +
                                      " times (one per segment between the points), got " +
                                      std::to_string(durations.size()));
  }
  for (double d : durations) {
    if (!(blend < d)) {
      throw FieldError("blend", "expected less than every segment's duration (" + std::to_string(d) + " s), got " +
                                    std::to_string(blend));
    }
  }
}

void ResolveTrajectory(const std::vector<double>& home_pose, TrajectoryOptions* opt) {
  opt->num_task = static_cast<int>(home_pose.size());
  if (opt->center.empty()) opt->center = home_pose;
  if (opt->type == TrajectoryType::kQuintic && opt->start.empty()) opt->start = home_pose;
  if (opt->type == TrajectoryType::kWaypoints && opt->durations.size() == 1 && opt->points.size() > 2) {
    opt->durations.assign(opt->points.size() - 1, opt->durations[0]);  // one time for every segment
  }
  CheckFields(opt, FieldContext{0, opt->num_task});  // single numbers repeated per coordinate
}

template TaskReference<double> EvalTrajectory<double>(const TrajectoryOptions&, const double&);

}  // namespace fassmc
