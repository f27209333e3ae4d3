#include "trajectories/trajectory.h"


namespace fassmc {
void TrajectoryOptions::Validate() const {
  if (num_task < 2 || num_task > 6) throw FieldError("num_task", "expected 2 to 6");
  TrajectoryOptions copy = *this;
  CheckFields(&copy, FieldContext{0, num_task});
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

void ResolveTrajectory(const std::vector<double>& home_pose, TrajectoryOptions* opt) {
  opt->num_task = static_cast<int>(home_pose.size());
  if (opt->center.empty()) opt->center = home_pose;
  if (opt->type == TrajectoryType::kQuintic && opt->start.empty()) opt->start = home_pose;
  CheckFields(opt, FieldContext{0, opt->num_task});  // single numbers repeated per coordinate
}

template TaskReference<double> EvalTrajectory<double>(const TrajectoryOptions&, const double&);

}  // namespace fassmc
