#include "io/identification_io.h"

#include "io/csv.h"

namespace fassmc {

using identification::IdentifyOptions;
using identification::Recording;

ConfigError LogError(const std::string& path, const identification::RecordingError& e) {
  if (e.row() <= 0) return ConfigError(path, "", e.field() + ": " + e.complaint());
  return ConfigError(path, "", e.field() + ": row " + std::to_string(e.row() + 1) + ": " + e.complaint());
}

Recording ReadRecording(const std::string& path, int num_joints) {
  const CsvTable csv = ReadCsv(path);
  auto name = [](const char* base, int i) { return std::string(base) + std::to_string(i + 1); };
  // The number of joints the log has, from its theta columns.
  int log_joints = 0;
  while (csv.HasColumn(name("theta", log_joints))) ++log_joints;
  if (log_joints == 0) {
    throw ConfigError(path, "", "missing column \"theta1\" (a log has t, theta1..n, dtheta1..n, tau1..n)");
  }
  if (log_joints != num_joints) {
    throw ConfigError(path, "", "the log has " + std::to_string(log_joints) + " joints (theta1..theta" +
                                    std::to_string(log_joints) + "), the robot has " + std::to_string(num_joints));
  }
  Recording rec;
  const int n = static_cast<int>(csv.rows.size());
  const bool with_acc = csv.HasColumn("ddtheta1");
  rec.theta.resize(n, num_joints);
  rec.dtheta.resize(n, num_joints);
  rec.tau.resize(n, num_joints);
  if (with_acc) rec.ddtheta.resize(n, num_joints);
  const int ct = csv.Column("t");
  std::vector<int> c_th, c_dth, c_tau, c_acc;
  for (int i = 0; i < num_joints; ++i) {
    c_th.push_back(csv.Column(name("theta", i)));
    c_dth.push_back(csv.Column(name("dtheta", i)));
    c_tau.push_back(csv.Column(name("tau", i)));
    if (with_acc) c_acc.push_back(csv.Column(name("ddtheta", i)));
  }
  for (int k = 0; k < n; ++k) {
    const auto& row = csv.rows[k];
    rec.t.push_back(row[ct]);
    for (int i = 0; i < num_joints; ++i) {
      rec.theta(k, i) = row[c_th[i]];
      rec.dtheta(k, i) = row[c_dth[i]];
      rec.tau(k, i) = row[c_tau[i]];
      if (with_acc) rec.ddtheta(k, i) = row[c_acc[i]];
    }
  }
  try {
    identification::ValidateRecording(rec);
  } catch (const identification::RecordingError& e) {
    throw LogError(path, e);
  }
  return rec;
}

IdentifyOptions ReadIdentifyConfig(const std::string& path) {
  JsonReader top(ReadJsonFile(path).json, path, "");
  top.Accept("description");
  IdentifyOptions o;
  ReadFields(top, &o);
  top.Checked("", [&] { o.Validate(); });
  return o;
}

nlohmann::json IdentifyOptionsToJson(const IdentifyOptions& o) {
  IdentifyOptions used = o;
  if (used.free.empty()) used.free = DynamicParamNames();
  if (used.priority.empty()) used.priority = identification::DefaultPriority();
  return WriteFields(used);
}

}  // namespace fassmc
