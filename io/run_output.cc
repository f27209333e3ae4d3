#include "io/run_output.h"

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "common/version.h"

namespace fassmc {

StreamedFile::StreamedFile(const std::string& path) : path_(path) {
  file_ = std::fopen(path.c_str(), "wb");
  if (!file_) throw std::runtime_error(path + ": cannot write (" + std::strerror(errno) + ")");
}

StreamedFile::~StreamedFile() {
  if (file_) std::fclose(file_);
}

void StreamedFile::Flush(bool all) {
  if (!file_ || (!all && buffer_.size() < (1u << 20))) return;
  if (std::fwrite(buffer_.data(), 1, buffer_.size(), file_) != buffer_.size()) {
    const std::string why = std::strerror(errno);
    std::fclose(file_);
    file_ = nullptr;
    throw std::runtime_error(path_ + ": write failed (" + why + ")");
  }
  buffer_.clear();
}

void StreamedFile::Close() {
  Flush(true);
  if (file_ && std::fclose(file_) != 0) {
    file_ = nullptr;
    throw std::runtime_error(path_ + ": write failed (" + std::strerror(errno) + ")");
  }
  file_ = nullptr;
}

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
  j["planar_error_after_m"] = stats(m.planar_after);
  j["planar_error_after_s"] = m.after_time;
  j["sync_error_rms_rad"] = m.sync_rms;
  j["settling_time_s"] = m.settling_time >= 0 ? nlohmann::json(m.settling_time) : nlohmann::json(nullptr);
  j["settling_band_m"] = m.settling_band;
  j["control_energy"] = m.control_energy;
  j["chattering_index"] = m.chattering_index;
  j["peak_torque_nm"] = m.peak_torque;
  if (m.final_W_norm >= 0) j["final_W_norm"] = m.final_W_norm;
  if (!m.payload_changes.empty()) {
    nlohmann::json changes = nlohmann::json::array();
    for (const auto& c : m.payload_changes) changes.push_back({{"t", c.t}, {"mass", c.mass}});
    j["payload_changes"] = changes;
  }
  const bool spatial = m.space_dim == 3;
  j["units"] = {{"joint_error_rad", "rad"},
                {"task_error", spatial ? "x, y, z in m" : "x, y in m; phi in rad"},
                {"planar_error_m", spatial ? "m, the position error of P in space (x, y, z)" : "m"},
                {"sync_error_rms_rad", "rad, eps_i = e_i - e_(i+1) with c_i = 1"},
                {"settling_time_s", "s until the planar error stays below settling_band_m (null: never)"},
                {"control_energy", "N^2 m^2 s, integral of |tau|^2"},
                {"chattering_index", "N m / s, total variation of tau per second, summed over joints"},
                {"peak_torque_nm", "N m"}};
  if (!m.payload_changes.empty()) {
    j["units"]["payload_changes"] = "t in s (the first sample that carries it), mass in kg (what the plant carries at P)";
  }
  j["samples"] = m.num_samples;
  j["duration_s"] = m.duration;
  return j;
}

void AddRunInfo(const std::string& robot, const char* integrator, double wall_time, nlohmann::json* j) {
  (*j)["robot"] = robot;
  (*j)["integrator"] = integrator;
  (*j)["wall_time_s"] = wall_time;
  (*j)["fassmc_version"] = kVersion;
  (*j)["git_commit"] = kGitCommit;
}

nlohmann::json RobotRecordingLogSection(const RecordingOptions& opt, int num_joints) {
  auto columns = [&](const char* prefix) {
    std::vector<std::string> c;
    for (int i = 0; i < num_joints; ++i) c.push_back(prefix + std::to_string(i + 1));
    return c;
  };
  const double scale = opt.counts_per_rev > 0 ? 2.0 * M_PI / opt.counts_per_rev : 1.0;
  nlohmann::json log = {{"time", {{"column", "stamp"}, {"scale", opt.time_unit}}},
                        {"theta", {{"columns", columns("enc")}, {"scale", scale}, {"offset", opt.encoder_offset}}},
                        {"dtheta", nullptr},
                        {"tau", {{"columns", columns("cur")}, {"scale", opt.torque_constant}}}};
  if (opt.counts_per_rev > 0) log["resolution"] = scale;
  return log;
}

}  // namespace fassmc
