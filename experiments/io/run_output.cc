#include "io/run_output.h"

namespace fassmc {

nlohmann::json MetricsToJson(const TrackingMetrics& m) {
  auto stats = [](const ErrorStats& s) { return nlohmann::json{{"rms", s.rms}, {"max", s.max}}; };
  nlohmann::json j;
  nlohmann::json joints = nlohmann::json::object();
  for (size_t i = 0; i < m.joint.size(); ++i) joints[m.joint_names[i]] = stats(m.joint[i]);
  nlohmann::json task = nlohmann::json::object();
  for (size_t i = 0; i < m.task.size(); ++i) task[m.task_names[i]] = stats(m.task[i]);
  j["joint_error_rad"] = joints;
  j["task_error"] = task;
  j["planar_error_m"] = stats(m.planar);
  j["units"] = {{"joint_error_rad", "rad"}, {"task_error", "x, y in m; phi in rad"}, {"planar_error_m", "m"}};
  j["samples"] = m.num_samples;
  j["duration_s"] = m.duration;
  return j;
}

}  // namespace fassmc
