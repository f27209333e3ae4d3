#include "io/run_record.h"

#include <cmath>

#include "common/version.h"
#include "io/json_archive.h"

namespace fassmc {
namespace {

// The units of the fields a struct declares with one, of those it writes
// (an empty list is not written, and has no unit listed).
struct UnitCollector {
  std::map<std::string, std::string>* units;
  template <typename V>
  void Visit(const Field<V>& f) {
    if (!f.unit) return;
    if constexpr (IsSerializableVector<V>::value) {
      if (f.value->empty() && !f.always) return;
    }
    (*units)[f.name] = f.unit;
  }
  template <typename F>
  void Group(const char*, const char*, F&& body) {
    body(this);
  }
};

ErrorStatsRecord Stats(const ErrorStats& s) { return {s.rms, s.max}; }

std::map<std::string, ErrorStatsRecord> ByName(const std::vector<std::string>& names,
                                               const std::vector<ErrorStats>& stats) {
  std::map<std::string, ErrorStatsRecord> out;
  for (size_t i = 0; i < stats.size(); ++i) out[names[i]] = Stats(stats[i]);
  return out;
}

}  // namespace

MetricsRecord MakeMetricsRecord(const TrackingMetrics& m) {
  MetricsRecord r;
  r.joint_error_rad = ByName(m.joint_names, m.joint);
  r.task_error = ByName(m.task_names, m.task);
  r.planar_error_m = Stats(m.planar);
  r.planar_error_after_m = Stats(m.planar_after);
  r.planar_error_after_s = m.after_time;
  r.sync_error_rms_rad = m.sync_rms;
  if (m.settling_time >= 0) r.settling_time_s = m.settling_time;
  r.settling_band_m = m.settling_band;
  r.control_energy = m.control_energy;
  r.chattering_index = m.chattering_index;
  r.peak_torque_nm = m.peak_torque;
  if (m.final_W_norm >= 0) r.final_W_norm = m.final_W_norm;
  for (const auto& c : m.payload_changes) r.payload_changes.push_back({c.t, c.mass});
  r.samples = m.num_samples;
  r.duration_s = m.duration;
  r.space_dim = m.space_dim;
  UnitCollector units{&r.units};
  r.Serialize(&units);
  return r;
}

Provenance ThisBuild() { return {kVersion, kGitCommit}; }

RunInfo MakeRunInfo(const std::string& robot, const char* integrator, double wall_time) {
  return {robot, integrator, wall_time, ThisBuild()};
}

RecordingFormatFile MakeRecordingFormat(const RecordingOptions& opt, int num_joints) {
  auto columns = [&](const char* prefix) {
    std::vector<std::string> c;
    for (int i = 0; i < num_joints; ++i) c.push_back(prefix + std::to_string(i + 1));
    return c;
  };
  // Counts to radians, from the encoder offset; currents to torques.
  const double scale = opt.counts_per_rev > 0 ? 2.0 * M_PI / opt.counts_per_rev : 1.0;
  RecordingFormatFile f;
  identification::LogFormat& log = f.log;
  log.time.column = "stamp";
  log.time.scale = opt.time_unit;
  log.theta = {columns("enc"), {scale}, opt.encoder_offset};
  log.dtheta.reset();
  log.tau.columns = columns("cur");
  log.tau.scale = opt.torque_constant;
  if (opt.counts_per_rev > 0) log.resolution = scale;
  return f;
}

RunOutcome MakeRunOutcome(const TrackingMetrics& m, SimStatus status) {
  return {MakeMetricsRecord(m), SimStatusName(status)};
}

}  // namespace fassmc
