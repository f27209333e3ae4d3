#include "io/identification_io.h"

#include <cctype>
#include <map>

#include "io/csv.h"

namespace fassmc {

using identification::IdentifyOptions;
using identification::Recording;

ConfigError LogError(const std::string& path, const std::string& message) {
  // "row N" of the library counts data rows from 1; the file's count the header too.
  std::string what = message;
  const std::string key = ": row ";
  const size_t at = what.find(key);
  if (at != std::string::npos) {
    const size_t begin = at + key.size();
    size_t end = begin;
    while (end < what.size() && std::isdigit(static_cast<unsigned char>(what[end]))) ++end;
    if (end > begin) {
      const int row = std::stoi(what.substr(begin, end - begin));
      what = what.substr(0, begin) + std::to_string(row + 1) + what.substr(end);
    }
  }
  return ConfigError(path + ": " + what);
}

Recording ReadRecording(const std::string& path, int num_joints) {
  const CsvTable csv = ReadCsv(path);
  auto name = [](const char* base, int i) { return std::string(base) + std::to_string(i + 1); };
  // The number of joints the log has, from its theta columns.
  int log_joints = 0;
  while (csv.HasColumn(name("theta", log_joints))) ++log_joints;
  if (log_joints == 0) {
    throw ConfigError(path + ": missing column \"theta1\" (a log has t, theta1..n, dtheta1..n, tau1..n)");
  }
  if (log_joints != num_joints) {
    throw ConfigError(path + ": the log has " + std::to_string(log_joints) + " joints (theta1..theta" +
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
  } catch (const std::invalid_argument& e) {
    throw LogError(path, e.what());
  }
  return rec;
}

namespace {

identification::Method ReadMethod(JsonObject* obj) {
  const std::string m = obj->String("method", "equation_error");
  if (m == "equation_error") return identification::Method::kEquationError;
  if (m == "output_error") return identification::Method::kOutputError;
  obj->Fail("method", "expected \"equation_error\" or \"output_error\", got \"" + m + "\"");
}

identification::Loss ReadLoss(JsonObject* obj) {
  const std::string l = obj->String("loss", "none");
  for (auto v : {identification::Loss::kNone, identification::Loss::kHuber, identification::Loss::kCauchy,
                 identification::Loss::kSoftL1}) {
    if (l == identification::LossName(v)) return v;
  }
  obj->Fail("loss", "expected none, huber, cauchy or soft_l1, got \"" + l + "\"");
}

std::vector<std::string> ReadNames(JsonObject* obj, const std::string& key) {
  std::vector<std::string> out;
  if (!obj->Has(key)) return out;
  const nlohmann::json& j = obj->json().at(key);
  obj->Accept(key);
  if (!j.is_array()) obj->Fail(key, "expected an array of parameter names");
  for (const auto& e : j) {
    if (!e.is_string()) obj->Fail(key, "expected an array of parameter names");
    const std::string n = e.get<std::string>();
    bool known = false;
    for (const auto& d : DynamicParamNames()) known = known || d == n;
    if (!known) {
      std::string names;
      for (const auto& d : DynamicParamNames()) names += (names.empty() ? "" : ", ") + d;
      obj->Fail(key, "unknown parameter \"" + n + "\" (expected one of " + names + ")");
    }
    out.push_back(n);
  }
  return out;
}

}  // namespace

IdentifyOptions ReadIdentifyConfig(const std::string& path) {
  const nlohmann::json j = ReadJsonFile(path);
  JsonObject top(j, path, "");
  IdentifyOptions o;
  top.Accept("description");
  o.method = ReadMethod(&top);
  o.free = ReadNames(&top, "free");
  o.priority = ReadNames(&top, "priority");
  if (top.Has("bounds")) {
    JsonObject b = top.Object("bounds");
    for (const auto& n : DynamicParamNames()) {
      if (!b.Has(n)) continue;
      const std::vector<double> lu = b.Numbers(n, {});
      if (lu.size() != 2) b.Fail(n, "expected [lower, upper]");
      if (!(lu[0] <= lu[1])) b.Fail(n, "expected lower <= upper");
      o.bounds[n] = {lu[0], lu[1]};
    }
    b.Finish();
  }
  if (top.Has("prior_std")) {
    JsonObject b = top.Object("prior_std");
    for (const auto& n : DynamicParamNames()) {
      if (!b.Has(n)) continue;
      const double s = b.Number(n, 0.0);
      if (!(s > 0)) b.Fail(n, "expected a positive standard deviation");
      o.prior_std[n] = s;
    }
    b.Finish();
  }
  o.loss = ReadLoss(&top);
  o.loss_scale = top.Number("loss_scale", o.loss_scale);
  o.rank_tolerance = top.Number("rank_tolerance", o.rank_tolerance);
  o.max_iterations = top.Integer("max_iterations", o.max_iterations);
  o.threads = top.Integer("threads", o.threads);
  {
    JsonObject f = top.Object("filter");
    auto& p = o.preprocess;
    p.cutoff_hz = f.Number("cutoff_hz", p.cutoff_hz);
    p.state_cutoff_hz = f.Number("state_cutoff_hz", p.state_cutoff_hz);
    p.order = f.Integer("order", p.order);
    p.decimation = f.Integer("decimation", p.decimation);
    p.trim_s = f.Number("trim_s", p.trim_s);
    const std::string timing = f.String("torque_timing", "auto");
    if (timing == "auto") p.torque_timing = identification::TorqueTiming::kAuto;
    else if (timing == "zoh") p.torque_timing = identification::TorqueTiming::kZeroOrderHold;
    else if (timing == "instant") p.torque_timing = identification::TorqueTiming::kInstant;
    else f.Fail("torque_timing", "expected auto, zoh or instant, got \"" + timing + "\"");
    f.Finish();
  }
  {
    JsonObject e = top.Object("output_error");
    o.window_s = e.Number("window_s", o.window_s);
    o.theta_std = e.Number("theta_std", o.theta_std);
    o.dtheta_std = e.Number("dtheta_std", o.dtheta_std);
    o.continuity_weight = e.Number("continuity_weight", o.continuity_weight);
    e.Finish();
  }
  top.Finish();
  CheckUnder(top, [&] { o.Validate(); });
  return o;
}

nlohmann::json IdentifyOptionsToJson(const IdentifyOptions& o) {
  nlohmann::json j;
  j["method"] = identification::MethodName(o.method);
  j["free"] = o.free.empty() ? DynamicParamNames() : o.free;
  j["priority"] = o.priority.empty() ? identification::DefaultPriority() : o.priority;
  nlohmann::json b = nlohmann::json::object();
  for (const auto& [n, lu] : o.bounds) b[n] = {lu.first, lu.second};
  j["bounds"] = b;
  nlohmann::json ps = nlohmann::json::object();
  for (const auto& [n, s] : o.prior_std) ps[n] = s;
  j["prior_std"] = ps;
  j["loss"] = identification::LossName(o.loss);
  j["loss_scale"] = o.loss_scale;
  j["rank_tolerance"] = o.rank_tolerance;
  j["max_iterations"] = o.max_iterations;
  j["threads"] = o.threads;
  j["filter"] = {{"cutoff_hz", o.preprocess.cutoff_hz},
                 {"state_cutoff_hz", o.preprocess.state_cutoff_hz},
                 {"order", o.preprocess.order},
                 {"decimation", o.preprocess.decimation},
                 {"trim_s", o.preprocess.trim_s},
                 {"torque_timing", identification::TorqueTimingName(o.preprocess.torque_timing)}};
  j["output_error"] = {{"window_s", o.window_s},
                       {"theta_std", o.theta_std},
                       {"dtheta_std", o.dtheta_std},
                       {"continuity_weight", o.continuity_weight}};
  return j;
}

}  // namespace fassmc
