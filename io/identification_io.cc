#include "io/identification_io.h"

#include <cctype>
#include <cmath>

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
  for (const auto& [b, c] : f->Channels()) {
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

IdentifyOptions ReadIdentifyConfig(const std::string& path, const std::vector<std::string>& names) {
  JsonReader top(ReadConfigFile(path).json, path, "");
  top.Accept("description");
  IdentifyOptions o;
  if (!names.empty()) o.set_parameter_names(names);
  ReadFields(top, &o);
  top.Checked("", [&] { o.Validate(); });
  return o;
}

IdentifyOptions ResolvedIdentifyOptions(const IdentifyOptions& o) {
  IdentifyOptions used = o;
  if (used.free.empty()) used.free = o.parameter_names();
  if (used.priority.empty()) used.priority = identification::DefaultPriority(o.parameter_names());
  return used;
}

namespace {

namespace id = identification;

std::optional<double> Defined(double v) { return v >= 0 ? std::optional<double>(v) : std::nullopt; }

IdentifiabilityRecord MakeIdentifiability(const id::Identifiability& a) {
  IdentifiabilityRecord r;
  r.free = a.free;
  r.rank = a.rank;
  if (std::isfinite(a.condition)) r.condition_number = a.condition;
  r.singular_values = a.singular_values;
  r.identified = a.base;
  r.not_identifiable = a.dependent;
  return r;
}

PreprocessingRecord MakePreprocessing(const id::IdentifyResult& res) {
  PreprocessingRecord r{res.preprocessing, res.nominal_step, {}, {}};
  for (const id::LogSegment& g : res.segments) {
    r.segments.push_back({g.t_begin, g.t_end, g.raw_samples, g.samples, g.resampled, g.samples > 0});
  }
  for (const id::TimeGap& g : res.gaps) r.gaps.push_back({g.t, g.duration, g.split ? "split" : "bridged"});
  return r;
}

LogRecord MakeLog(const id::Recording& rec, const std::string& file, int fitted) {
  return {file, rec.num_samples(), 1.0 / rec.median_step(), rec.t.back() - rec.t.front(), rec.has_velocity(),
          rec.has_acceleration(), fitted};
}

std::map<std::string, ParameterRecord> MakeParameters(const std::vector<id::ParameterResult>& params) {
  std::map<std::string, ParameterRecord> out;
  for (const auto& p : params) {
    ParameterRecord& r = out[p.name];
    r.value = p.value;
    r.initial = p.initial;
    r.std_error = Defined(p.std_error);
    if (p.std_error >= 0 && p.value != 0) r.relative_std_error = p.std_error / std::abs(p.value);
    r.status = p.status;
    r.note = p.note;
  }
  return out;
}

std::vector<BaseParameterRecord> MakeBaseParameters(const std::vector<id::BaseParameter>& base) {
  std::vector<BaseParameterRecord> out;
  for (const auto& b : base) {
    BaseParameterRecord r{b.name, b.Formula(), {}, b.value, Defined(b.std_error)};
    for (const auto& [n, c] : b.terms) r.terms[n] = c;
    out.push_back(r);
  }
  return out;
}

DriveGainsRecord MakeDriveGains(const id::IdentifyOptions& opt, const id::IdentifyResult& res,
                                const std::string& payload_log) {
  DriveGainsRecord r;
  r.gains = res.gains;
  for (double e : res.gain_std_errors) r.std_errors.push_back(Defined(e));
  r.payload_log = payload_log;
  r.payload_mass_kg = opt.drive_gains->payload_mass;
  r.payload_samples_fitted = res.payload_samples;
  r.scale_fixed_by = res.gain_scale;
  r.note = "the factor on each joint's torque as the log section reads it "
           "(true torque constant = gain x the section's scale)";
  return r;
}

SolverRecord MakeSolver(const id::IdentifyResult& res) {
  SolverRecord r{res.iterations, res.initial_cost, res.final_cost, res.termination, res.termination_message,
                 res.seconds, std::nullopt};
  if (res.method == id::Method::kOutputError) r.windows = res.num_windows;
  return r;
}

}  // namespace

TorqueFitRecord MakeTorqueFitRecord(const id::TorqueFit& f, const std::string& note, const std::string& log) {
  TorqueFitRecord r;
  r.rms_error_nm = f.rms_error;
  r.rms_torque_nm = f.rms_torque;
  for (size_t i = 0; i < f.rms_error.size(); ++i) {
    r.share_of_rms_torque.push_back(f.rms_torque[i] > 0 ? f.rms_error[i] / f.rms_torque[i] : 0.0);
  }
  r.r_squared = f.r_squared;
  r.samples = f.num_samples;
  r.log = log;
  r.note = note;
  return r;
}

IdentificationRecord MakeIdentificationRecord(const IdentifyOptions& opt, const id::IdentifyResult& res,
                                              const IdentifyInputs& in) {
  IdentificationRecord r;
  r.method = res.method;
  r.settings = ResolvedIdentifyOptions(opt);
  r.preprocessing = MakePreprocessing(res);
  r.robot_file = in.robot_file;
  r.log = MakeLog(*in.log, in.log_file, res.num_samples);
  r.parameters = MakeParameters(res.params);
  r.identifiability = {MakeIdentifiability(res.before), MakeIdentifiability(res.after), ""};
  r.base_parameters = MakeBaseParameters(res.base);
  if (opt.drive_gains) {
    r.drive_gains = MakeDriveGains(opt, res, in.payload_log);
    r.identifiability.drive_gains_scale = res.gain_scale;
  }
  r.fit = MakeTorqueFitRecord(res.fit, "filtered torques of the identification log, as fitted (see preprocessing)");
  r.solver = MakeSolver(res);
  r.warnings = res.warnings;
  r.interrupted = res.interrupted;
  r.build = ThisBuild();
  return r;
}

ExcitationFile MakeExcitationFile(const id::ExcitationOptions& opt, const id::ExcitationResult& res,
                                  const std::string& robot_file) {
  ExcitationFile f;
  f.description = "Excitation trajectory for identification, designed by fassmc excite: a sum of sines about "
                  "the home pose minimizing the condition number of the torque Jacobian";
  f.trajectory = res.trajectory;
  f.duration = opt.duration;
  ExcitationDesignRecord& d = f.design;
  d.condition_number = res.condition;
  d.initial_condition_number = res.initial_condition;
  d.identifiable = res.identifiability.base;
  d.not_identifiable = res.identifiability.dependent;
  d.rank = res.identifiability.rank;
  d.min_inverse_singularity = res.min_inverse;
  d.min_direct_singularity = res.min_direct;
  d.max_joint_speed_rad_s = res.max_joint_speed;
  d.evaluations = res.evaluations;
  d.seconds = res.seconds;
  d.stop = id::ExcitationStopName(res.stop_reason);
  d.harmonics = opt.harmonics;
  d.base_frequency_hz = opt.base_frequency_hz;
  d.limits = {opt.min_inverse, opt.min_direct, opt.max_joint_speed};
  f.robot_file = robot_file;
  f.build = ThisBuild();
  return f;
}

}  // namespace fassmc
