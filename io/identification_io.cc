#include "io/identification_io.h"

#include <cctype>

#include "io/config_file.h"
#include "io/csv.h"

namespace fassmc {

using identification::IdentifyOptions;
using identification::Recording;

namespace {

std::string Name(const char* base, int i) { return std::string(base) + std::to_string(i + 1); }

// The log's columns of a channel: the format's, else base1..n.
std::vector<std::string> Columns(const identification::LogChannel& c, const char* base, int joints) {
  if (!c.columns.empty()) return c.columns;
  std::vector<std::string> out;
  for (int i = 0; i < joints; ++i) out.push_back(Name(base, i));
  return out;
}

// The log's own name of a recording column ("theta2" -> "enc2").
std::string LogColumn(const identification::LogFormat* f, const std::string& field) {
  if (!f) return field;
  if (field == "t") return f->time.column;
  const std::pair<const char*, const identification::LogChannel*> channels[] = {
      {"ddtheta", f->ddtheta ? &*f->ddtheta : nullptr},
      {"dtheta", f->dtheta ? &*f->dtheta : nullptr},
      {"theta", &f->theta},
      {"tau", &f->tau}};
  for (const auto& [base, c] : channels) {
    const std::string b = base;
    if (c && field.size() > b.size() && field.compare(0, b.size(), b) == 0 &&
        std::isdigit(static_cast<unsigned char>(field[b.size()]))) {
      const int i = std::stoi(field.substr(b.size())) - 1;
      if (i >= 0 && i < static_cast<int>(c->columns.size())) return c->columns[i];
      return field;
    }
  }
  return field;
}

}  // namespace

ConfigError LogError(const std::string& path, const identification::RecordingError& e,
                     const identification::LogFormat* format) {
  const std::string column = LogColumn(format, e.field());
  if (e.row() <= 0) return ConfigError(path, "", column + ": " + e.complaint());
  return ConfigError(path, "", column + ": row " + std::to_string(e.row()) + ": " + e.complaint());
}

Recording ReadRecording(const std::string& path, int num_joints, const identification::LogFormat* format) {
  const CsvTable csv = ReadCsv(path);
  identification::LogFormat f;
  if (format) {
    f = *format;
  } else {
    // The simulator's own columns: the number of joints from theta1..n.
    int log_joints = 0;
    while (csv.HasColumn(Name("theta", log_joints))) ++log_joints;
    if (log_joints == 0) {
      throw ConfigError(path, "", "missing column \"theta1\" (a log has t, theta1..n, dtheta1..n, tau1..n)");
    }
    if (log_joints != num_joints) {
      throw ConfigError(path, "", "the log has " + std::to_string(log_joints) + " joints (theta1..theta" +
                                      std::to_string(log_joints) + "), the robot has " + std::to_string(num_joints));
    }
    f.dtheta.emplace();
    if (csv.HasColumn("ddtheta1")) f.ddtheta.emplace();
  }
  const int n = static_cast<int>(csv.rows.size());
  Recording rec;
  rec.resolution = f.resolution;
  rec.lines = csv.lines;
  const int ct = csv.Column(f.time.column);
  rec.t.resize(n);
  for (int k = 0; k < n; ++k) rec.t[k] = f.time.scale * csv.rows[k][ct] + f.time.offset;
  // value_SI = scale * raw + offset, column by column.
  auto channel = [&](const identification::LogChannel& c, const char* base, Eigen::MatrixXd* out) {
    const std::vector<std::string> cols = Columns(c, base, num_joints);
    if (static_cast<int>(cols.size()) != num_joints) {
      throw ConfigError(path, "", std::string("the config maps ") + std::to_string(cols.size()) + " columns to " + base +
                                      ", the robot has " + std::to_string(num_joints) + " joints");
    }
    out->resize(n, num_joints);
    for (int i = 0; i < num_joints; ++i) {
      const int col = csv.Column(cols[i]);
      const double scale = c.scale.size() == 1 ? c.scale[0] : c.scale[i];
      const double offset = c.offset.size() == 1 ? c.offset[0] : c.offset[i];
      for (int k = 0; k < n; ++k) (*out)(k, i) = scale * csv.rows[k][col] + offset;
    }
  };
  channel(f.theta, "theta", &rec.theta);
  if (f.dtheta && (format == nullptr || !f.dtheta->columns.empty())) channel(*f.dtheta, "dtheta", &rec.dtheta);
  channel(f.tau, "tau", &rec.tau);
  if (f.ddtheta && (format == nullptr || !f.ddtheta->columns.empty())) channel(*f.ddtheta, "ddtheta", &rec.ddtheta);
  try {
    identification::ValidateRecording(rec);
  } catch (const identification::RecordingError& e) {
    throw LogError(path, e, format);
  }
  return rec;
}

IdentifyOptions ReadIdentifyConfig(const std::string& path) {
  JsonReader top(ReadConfigFile(path).json, path, "");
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
