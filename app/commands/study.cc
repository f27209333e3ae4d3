// fassmc study and fassmc merge: Pareto fronts of every controller of a
// study file, each point tuned at an equal budget (multistarts, the best kept)
// and judged on held-out scenarios and Monte Carlo plants; the jobs run on
// local threads or MPI ranks (scheduler.h), or a share of them per process
// (--shard) for schedulers without MPI, assembled afterwards by merge.
//
// The study folder is written as it goes, every file atomically: one record
// per finished job (jobs/...), the gain set of every finished point
// (gains/<controller>/<point>.json), and at the end, or when stopped, the
// results (front.json, summary.md, fronts.{png,svg}, scaling.json). The
// results are a function of the records, so a resumed, merged or MPI run
// writes the same front.json as one uninterrupted run on threads.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>

#include "app/commands/commands.h"
#include "common/parallel.h"
#include "app/workflows/comparison.h"
#include "app/jobs/front.h"
#include "app/jobs/interrupt.h"
#include "io/figures.h"
#include "io/files.h"
#include "io/study_config.h"
#include "app/jobs/cluster_scope.h"
#include "app/jobs/scheduler.h"
#include "app/workflows/tune_run.h"
#include "app/workflows/validation.h"

namespace fassmc {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr int kCalibrationRepeats = 3;

// One point of a front: a controller tuned at one weight under one budget.
struct Point {
  int budget = 0, controller = 0, weight = 0;
  std::string name;  // <budget>-<k>, k from 1
  std::string id;    // <controller>/<name>
  bool mine = true;  // in this process's shard
};

// What each controller's evaluation costs, for the time budgets [s].
struct Calibration {
  std::map<std::string, double> seconds;  // by controller
  json ToJson(const Study& s) const {
    json j = {{"fassmc_study_calibration", 1}, {"study_sha256", s.sha256}, {"repeats", kCalibrationRepeats}};
    for (const auto& [name, t] : seconds) j["seconds_per_evaluation"][name] = t;
    return j;
  }
};

Calibration ReadCalibration(const std::string& path, const Study& s) {
  const JsonFile f = ReadJsonFile(path);
  JsonReader top(f.json, path, "");
  if (!f.json.is_object() || !top.Has("fassmc_study_calibration")) {
    top.Fail("fassmc_study_calibration", "missing: not a calibration written by fassmc study");
  }
  if (f.json.value("study_sha256", "") != s.sha256) {
    top.Fail("study_sha256", "the calibration is of another study file (or the file or --robot changed since)");
  }
  Calibration c;
  const json& t = f.json.value("seconds_per_evaluation", json::object());
  for (const StudyController& sc : s.controllers) {
    if (!t.contains(sc.name) || !t.at(sc.name).is_number() || !(t.at(sc.name).get<double>() > 0)) {
      top.Fail("seconds_per_evaluation." + sc.name, "expected the positive time of one evaluation [s]");
    }
    c.seconds[sc.name] = t.at(sc.name).get<double>();
  }
  return c;
}

// The evaluations each tuning of `controller` may spend under `budget`.
int Evaluations(const Study& s, const Calibration& cal, int budget, int controller) {
  const StudyBudget& b = s.budgets[budget];
  int n = b.evaluations > 0 ? b.evaluations : std::numeric_limits<int>::max();
  if (b.seconds > 0) {
    const double t = cal.seconds.at(s.controllers[controller].name);
    n = std::min(n, std::max(1, static_cast<int>(std::floor(b.seconds / t))));
  }
  return n;
}

// The shard of a process: "K/N", K from 1.
struct Shard {
  int k = 1, n = 1;
};
Shard ParseShard(const std::string& text) {
  Shard s;
  if (text.empty()) return s;
  char slash = 0;
  std::istringstream in(text);
  if (!(in >> s.k >> slash >> s.n) || slash != '/' || !in.eof() || s.n < 1 || s.n > 100000 || s.k < 1 || s.k > s.n) {
    throw ConfigError("--shard: expected K/N with 1 <= K <= N (the K-th of N shares of the points), got \"" + text + "\"");
  }
  return s;
}

std::vector<Point> PlanPoints(const Study& s, const Shard& shard) {
  std::vector<Point> points;
  for (size_t b = 0; b < s.budgets.size(); ++b) {
    for (size_t c = 0; c < s.controllers.size(); ++c) {
      for (size_t w = 0; w < s.weights.size(); ++w) {
        Point p;
        p.budget = static_cast<int>(b);
        p.controller = static_cast<int>(c);
        p.weight = static_cast<int>(w);
        p.name = s.budgets[b].name + "-" + std::to_string(w + 1);
        p.id = s.controllers[c].name + "/" + p.name;
        p.mine = static_cast<int>(points.size()) % shard.n == shard.k - 1;
        points.push_back(p);
      }
    }
  }
  return points;
}

// The jobs of the points: `starts` tunings each (priority 1), then the
// validation of the best (priority 0, so that finished points are judged
// first and a stopped study has whole points).
struct Plan {
  std::vector<Point> points;
  JobGraph graph;
  std::vector<int> point_of;   // per job
  std::vector<int> start_of;   // per job; -1: the validation
  std::vector<std::string> name;
  int Job(int point, int start, int starts) const { return point * (starts + 1) + (start < 0 ? starts : start); }
};

Plan MakePlan(const Study& s, const Shard& shard) {
  Plan plan;
  plan.points = PlanPoints(s, shard);
  for (size_t p = 0; p < plan.points.size(); ++p) {
    std::vector<int> starts;
    for (int k = 0; k <= s.starts; ++k) {
      const bool validate = k == s.starts;
      plan.point_of.push_back(static_cast<int>(p));
      plan.start_of.push_back(validate ? -1 : k);
      plan.name.push_back(validate ? "validate/" + plan.points[p].id
                                   : "tune/" + plan.points[p].id + "/start" + std::to_string(k));
      plan.graph.deps.push_back(validate ? starts : std::vector<int>{});
      plan.graph.priority.push_back(validate ? 0 : 1);
      plan.graph.done.push_back(!plan.points[p].mine);  // other shards' jobs: never run here
      if (!validate) starts.push_back(static_cast<int>(plan.name.size()) - 1);
    }
  }
  return plan;
}

// What a point's validation reports: means over every run that finished.
struct Judged {
  double planar_rms = 0.0, chattering = 0.0, energy = 0.0, peak_torque = 0.0;
  int runs = 0, failed = 0;
};

json RunJob(const Study& s, const json& request, const std::atomic<bool>* interrupt) {
  const int c = request.at("controller").get<int>(), w = request.at("weight").get<int>();
  const TuningJob job = PointJob(s, c, w, request.at("evaluations").get<int>());
  if (request.at("kind") == "tune") {
    const std::optional<TuningStart> r = RunTuningStart(job, s.seed, request.at("start").get<int>(), interrupt);
    return r ? WriteFields(*r) : json();
  }
  // The validation of the point's best gain set: every held-out scenario and
  // Monte Carlo plant, with the model it was tuned on (the study's robot).
  const std::vector<tuning::Tunable> tunables = tuning::MakeTunables(job.base.controller, job.groups, job.bounds);
  const ControllerOptions tuned =
      tuning::WithValues(job.base.controller, tunables, request.at("values").get<std::vector<double>>());
  const ControllerSetup setup{s.controllers[c].name, tuned, job.base.robot, "the study's robot"};
  const std::vector<JudgedRun> runs = JudgeController(s.validation, setup, 1, interrupt);
  Judged j;
  json failed = json::array();
  for (const JudgedRun& r : runs) {
    if (r.status == SimStatus::kInterrupted) return json();
    if (r.status != SimStatus::kOk) {
      ++j.failed;
      failed.push_back({{"run", r.name}, {"status", SimStatusName(r.status)}, {"message", r.message}});
      continue;
    }
    ++j.runs;
    j.planar_rms += r.metrics.planar.rms;
    j.chattering += r.metrics.chattering_index;
    j.energy += r.metrics.control_energy;
    j.peak_torque = std::max(j.peak_torque, r.metrics.peak_torque);
  }
  if (j.runs > 0) {
    j.planar_rms /= j.runs;
    j.chattering /= j.runs;
    j.energy /= j.runs;
  }
  return {{"runs", j.runs}, {"failed_runs", j.failed}, {"failed", failed}, {"planar_rms_m", j.planar_rms},
          {"chattering", j.chattering}, {"energy", j.energy}, {"peak_torque", j.peak_torque}};
}

// The study folder's files.
std::string RecordPath(const std::string& dir, const std::string& job) { return dir + "/jobs/" + job + ".json"; }

struct Records {
  explicit Records(int jobs) : result(jobs), seconds(jobs, 0.0), worker(jobs, 0) {}
  std::vector<json> result;    // per job; null: not finished
  std::vector<double> seconds;
  std::vector<int> worker;
};

// The finished jobs recorded in `dir` (a resumed study, or a shard to merge).
void LoadRecords(const std::string& dir, const Study& s, const Plan& plan, Records* r) {
  for (int j = 0; j < plan.graph.size(); ++j) {
    const std::string path = RecordPath(dir, plan.name[j]);
    if (!fs::exists(path)) continue;
    const JsonFile f = ReadJsonFile(path);
    JsonReader top(f.json, path, "");
    if (!f.json.is_object() || f.json.value("study_sha256", "") != s.sha256) {
      top.Fail("study_sha256", "the record is of another study file (or the file changed since)");
    }
    if (f.json.value("job", "") != plan.name[j]) top.Fail("job", "expected \"" + plan.name[j] + "\"");
    if (!f.json.contains("result") || !f.json.at("result").is_object()) top.Fail("result", "expected the job's result");
    r->result[j] = f.json.at("result");
    r->seconds[j] = f.json.value("seconds", 0.0);
    r->worker[j] = f.json.value("worker", 0);
  }
}

// The best of a point's tunings: the lowest cost, ties to the lower start.
int BestStart(const Study& s, const Plan& plan, const Records& rec, int point) {
  std::map<int, double> costs;
  for (int k = 0; k < s.starts; ++k) {
    const int job = plan.Job(point, k, s.starts);
    if (rec.result[job].is_null()) return -1;
    costs[k] = ReadTuningStart(rec.result[job], plan.name[job], "result").cost;
  }
  return fassmc::BestStart(costs);
}

json Request(const Study& s, const Calibration& cal, const Plan& plan, const Records& rec, int job) {
  const Point& p = plan.points[plan.point_of[job]];
  json r = {{"controller", p.controller}, {"weight", p.weight},
            {"evaluations", Evaluations(s, cal, p.budget, p.controller)}};
  if (plan.start_of[job] >= 0) {
    r["kind"] = "tune";
    r["start"] = plan.start_of[job];
  } else {
    r["kind"] = "validate";
    const int best = BestStart(s, plan, rec, plan.point_of[job]);
    r["start"] = best;
    r["values"] = rec.result[plan.Job(plan.point_of[job], best, s.starts)].at("values");
  }
  return r;
}

// The gain set of a point, with its place in the study.
json PointGainSet(const Study& s, const Plan& plan, const Records& rec, int point) {
  const Point& p = plan.points[point];
  const int best = BestStart(s, plan, rec, point);
  const int job = plan.Job(point, best, s.starts);
  GainSetFile g = ReadTuningStart(rec.result[job], plan.name[job], "result").gain_set;
  g.provenance.study = StudyPoint{s.sha256, p.name, s.budgets[p.budget].name, {{s.sweep.weight, s.weights[p.weight]}},
                                  StartOf{best, s.starts}};
  return WriteFields(g);
}

// The record of a finished job, and the gain set of a validated point.
void WriteRecord(const std::string& dir, const Study& s, const Plan& plan, const Records& rec, int job) {
  const std::string path = RecordPath(dir, plan.name[job]);
  MakeDirectories(fs::path(path).parent_path().string());
  WriteFileAtomic(path, json{{"study_sha256", s.sha256}, {"job", plan.name[job]}, {"result", rec.result[job]},
                             {"seconds", rec.seconds[job]}, {"worker", rec.worker[job]}}
                            .dump() + "\n");
}

void WritePointGains(const std::string& dir, const Study& s, const Plan& plan, const Records& rec, int point) {
  const Point& p = plan.points[point];
  const std::string path = dir + "/gains/" + s.controllers[p.controller].name + "/" + p.name + ".json";
  MakeDirectories(fs::path(path).parent_path().string());
  WriteFileAtomic(path, PointGainSet(s, plan, rec, point).dump(2) + "\n");
}

const char* kMetricKeys[] = {"planar_rms_m", "chattering", "energy", "peak_torque"};

// front.json: a function of the study and the records alone.
json Front(const Study& s, const Calibration& cal, const Plan& plan, const Records& rec) {
  json f = {{"fassmc_study_front", 1}, {"study_sha256", s.sha256}, {"swept", s.sweep.weight},
            {"weights", s.weights}, {"starts", s.starts}, {"seed", s.seed}};
  for (const auto& [name, t] : cal.seconds) f["seconds_per_evaluation"][name] = t;
  // One reference point for every front: 1.1 times the worst of every finished point.
  double ref_rms = 0.0, ref_chat = 0.0, ref_energy = 0.0;
  json missing = json::array();
  std::vector<const json*> judged(plan.points.size(), nullptr);
  for (size_t p = 0; p < plan.points.size(); ++p) {
    const json& v = rec.result[plan.Job(static_cast<int>(p), -1, s.starts)];
    if (v.is_null()) {
      std::string why = "not run (the study was stopped first)";
      if (!plan.points[p].mine) why = "in another shard";
      for (int k = 0; k < s.starts && plan.points[p].mine; ++k) {
        if (!rec.result[plan.Job(static_cast<int>(p), k, s.starts)].is_null()) why = "its tunings did not all finish";
      }
      if (plan.points[p].mine && BestStart(s, plan, rec, static_cast<int>(p)) >= 0) why = "its validation did not finish";
      missing.push_back({{"point", plan.points[p].id}, {"why", why}});
      continue;
    }
    if (v.at("runs").get<int>() == 0) {
      missing.push_back({{"point", plan.points[p].id}, {"why", "every validation run of its gain set failed"}});
      continue;
    }
    judged[p] = &v;
    ref_rms = std::max(ref_rms, v.at("planar_rms_m").get<double>());
    ref_chat = std::max(ref_chat, v.at("chattering").get<double>());
    ref_energy = std::max(ref_energy, v.at("energy").get<double>());
  }
  const FrontPoint ref_c{1.1 * ref_chat, 1.1 * ref_rms}, ref_e{1.1 * ref_energy, 1.1 * ref_rms};
  f["reference"] = {{"planar_rms_m", ref_c.y}, {"chattering", ref_c.x}, {"energy", ref_e.x}};
  f["budgets"] = json::array();
  for (size_t b = 0; b < s.budgets.size(); ++b) {
    json jb = {{"name", s.budgets[b].name}, {"evaluations", s.budgets[b].evaluations},
               {"seconds", s.budgets[b].seconds}, {"controllers", json::array()}};
    for (size_t c = 0; c < s.controllers.size(); ++c) {
      json jc = {{"name", s.controllers[c].name}, {"evaluations_per_tuning",
                                                   Evaluations(s, cal, static_cast<int>(b), static_cast<int>(c))},
                 {"points", json::array()}};
      std::vector<FrontPoint> chat, energy;
      for (size_t p = 0; p < plan.points.size(); ++p) {
        const Point& pt = plan.points[p];
        if (pt.budget != static_cast<int>(b) || pt.controller != static_cast<int>(c) || !judged[p]) continue;
        const json& v = *judged[p];
        const int best = BestStart(s, plan, rec, static_cast<int>(p));
        json jp = {{"point", pt.name}, {"weight", s.weights[pt.weight]}, {"start", best},
                   {"tuning_cost", rec.result[plan.Job(static_cast<int>(p), best, s.starts)].at("cost")}};
        for (const char* k : kMetricKeys) jp[k] = v.at(k);
        jp["failed_runs"] = v.at("failed_runs");
        jc["points"].push_back(jp);
        chat.push_back({v.at("chattering").get<double>(), v.at("planar_rms_m").get<double>()});
        energy.push_back({v.at("energy").get<double>(), v.at("planar_rms_m").get<double>()});
      }
      const std::vector<bool> nd_c = NonDominated(chat), nd_e = NonDominated(energy);
      for (size_t k = 0; k < chat.size(); ++k) {
        jc["points"][k]["non_dominated"] = static_cast<bool>(nd_c[k]);
        jc["points"][k]["non_dominated_energy"] = static_cast<bool>(nd_e[k]);
      }
      jc["hypervolume"] = chat.empty() ? 0.0 : LogHypervolume(chat, ref_c);
      jc["hypervolume_energy"] = energy.empty() ? 0.0 : LogHypervolume(energy, ref_e);
      jb["controllers"].push_back(jc);
    }
    f["budgets"].push_back(jb);
  }
  f["hypervolume_units"] = "decades^2 (log10 of RMS planar error [m] times log10 of the other objective)";
  f["missing"] = missing;
  f["complete"] = missing.empty();
  return f;
}

// The fronts of one budget and objective (x: "chattering" or "energy").
std::vector<std::vector<FrontPoint>> Fronts(const json& budget, const char* x) {
  std::vector<std::vector<FrontPoint>> fronts;
  for (const json& c : budget.at("controllers")) {
    fronts.emplace_back();
    for (const json& p : c.at("points")) fronts.back().push_back({p.at(x).get<double>(), p.at("planar_rms_m").get<double>()});
  }
  return fronts;
}

// Two numbers of a range that print alike at 3 digits get more.
std::pair<std::string, std::string> Range(double from, double to) {
  for (const char* fmt : {"%.3g", "%.4g", "%.6g"}) {
    if (Num(from, fmt) != Num(to, fmt)) return {Num(from, fmt), Num(to, fmt)};
  }
  return {Num(from, "%.6g"), Num(to, "%.6g")};
}

// Who leads where, in words ("from 20 to 35 N m/s: fassmc tracks best"),
// and over how many decades of the span of the points' levels each leads
// (the last run reaches the highest level).
struct LeadersText {
  std::string words;
  std::vector<std::string> leaders;  // who leads somewhere, in order of the levels
  double fassmc_decades = 0.0, decades = 0.0;
};
LeadersText LeadersInWords(const json& budget, const char* x, const char* unit, const std::vector<std::string>& names) {
  const std::vector<std::vector<FrontPoint>> fronts = Fronts(budget, x);
  const std::vector<Leadership> runs = Leaders(fronts);
  double top = 0.0;
  for (const auto& f : fronts) {
    for (const FrontPoint& p : f) top = std::max(top, p.x);
  }
  LeadersText t;
  std::ostringstream out;
  for (const Leadership& r : runs) {
    const std::string who = r.leader < 0 ? "" : names[r.leader];
    const auto [from, to] = Range(r.from, r.to);
    out << "  - " << (std::isfinite(r.to) ? "from " + from + " to " + to + " " + unit : "at " + from + " " + unit + " and above")
        << ": " << (who.empty() ? "no controller has a point" : "**" + who + "** tracks best")
        << (who.empty() ? "" : " (" + Mm(r.y) + " mm RMS)") << "\n";
    if (!who.empty() && std::find(t.leaders.begin(), t.leaders.end(), who) == t.leaders.end()) t.leaders.push_back(who);
    if (r.from > 0) {
      const double d = std::log10(std::min(r.to, top) / r.from);
      t.decades += d;
      if (who == "fassmc") t.fassmc_decades += d;
    }
  }
  t.words = out.str();
  return t;
}

std::string Summary(const Study& s, const json& front) {
  std::vector<std::string> names;
  for (const StudyController& c : s.controllers) names.push_back(c.name);
  std::ostringstream md;
  md << "# Trade-off study\n\n"
     << "Each controller tuned at " << s.weights.size() << " values of `" << s.sweep.weight << "` from "
     << Num(s.weights.front()) << " to " << Num(s.weights.back()) << " (" << s.starts
     << " starts per point, the best by tuning cost kept), each tuned gain set judged on "
     << s.validation.scenarios.size() << " held-out scenarios (CVODE) and " << s.validation.monte_carlo.samples
     << " Monte Carlo plants: the means over those runs.\n\n";
  if (!front.at("complete").get<bool>()) {
    md << "**Incomplete**: " << front.at("missing").size() << " points missing (front.json lists them and why).\n\n";
  }
  std::vector<std::string> verdicts;  // per budget: "whole", "part", "none" or "n/a"
  std::vector<double> shares;         // per budget: % of the chattering span fassmc leads
  for (const json& b : front.at("budgets")) {
    md << "## Budget `" << b.at("name").get<std::string>() << "`";
    if (b.at("evaluations").get<int>() > 0) md << ": at most " << b.at("evaluations").get<int>() << " evaluations";
    if (b.at("seconds").get<double>() > 0) {
      md << (b.at("evaluations").get<int>() > 0 ? " and " : ": ") << Num(b.at("seconds").get<double>())
         << " s of one core";
    }
    md << " per tuning\n\n| controller | evaluations per tuning | points | non-dominated | hypervolume (chattering) "
          "| hypervolume (energy) | best RMS [mm] | least chattering [N m/s] |\n| --- | --- | --- | --- | --- | --- | --- | --- |\n";
    for (const json& c : b.at("controllers")) {
      double best_rms = 0.0, least_chat = 0.0;
      int nd = 0;
      bool first = true;
      for (const json& p : c.at("points")) {
        const double r = p.at("planar_rms_m").get<double>(), ch = p.at("chattering").get<double>();
        best_rms = first ? r : std::min(best_rms, r);
        least_chat = first ? ch : std::min(least_chat, ch);
        first = false;
        nd += p.at("non_dominated").get<bool>() ? 1 : 0;
      }
      md << "| " << c.at("name").get<std::string>() << " | " << c.at("evaluations_per_tuning").get<int>() << " | "
         << c.at("points").size() << " | " << nd << " | " << Num(c.at("hypervolume").get<double>()) << " | "
         << Num(c.at("hypervolume_energy").get<double>()) << " | " << (first ? "-" : Mm(best_rms)) << " | "
         << (first ? "-" : Num(least_chat)) << " |\n";
    }
    const LeadersText chat = LeadersInWords(b, "chattering", "N m/s", names);
    const LeadersText energy = LeadersInWords(b, "energy", "N^2 m^2 s", names);
    md << "\nWho tracks best (lowest validated RMS planar error) for the chattering one accepts:\n\n" << chat.words
       << "\nand for the control energy one accepts:\n\n" << energy.words << "\n";
    if (energy.decades > 0 && s.ControllerIndex("fassmc") >= 0) {
      md << "Over the energy trade-off fassmc tracks best over " << Num(100 * energy.fassmc_decades / energy.decades, "%.1f")
         << " % of the " << Num(energy.decades, "%.2f") << " decades the fronts span.\n\n";
    }
    // The paper: FASSMC tracks better *and* chatters less.
    std::string verdict, kind = "n/a";
    const bool has_fassmc = s.ControllerIndex("fassmc") >= 0;
    if (!has_fassmc || s.controllers.size() < 2) {
      verdict = "cannot be judged: the study does not compare fassmc with another controller";
    } else if (chat.leaders.empty()) {
      verdict = "cannot be judged: no point was validated";
    } else if (chat.leaders == std::vector<std::string>{"fassmc"}) {
      kind = "whole";
      verdict = "holds across the whole trade-off: fassmc tracks best at every level of chattering";
    } else if (std::find(chat.leaders.begin(), chat.leaders.end(), "fassmc") != chat.leaders.end()) {
      kind = "part";
      verdict = "holds only in part: fassmc tracks best over " + Num(chat.fassmc_decades, "%.2f") + " of the " +
                Num(chat.decades, "%.2f") + " decades of chattering the fronts span (" +
                Num(100 * chat.fassmc_decades / std::max(chat.decades, 1e-300), "%.1f") + " %), " +
                (chat.leaders.size() == 2 ? "another controller" : "other controllers") + " elsewhere";
    } else {
      kind = "none";
      verdict = "does not hold: at no level of chattering does fassmc track best";
    }
    shares.push_back(chat.decades > 0 ? 100 * chat.fassmc_decades / chat.decades : (kind == "whole" ? 100.0 : 0.0));
    verdicts.push_back(kind);
    md << "**The paper's claim** (FASSMC tracks better and chatters less) under this budget " << verdict << ".\n\n";
  }
  if (verdicts.size() > 1) {
    const bool same = std::all_of(verdicts.begin(), verdicts.end(), [&](const std::string& v) { return v == verdicts.front(); });
    md << "**Between the budgets** the verdict " << (same ? "is the same in kind" : "changes");
    if (!verdicts.empty() && verdicts.front() != "n/a") {
      md << ": fassmc tracks best over";
      for (size_t b = 0; b < shares.size(); ++b) {
        md << (b ? (b + 1 == shares.size() ? " and " : ", ") : " ") << Num(shares[b], "%.1f") << " % of the span under `"
           << front.at("budgets")[b].at("name").get<std::string>() << "`";
      }
    }
    md << ".\n";
  }
  return md.str();
}

// fronts.{png,svg}: RMS error against chattering and against energy, log
// axes, a colour per controller and a dash per budget.
void DrawFronts(const std::string& dir, const json& front, bool quiet) {
  std::ostringstream data, plots_c, plots_e;
  int block = 0;
  const int nb = static_cast<int>(front.at("budgets").size());
  for (int b = 0; b < nb; ++b) {
    const json& jb = front.at("budgets")[b];
    for (size_t c = 0; c < jb.at("controllers").size(); ++c) {
      const json& jc = jb.at("controllers")[c];
      if (jc.at("points").empty()) continue;
      for (const char* x : {"chattering", "energy"}) {
        // Every point as a marker, the non-dominated ones joined: the front.
        const char* nd = x[0] == 'c' ? "non_dominated" : "non_dominated_energy";
        std::vector<std::pair<double, double>> all, joined;
        for (const json& p : jc.at("points")) {
          const std::pair<double, double> xy{p.at(x).get<double>(), 1e3 * p.at("planar_rms_m").get<double>()};
          all.push_back(xy);
          if (p.at(nd).get<bool>()) joined.push_back(xy);
        }
        std::sort(joined.begin(), joined.end());
        for (const auto* v : {&all, &joined}) {
          for (const auto& [a, y] : *v) data << FormatExact(a) << " " << FormatExact(y) << "\n";
          data << "\n\n";
        }
        std::ostringstream& plots = x[0] == 'c' ? plots_c : plots_e;
        const std::string colour = std::string("lc rgb '") + kColours[c % 6] + "'";
        plots << (plots.tellp() > 0 ? ", " : "") << "$D index " << block << " with points pt 6 " << colour
              << " notitle, $D index " << block + 1 << " with linespoints lw 1.5 pt 7 dt " << (b + 1) << " " << colour
              << " title '" << jc.at("name").get<std::string>()
              << (nb > 1 ? " (" + jb.at("name").get<std::string>() + ")" : "") << "'";
        block += 2;
      }
    }
  }
  if (block == 0) return;
  std::string body = "$D << EOD\n" + data.str() + "EOD\nset multiplot layout 1,2\nset grid\nset logscale xy\n"
                     "set key top right noenhanced\nset ylabel 'RMS planar error [mm]'\n"
                     "set title 'Tracking against chattering (lines join the non-dominated points)' noenhanced\n"
                     "set xlabel 'chattering index [N m/s]' noenhanced\nplot " +
                     plots_c.str() +
                     "\nset title 'Tracking against control energy (lines join the non-dominated points)' noenhanced\n"
                     "set xlabel 'control energy [N^2 m^2 s]' noenhanced\nplot " +
                     plots_e.str() + "\nunset multiplot\n";
  std::string error;
  if (!RenderFigures({{body, dir + "/fronts", 1400, 600}}, &error) && !quiet) {
    std::fprintf(stderr, "fassmc study: no figures: %s\n", error.c_str());
  }
}

// scaling.json: how long the jobs took, and what more workers would give
// (a simulation of the scheduler with the measured lengths).
json Scaling(const Plan& plan, const Records& rec, double wall, int workers, const char* cluster) {
  json j = {{"cluster", cluster}, {"workers", workers}, {"wall_time_s", wall}};
  std::map<std::string, std::vector<double>> by_kind;
  std::vector<double> durations;
  for (int i = 0; i < plan.graph.size(); ++i) {
    if (rec.result[i].is_null()) continue;
    const std::string kind = plan.start_of[i] >= 0 ? "tune" : "validate";
    by_kind[kind].push_back(rec.seconds[i]);
  }
  double total = 0.0;
  for (auto& [kind, v] : by_kind) {
    std::sort(v.begin(), v.end());
    double sum = 0;
    for (double x : v) sum += x;
    total += sum;
    j["jobs"][kind] = {{"count", v.size()}, {"total_s", sum}, {"min_s", v.front()}, {"median_s", v[v.size() / 2]},
                       {"p90_s", v[std::min(v.size() - 1, v.size() * 9 / 10)]}, {"max_s", v.back()}};
  }
  j["job_seconds_total"] = total;
  // The schedule of the finished jobs, each as long as it was measured.
  std::vector<int> index(plan.graph.size(), -1);
  std::vector<std::vector<int>> deps;
  std::vector<int> priority;
  for (int i = 0; i < plan.graph.size(); ++i) {
    if (rec.result[i].is_null()) continue;
    index[i] = static_cast<int>(durations.size());
    durations.push_back(rec.seconds[i]);
    priority.push_back(plan.graph.priority[i]);
    deps.emplace_back();
    for (int d : plan.graph.deps[i]) {
      if (index[d] >= 0) deps.back().push_back(index[d]);
    }
  }
  if (!durations.empty()) {
    const double t1 = SimulateSchedule(durations, deps, priority, 1);
    j["simulated"] = json::array();
    for (int n : {1, 2, 8, 64, 256}) {
      const double t = SimulateSchedule(durations, deps, priority, n);
      j["simulated"].push_back({{"workers", n}, {"time_s", t}, {"speed_up", t1 / t}});
    }
    j["simulated_note"] =
        "list scheduling of the measured job lengths with the study's priorities, communication free";
  }
  return j;
}

// Writes front.json, summary.md (and scaling.json, the figures).
struct Results {
  json front;
  std::string summary;
};
Results WriteResults(const std::string& dir, const Study& s, const Calibration& cal, const Plan& plan,
                         const Records& rec, const json* scaling, bool figures, bool quiet) {
  const json front = Front(s, cal, plan, rec);
  const std::string summary = Summary(s, front);
  WriteFileAtomic(dir + "/front.json", front.dump(2) + "\n");
  WriteFileAtomic(dir + "/summary.md", summary);
  if (scaling) WriteFileAtomic(dir + "/scaling.json", scaling->dump(2) + "\n");
  if (figures) DrawFronts(dir, front, quiet);
  return {front, summary};
}

// study.json: what the folder is a study of, written before the first job.
json StudyMeta(const Study& s, const Shard& shard) {
  return {{"fassmc_study", 1}, {"study_sha256", s.sha256}, {"shard", {{"k", shard.k}, {"n", shard.n}}},
          {"config", "input/config.json"}, {"robot", s.robot_file.empty() ? "" : "input/robot.json"}};
}

// What a study folder holds before its first job: the study file and robot
// (which merge reads back) and study.json.
void WriteStudyInputs(const std::string& dir, const Study& s, const std::string& robot_file, const Shard& shard) {
  MakeDirectories(dir + "/input");
  WriteFileAtomic(dir + "/input/config.json", s.text);
  if (!robot_file.empty()) WriteFileAtomic(dir + "/input/robot.json", ReadJsonFile(robot_file).text);
  WriteFileAtomic(dir + "/study.json", StudyMeta(s, shard).dump(2) + "\n");
}

bool DirIsEmpty(const std::string& dir) { return !fs::exists(dir) || fs::is_empty(dir); }

Calibration Calibrate(const Study& s, bool quiet) {
  Calibration cal;
  for (size_t c = 0; c < s.controllers.size(); ++c) {
    const TuningJob job = PointJob(s, static_cast<int>(c), 0, 1);
    cal.seconds[s.controllers[c].name] = TimeEvaluation(job, kCalibrationRepeats);
    if (!quiet) {
      std::fprintf(stderr, "  calibration: one evaluation of %s takes %.3f s\n", s.controllers[c].name.c_str(),
                   cal.seconds[s.controllers[c].name]);
    }
  }
  return cal;
}

}  // namespace

int RunStudy(const StudyArgs& args) {
  ClusterScope scope;
  const Study s = ReadStudy(args.config, args.robot);
  const Shard shard = ParseShard(args.shard);
  Plan plan = MakePlan(s, shard);
  const auto run_job = [&](const std::string& request) {
    const json r = RunJob(s, json::parse(request), InterruptFlag());
    return r.is_null() ? std::string() : r.dump();
  };
  // A worker rank: wait for the coordinator's word, then serve jobs.
  if (scope.ServeIfWorker(plan.graph, run_job, InterruptFlag())) return 0;
  Cluster* cluster = &scope.cluster();
  const std::string dir = args.out;
  Records rec(plan.graph.size());
  Calibration cal;
  if (cluster->mpi() && shard.n > 1) throw ConfigError("--shard: a shard runs on one process; not under mpirun");
  if (fs::exists(dir) && !fs::is_directory(dir)) throw ConfigError("--out: " + dir + " is a file, not a folder");
  for (const FlagPath& in : std::vector<FlagPath>{{"--config", args.config}, {"--robot", args.robot},
                                                  {"--calibration", args.calibration}}) {
    if (in.path.empty()) continue;
    if (SamePath(in.path, dir)) throw ConfigError("--out: " + dir + " is also " + in.flag);
  }
  if (args.resume) {
    const std::string meta = dir + "/study.json";
    if (!fs::exists(meta)) throw ConfigError("--resume: " + dir + " holds no study (no study.json)");
    const JsonFile m = ReadJsonFile(meta);
    JsonReader top(m.json, meta, "");
    if (m.json.value("study_sha256", "") != s.sha256) {
      top.Fail("study_sha256", "the folder is a study of another file (or the file or --robot changed since)");
    }
    if (m.json.value("shard", json::object()) != StudyMeta(s, shard).at("shard")) {
      top.Fail("shard", "the folder is of another --shard");
    }
    LoadRecords(dir, s, plan, &rec);
  } else if (!DirIsEmpty(dir)) {
    throw ConfigError("--out: " + dir + " is not empty; give --resume to continue the study in it, or a new folder");
  }
  if (!args.calibration.empty()) {
    cal = ReadCalibration(args.calibration, s);
  } else if (args.resume && fs::exists(dir + "/calibration.json")) {
    cal = ReadCalibration(dir + "/calibration.json", s);
  }
  WriteStudyInputs(dir, s, s.robot_file, shard);
  // The time budgets become numbers of evaluations, measured once, so that
  // the jobs are functions of their requests (and reruns give the same fronts).
  if (s.NeedsCalibration() && cal.seconds.empty()) {
    if (!args.quiet) std::fprintf(stderr, "fassmc study: timing one evaluation of each controller (one core)\n");
    cal = Calibrate(s, args.quiet);
  }
  if (s.NeedsCalibration()) WriteFileAtomic(dir + "/calibration.json", cal.ToJson(s).dump(2) + "\n");

  for (int j = 0; j < plan.graph.size(); ++j) plan.graph.done[j] = plan.graph.done[j] || !rec.result[j].is_null();
  const int to_run = static_cast<int>(std::count(plan.graph.done.begin(), plan.graph.done.end(), false));
  const int workers = cluster->Workers(args.threads);
  if (!args.quiet) {
    int mine = 0;
    for (const Point& p : plan.points) mine += p.mine ? 1 : 0;
    std::fprintf(stderr, "fassmc study: %zu controllers x %zu weights x %zu budgets = %d points%s, %d jobs to run on %d %s\n",
                 s.controllers.size(), s.weights.size(), s.budgets.size(), mine,
                 shard.n > 1 ? (" (shard " + args.shard + ")").c_str() : "", to_run, workers,
                 cluster->mpi() ? (workers == 1 ? "MPI rank" : "MPI ranks") : (workers == 1 ? "thread" : "threads"));
  }
  scope.Go();

  JobHooks hooks;
  hooks.request = [&](int job) { return Request(s, cal, plan, rec, job).dump(); };
  hooks.run = run_job;
  int done = 0;
  hooks.finished = [&](int job, const std::string& result, double seconds, int worker) {
    if (result.empty()) return;
    rec.result[job] = json::parse(result);
    rec.seconds[job] = seconds;
    rec.worker[job] = worker;
    WriteRecord(dir, s, plan, rec, job);
    if (plan.start_of[job] < 0) {
      WritePointGains(dir, s, plan, rec, plan.point_of[job]);
      // The fronts so far, so that a study killed at any moment (a rank
      // lost: mpirun ends every process) still says what it has and lacks.
      WriteResults(dir, s, cal, plan, rec, nullptr, false, true);
    }
    ++done;
    if (!args.quiet) {
      std::fprintf(stderr, "  [%d/%d] %s: %.1f s on %s %d\n", done, to_run, plan.name[job].c_str(), seconds,
                   cluster->mpi() ? "rank" : "worker", worker);
    }
  };
  const auto t0 = std::chrono::steady_clock::now();
  const JobsOutcome outcome = cluster->Run(plan.graph, hooks, args.threads, InterruptFlag());
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const json scaling = Scaling(plan, rec, wall, workers, cluster->kind());
  const Results results = WriteResults(dir, s, cal, plan, rec, &scaling, args.figures, args.quiet);
  if (!args.quiet) {
    std::printf("%s\nwrote %s/{front.json,summary.md,fronts.png,fronts.svg,scaling.json} and gains/\n",
                results.summary.c_str(), dir.c_str());
  }
  if (outcome.interrupted || outcome.unfinished > 0) {
    std::fprintf(stderr, "fassmc study: stopped with %d of %d jobs unfinished; %s keeps every finished one "
                         "(continue with --resume)\n", outcome.unfinished, to_run, dir.c_str());
    return outcome.interrupted ? 130 : 1;
  }
  return 0;
}

int RunMerge(const MergeArgs& args) {
  if (args.shards.empty()) throw ConfigError("merge: expected the shards' folders");
  const std::string first = args.shards.front();
  if (!fs::exists(first + "/study.json")) throw ConfigError(first + ": not a study folder (no study.json)");
  const std::string robot = fs::exists(first + "/input/robot.json") ? first + "/input/robot.json" : "";
  const Study s = ReadStudy(first + "/input/config.json", robot);
  Plan plan = MakePlan(s, Shard{});
  Records rec(plan.graph.size());
  std::string calibration;
  for (const std::string& d : args.shards) {
    if (SamePath(d, args.out)) throw ConfigError("--out: " + args.out + " is also one of the shards");
    const std::string meta = d + "/study.json";
    if (!fs::exists(meta)) throw ConfigError(d + ": not a study folder (no study.json)");
    const JsonFile m = ReadJsonFile(meta);
    JsonReader top(m.json, meta, "");
    if (m.json.value("study_sha256", "") != s.sha256) top.Fail("study_sha256", "a study of another file than " + first + "'s");
    const std::string c = fs::exists(d + "/calibration.json") ? ReadJsonFile(d + "/calibration.json").json.dump() : "";
    if (&d == &args.shards.front()) calibration = c;
    if (c != calibration) {
      throw ConfigError(d + "/calibration.json", "seconds_per_evaluation",
                        "differs from " + first + "'s: run every shard with one --calibration file");
    }
    Records r(plan.graph.size());
    LoadRecords(d, s, plan, &r);
    for (int j = 0; j < plan.graph.size(); ++j) {
      if (rec.result[j].is_null() && !r.result[j].is_null()) {
        rec.result[j] = r.result[j];
        rec.seconds[j] = r.seconds[j];
        rec.worker[j] = r.worker[j];
      }
    }
  }
  if (!DirIsEmpty(args.out)) throw ConfigError("--out: " + args.out + " is not empty; give a new folder");
  Calibration cal;
  if (!calibration.empty()) cal = ReadCalibration(first + "/calibration.json", s);
  WriteStudyInputs(args.out, s, robot, Shard{});
  if (!calibration.empty()) WriteFileAtomic(args.out + "/calibration.json", calibration + "\n");
  for (int j = 0; j < plan.graph.size(); ++j) {
    if (rec.result[j].is_null()) continue;
    WriteRecord(args.out, s, plan, rec, j);
    if (plan.start_of[j] < 0) WritePointGains(args.out, s, plan, rec, plan.point_of[j]);
  }
  const json scaling = Scaling(plan, rec, 0.0, static_cast<int>(args.shards.size()), "shards");
  const Results results = WriteResults(args.out, s, cal, plan, rec, &scaling, args.figures, args.quiet);
  if (!args.quiet) std::printf("%s\nwrote %s\n", results.summary.c_str(), args.out.c_str());
  return results.front.at("complete").get<bool>() ? 0 : 1;
}

}  // namespace fassmc
