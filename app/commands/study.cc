// fassmc study and fassmc merge: Pareto fronts of every controller of a
// study file, each point tuned at an equal budget (multistarts, the best kept)
// and judged on held-out scenarios and Monte Carlo plants; the jobs run on
// local threads or MPI ranks (scheduler.h), or a share of them per process
// (--shard) for schedulers without MPI, assembled afterwards by merge.
//
// The study folder is written as it goes, every file atomically and each
// declared in io/study_files.h: one record per finished job (jobs/...), the
// gain set of every finished point (gains/<controller>/<point>.json), and at
// the end, or when stopped, the results (front.json, summary.md,
// fronts.{png,svg}, scaling.json). The results are a function of the
// records, so a resumed, merged or MPI run writes the same front.json as one
// uninterrupted run on threads (docs/studies.md, "Jobs and workers").
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <optional>
#include <sstream>

#include "app/commands/commands.h"
#include "app/jobs/cluster_scope.h"
#include "app/jobs/front.h"
#include "app/jobs/interrupt.h"
#include "app/jobs/progress.h"
#include "app/jobs/scheduler.h"
#include "app/workflows/comparison.h"
#include "app/workflows/tune_run.h"
#include "app/workflows/validation.h"
#include "common/stopwatch.h"
#include "io/figures.h"
#include "io/files.h"
#include "io/study_config.h"
#include "io/study_files.h"

namespace fassmc {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr int kCalibrationRepeats = 3;
// Where a study folder keeps its inputs (merge reads them back).
constexpr const char* kConfigCopy = "input/config.json";
constexpr const char* kRobotCopy = "input/robot.json";

// One point of a front: a controller tuned at one weight under one budget.
struct Point {
  int budget = 0, controller = 0, weight = 0;
  std::string name;  // <budget>-<k>, k from 1
  std::string id;    // <controller>/<name>
  bool mine = true;  // in this process's shard
};

// A calibration file of this study, with the time of every controller of it.
StudyCalibration ReadCalibration(const std::string& path, const Study& s) {
  StudyCalibration c = ReadStudyCalibration(path);
  ExpectStudyDigest(c, path, s.sha256, "the calibration is of another study file (or the file or --robot changed since)");
  std::map<std::string, double> mine;
  for (const StudyController& sc : s.controllers) {
    const auto t = c.seconds_per_evaluation.find(sc.name);
    if (t == c.seconds_per_evaluation.end()) {
      throw ConfigError(path, FieldName(c, c.seconds_per_evaluation) + "." + sc.name,
                        "expected the positive time of one evaluation [s]");
    }
    mine[sc.name] = t->second;
  }
  c.seconds_per_evaluation = mine;
  return c;
}

// The evaluations each tuning of `controller` may spend under `budget`.
int Evaluations(const Study& s, const StudyCalibration& cal, int budget, int controller) {
  const StudyBudget& b = s.budgets[budget];
  int n = b.evaluations > 0 ? b.evaluations : std::numeric_limits<int>::max();
  if (b.seconds > 0) {
    const double t = cal.seconds_per_evaluation.at(s.controllers[controller].name);
    n = std::min(n, std::max(1, static_cast<int>(std::floor(b.seconds / t))));
  }
  return n;
}

// The shard of a process: "K/N", K from 1.
StudyShard ParseShard(const std::string& text) {
  StudyShard s;
  if (text.empty()) return s;
  char slash = 0;
  std::istringstream in(text);
  if (!(in >> s.k >> slash >> s.n) || slash != '/' || !in.eof() || s.n < 1 || s.n > 100000 || s.k < 1 || s.k > s.n) {
    throw ConfigError("--shard: expected K/N with 1 <= K <= N (the K-th of N shares of the points), got \"" + text + "\"");
  }
  return s;
}

std::vector<Point> PlanPoints(const Study& s, const StudyShard& shard) {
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
  StudyJobKind Kind(int job) const { return start_of[job] < 0 ? StudyJobKind::kValidate : StudyJobKind::kTune; }
};

Plan MakePlan(const Study& s, const StudyShard& shard) {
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

// The validation of the point's best gain set: every held-out scenario and
// Monte Carlo plant, with the model it was tuned on (the study's robot); the
// means over the runs that finished. None when interrupted.
std::optional<ValidationJobResult> Validate(const Study& s, const StudyJobRequest& request, const TuningJob& job,
                                            const std::atomic<bool>* interrupt) {
  const std::vector<tuning::Tunable> tunables = tuning::MakeTunables(job.base.controller, job.groups, job.bounds);
  const ControllerOptions tuned = tuning::WithValues(job.base.controller, tunables, request.values);
  const ControllerSetup setup{s.controllers[request.controller].name, tuned, job.base.robot, "the study's robot"};
  const std::vector<JudgedRun> runs = JudgeController(s.validation, setup, 1, interrupt);
  ValidationJobResult v;
  StudyMetrics& m = v.metrics;
  StudyObjectives& o = m.objectives;
  for (const JudgedRun& r : runs) {
    if (r.status == SimStatus::kInterrupted) return std::nullopt;
    if (r.status != SimStatus::kOk) {
      ++m.failed_runs;
      v.failed.push_back({r.name, r.status, r.message});
      continue;
    }
    ++v.runs;
    o.planar_rms_m += r.metrics.planar.rms;
    o.chattering += r.metrics.chattering_index;
    o.energy += r.metrics.control_energy;
    m.peak_torque = std::max(m.peak_torque, r.metrics.peak_torque);
  }
  if (v.runs > 0) {
    o.planar_rms_m /= v.runs;
    o.chattering /= v.runs;
    o.energy /= v.runs;
  }
  return v;
}

// A job's result; null when it was interrupted.
json RunJob(const Study& s, const StudyJobRequest& request, const std::atomic<bool>* interrupt) {
  const TuningJob job = PointJob(s, request.controller, request.weight, request.evaluations);
  if (request.kind == StudyJobKind::kTune) {
    const std::optional<TuningStart> r = RunTuningStart(job, s.seed, request.start, interrupt);
    return r ? WriteFields(*r) : json();
  }
  const std::optional<ValidationJobResult> v = Validate(s, request, job, interrupt);
  return v ? WriteFields(*v) : json();
}

// The study folder's files.
std::string RecordPath(const std::string& dir, const std::string& job) { return dir + "/jobs/" + job + ".json"; }

struct Records {
  explicit Records(int jobs) : result(jobs), judged(jobs), seconds(jobs, 0.0), worker(jobs, 0) {}
  std::vector<json> result;    // per tuning: its result (a TuningStart) as recorded; null: not finished
  std::vector<std::optional<ValidationJobResult>> judged;  // per validation; none: not finished
  std::vector<double> seconds;
  std::vector<int> worker;
  bool Done(int job) const { return !result[job].is_null() || judged[job].has_value(); }
  // Job `job` from `other`, unless it is done here already.
  void Take(const Records& other, int job) {
    if (Done(job) || !other.Done(job)) return;
    result[job] = other.result[job];
    judged[job] = other.judged[job];
    seconds[job] = other.seconds[job];
    worker[job] = other.worker[job];
  }
};

// A record read back, checked to be of this study and job: its result,
// length and worker.
template <class Result>
void KeepRecord(const StudyJobRecord<Result>& record, const std::string& path, const Study& s, const std::string& job,
                Result* result, double* seconds, int* worker) {
  ExpectStudyDigest(record, path, s.sha256, "the record is of another study file (or the file changed since)");
  if (record.job != job) throw ConfigError(path, FieldName(record, record.job), "expected \"" + job + "\"");
  *result = record.result;
  *seconds = record.seconds;
  *worker = record.worker;
}

// The finished jobs recorded in `dir` (a resumed study, or a shard to merge).
void LoadRecords(const std::string& dir, const Study& s, const Plan& plan, Records* r) {
  for (int j = 0; j < plan.graph.size(); ++j) {
    const std::string path = RecordPath(dir, plan.name[j]);
    if (!fs::exists(path)) continue;
    if (plan.Kind(j) == StudyJobKind::kTune) {
      KeepRecord(ReadTuneJobRecord(path), path, s, plan.name[j], &r->result[j], &r->seconds[j], &r->worker[j]);
    } else {
      ValidationJobResult v;
      KeepRecord(ReadValidationJobRecord(path), path, s, plan.name[j], &v, &r->seconds[j], &r->worker[j]);
      r->judged[j] = v;
    }
  }
}

// A finished tuning's result.
TuningStart TuningOf(const Plan& plan, const Records& rec, int job) {
  const TuneJobRecord record;
  return ReadTuningStart(rec.result[job], plan.name[job], FieldName(record, record.result));
}

// The best of a point's tunings: the lowest cost, ties to the lower start.
int BestStart(const Study& s, const Plan& plan, const Records& rec, int point) {
  std::map<int, double> costs;
  for (int k = 0; k < s.starts; ++k) {
    const int job = plan.Job(point, k, s.starts);
    if (rec.result[job].is_null()) return -1;
    costs[k] = TuningOf(plan, rec, job).cost;
  }
  return fassmc::BestStart(costs);
}

StudyJobRequest Request(const Study& s, const StudyCalibration& cal, const Plan& plan, const Records& rec, int job) {
  const Point& p = plan.points[plan.point_of[job]];
  StudyJobRequest r;
  r.kind = plan.Kind(job);
  r.controller = p.controller;
  r.weight = p.weight;
  r.evaluations = Evaluations(s, cal, p.budget, p.controller);
  if (r.kind == StudyJobKind::kTune) {
    r.start = plan.start_of[job];
  } else {
    r.start = BestStart(s, plan, rec, plan.point_of[job]);
    r.values = TuningOf(plan, rec, plan.Job(plan.point_of[job], r.start, s.starts)).values;
  }
  return r;
}

// The gain set of a point, with its place in the study.
GainSetFile PointGainSet(const Study& s, const Plan& plan, const Records& rec, int point) {
  const Point& p = plan.points[point];
  const int best = BestStart(s, plan, rec, point);
  GainSetFile g = TuningOf(plan, rec, plan.Job(point, best, s.starts)).gain_set;
  g.provenance.study = StudyPoint{s.sha256, p.name, s.budgets[p.budget].name, {{s.sweep.weight, s.weights[p.weight]}},
                                  StartOf{best, s.starts}};
  return g;
}

// The record of a finished job (one line), and the gain set of a validated point.
template <class Result>
std::string RecordText(const Study& s, const Plan& plan, const Records& rec, int job, const Result& result) {
  StudyJobRecord<Result> r;
  r.study_sha256 = s.sha256;
  r.job = plan.name[job];
  r.result = result;
  r.seconds = rec.seconds[job];
  r.worker = rec.worker[job];
  return FileText(r, -1);
}

void WriteRecord(const std::string& dir, const Study& s, const Plan& plan, const Records& rec, int job) {
  const std::string path = RecordPath(dir, plan.name[job]);
  MakeDirectories(fs::path(path).parent_path().string());
  WriteFileAtomic(path, plan.Kind(job) == StudyJobKind::kTune ? RecordText(s, plan, rec, job, rec.result[job])
                                                              : RecordText(s, plan, rec, job, *rec.judged[job]));
}

// The point's gain set; its tunables that ended on a bound are warned about
// when `report` is given (docs/tuning.md, "Tunables on their bounds").
void WritePointGains(const std::string& dir, const Study& s, const Plan& plan, const Records& rec, int point,
                     const Reporter* report = nullptr) {
  const Point& p = plan.points[point];
  const std::string path = dir + "/gains/" + s.controllers[p.controller].name + "/" + p.name + ".json";
  MakeDirectories(fs::path(path).parent_path().string());
  const GainSetFile g = PointGainSet(s, plan, rec, point);
  WriteFileAtomic(path, WriteFields(g).dump(2) + "\n");
  if (report) WarnOnBounds(*report, g.on_bounds, s.controllers[p.controller].name + " " + p.name);
}

// The second objective of a front: RMS error against chattering or energy.
enum class Versus { kChattering, kEnergy };
FrontPoint Against(const StudyObjectives& o, Versus x) {
  return {x == Versus::kChattering ? o.chattering : o.energy, o.planar_rms_m};
}

// Why point p is not in the fronts; empty when it is.
std::string MissingWhy(const Study& s, const Plan& plan, const Records& rec, int p) {
  const std::optional<ValidationJobResult>& v = rec.judged[plan.Job(p, -1, s.starts)];
  if (v) return v->runs == 0 ? "every validation run of its gain set failed" : "";
  if (!plan.points[p].mine) return "in another shard";
  if (BestStart(s, plan, rec, p) >= 0) return "its validation did not finish";
  for (int k = 0; k < s.starts; ++k) {
    if (!rec.result[plan.Job(p, k, s.starts)].is_null()) return "its tunings did not all finish";
  }
  return "not run (the study was stopped first)";
}

// One controller's front under one budget: its validated points, which are
// non-dominated, and the hypervolumes against the shared reference.
StudyFrontController ControllerFront(const Study& s, const StudyCalibration& cal, const Plan& plan, const Records& rec,
                                     int b, int c, const StudyObjectives& reference) {
  StudyFrontController fc;
  fc.name = s.controllers[c].name;
  fc.evaluations_per_tuning = Evaluations(s, cal, b, c);
  std::vector<FrontPoint> chat, energy;
  for (size_t p = 0; p < plan.points.size(); ++p) {
    const Point& pt = plan.points[p];
    if (pt.budget != b || pt.controller != c || !MissingWhy(s, plan, rec, static_cast<int>(p)).empty()) continue;
    const ValidationJobResult& v = *rec.judged[plan.Job(static_cast<int>(p), -1, s.starts)];
    StudyFrontPoint fp;
    fp.point = pt.name;
    fp.weight = s.weights[pt.weight];
    fp.start = BestStart(s, plan, rec, static_cast<int>(p));
    fp.tuning_cost = TuningOf(plan, rec, plan.Job(static_cast<int>(p), fp.start, s.starts)).cost;
    fp.metrics = v.metrics;
    fc.points.push_back(fp);
    chat.push_back(Against(v.metrics.objectives, Versus::kChattering));
    energy.push_back(Against(v.metrics.objectives, Versus::kEnergy));
  }
  const std::vector<bool> nd_c = NonDominated(chat), nd_e = NonDominated(energy);
  for (size_t k = 0; k < fc.points.size(); ++k) {
    fc.points[k].non_dominated = nd_c[k];
    fc.points[k].non_dominated_energy = nd_e[k];
  }
  fc.hypervolume = chat.empty() ? 0.0 : LogHypervolume(chat, Against(reference, Versus::kChattering));
  fc.hypervolume_energy = energy.empty() ? 0.0 : LogHypervolume(energy, Against(reference, Versus::kEnergy));
  return fc;
}

// front.json: a function of the study and the records alone.
StudyFront Front(const Study& s, const StudyCalibration& cal, const Plan& plan, const Records& rec) {
  StudyFront f;
  f.study_sha256 = s.sha256;
  f.swept = s.sweep.weight;
  f.weights = s.weights;
  f.starts = s.starts;
  f.seed = s.seed;
  if (!cal.seconds_per_evaluation.empty()) f.seconds_per_evaluation = cal.seconds_per_evaluation;
  // One reference point for every front: 1.1 times the worst of every finished point.
  StudyObjectives worst;
  for (size_t p = 0; p < plan.points.size(); ++p) {
    const std::string why = MissingWhy(s, plan, rec, static_cast<int>(p));
    if (!why.empty()) {
      f.missing.push_back({plan.points[p].id, why});
      continue;
    }
    const StudyObjectives& o = rec.judged[plan.Job(static_cast<int>(p), -1, s.starts)]->metrics.objectives;
    worst.planar_rms_m = std::max(worst.planar_rms_m, o.planar_rms_m);
    worst.chattering = std::max(worst.chattering, o.chattering);
    worst.energy = std::max(worst.energy, o.energy);
  }
  f.reference = {1.1 * worst.planar_rms_m, 1.1 * worst.chattering, 1.1 * worst.energy};
  for (size_t b = 0; b < s.budgets.size(); ++b) {
    StudyFrontBudget fb;
    fb.budget = s.budgets[b];
    for (size_t c = 0; c < s.controllers.size(); ++c) {
      fb.controllers.push_back(ControllerFront(s, cal, plan, rec, static_cast<int>(b), static_cast<int>(c), f.reference));
    }
    f.budgets.push_back(fb);
  }
  f.hypervolume_units = "decades^2 (log10 of RMS planar error [m] times log10 of the other objective)";
  f.complete = f.missing.empty();
  return f;
}

// The fronts of one budget against one objective.
std::vector<std::vector<FrontPoint>> Fronts(const StudyFrontBudget& budget, Versus x) {
  std::vector<std::vector<FrontPoint>> fronts;
  for (const StudyFrontController& c : budget.controllers) {
    fronts.emplace_back();
    for (const StudyFrontPoint& p : c.points) fronts.back().push_back(Against(p.metrics.objectives, x));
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
LeadersText LeadersInWords(const StudyFrontBudget& budget, Versus x, const char* unit,
                           const std::vector<std::string>& names) {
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

// The least of an objective over a front's points; NaN without points.
double Least(const StudyFrontController& c, double StudyObjectives::*member) {
  double least = std::numeric_limits<double>::quiet_NaN();
  for (const StudyFrontPoint& p : c.points) {
    const double v = p.metrics.objectives.*member;
    least = std::isnan(least) ? v : std::min(least, v);
  }
  return least;
}

// A budget's table, one row per controller, and under it the leader of every
// metric it prints (docs/studies.md, "Outputs"); a front without points
// leads nothing.
std::string BudgetTable(const StudyFrontBudget& b) {
  std::vector<std::string> names;
  for (const StudyFrontController& c : b.controllers) names.push_back(c.name);
  SummaryTable t(names, names);
  const auto count = [&](const std::string& heading, long (*of)(const StudyFrontController&)) {
    std::vector<std::string> cells;
    for (const StudyFrontController& c : b.controllers) cells.push_back(std::to_string(of(c)));
    t.AddCount(heading, cells);
  };
  count("evaluations per tuning", [](const StudyFrontController& c) { return long{c.evaluations_per_tuning}; });
  count("points", [](const StudyFrontController& c) { return static_cast<long>(c.points.size()); });
  count("non-dominated", [](const StudyFrontController& c) {
    return static_cast<long>(std::count_if(c.points.begin(), c.points.end(), [](const StudyFrontPoint& p) { return p.non_dominated; }));
  });
  const auto has_points = [](const StudyFrontController& c, double) { return !c.points.empty(); };
  const auto num = [](double v) { return std::isnan(v) ? std::string("-") : Num(v); };
  AddColumn(&t, b.controllers, "hypervolume (chattering)", [](const StudyFrontController& c) { return c.hypervolume; },
            num, has_points, true);
  AddColumn(&t, b.controllers, "hypervolume (energy)",
            [](const StudyFrontController& c) { return c.hypervolume_energy; }, num, has_points, true);
  AddColumn(&t, b.controllers, "best RMS [mm]",
            [](const StudyFrontController& c) { return Least(c, &StudyObjectives::planar_rms_m); },
            [](double v) { return std::isnan(v) ? std::string("-") : Mm(v); }, has_points);
  AddColumn(&t, b.controllers, "least chattering [N m/s]",
            [](const StudyFrontController& c) { return Least(c, &StudyObjectives::chattering); }, num, has_points);
  return t.Markdown("controller") + t.Leaders();
}

// The verdict on the paper's claim (FASSMC tracks better *and* chatters
// less) under one budget, and its kind: "whole", "part", "none" or "n/a".
struct Verdict {
  std::string kind = "n/a", words;
};
Verdict ClaimVerdict(const Study& s, const LeadersText& chat) {
  Verdict v;
  if (s.ControllerIndex("fassmc") < 0 || s.controllers.size() < 2) {
    v.words = "cannot be judged: the study does not compare fassmc with another controller";
  } else if (chat.leaders.empty()) {
    v.words = "cannot be judged: no point was validated";
  } else if (chat.leaders == std::vector<std::string>{"fassmc"}) {
    v = {"whole", "holds across the whole trade-off: fassmc tracks best at every level of chattering"};
  } else if (std::find(chat.leaders.begin(), chat.leaders.end(), "fassmc") != chat.leaders.end()) {
    v = {"part", "holds only in part: fassmc tracks best over " + Num(chat.fassmc_decades, "%.2f") + " of the " +
                     Num(chat.decades, "%.2f") + " decades of chattering the fronts span (" +
                     Num(100 * chat.fassmc_decades / std::max(chat.decades, 1e-300), "%.1f") + " %), " +
                     (chat.leaders.size() == 2 ? "another controller" : "other controllers") + " elsewhere"};
  } else {
    v = {"none", "does not hold: at no level of chattering does fassmc track best"};
  }
  return v;
}

// One budget's section of summary.md; *verdict and *share (the % of the
// chattering span fassmc leads) for the comparison between budgets.
std::string BudgetSection(const Study& s, const StudyFrontBudget& b, const std::vector<std::string>& names,
                          std::string* verdict, double* share) {
  std::ostringstream md;
  md << "## Budget `" << b.budget.name << "`";
  if (b.budget.evaluations > 0) md << ": at most " << b.budget.evaluations << " evaluations";
  if (b.budget.seconds > 0) md << (b.budget.evaluations > 0 ? " and " : ": ") << Num(b.budget.seconds) << " s of one core";
  md << " per tuning\n\n" << BudgetTable(b);
  const LeadersText chat = LeadersInWords(b, Versus::kChattering, "N m/s", names);
  const LeadersText energy = LeadersInWords(b, Versus::kEnergy, "N^2 m^2 s", names);
  md << "\nWho tracks best (lowest validated RMS planar error) for the chattering one accepts:\n\n" << chat.words
     << "\nand for the control energy one accepts:\n\n" << energy.words << "\n";
  if (energy.decades > 0 && s.ControllerIndex("fassmc") >= 0) {
    md << "Over the energy trade-off fassmc tracks best over " << Num(100 * energy.fassmc_decades / energy.decades, "%.1f")
       << " % of the " << Num(energy.decades, "%.2f") << " decades the fronts span.\n\n";
  }
  const Verdict v = ClaimVerdict(s, chat);
  *share = chat.decades > 0 ? 100 * chat.fassmc_decades / chat.decades : (v.kind == "whole" ? 100.0 : 0.0);
  *verdict = v.kind;
  md << "**The paper's claim** (FASSMC tracks better and chatters less) under this budget " << v.words << ".\n\n";
  return md.str();
}

// The comparison of the verdicts between budgets (when there are several).
std::string BetweenBudgets(const StudyFront& front, const std::vector<std::string>& verdicts,
                           const std::vector<double>& shares) {
  if (verdicts.size() < 2) return "";
  std::ostringstream md;
  const bool same = std::all_of(verdicts.begin(), verdicts.end(), [&](const std::string& v) { return v == verdicts.front(); });
  md << "**Between the budgets** the verdict " << (same ? "is the same in kind" : "changes");
  if (verdicts.front() != "n/a") {
    md << ": fassmc tracks best over";
    for (size_t b = 0; b < shares.size(); ++b) {
      md << (b ? (b + 1 == shares.size() ? " and " : ", ") : " ") << Num(shares[b], "%.1f") << " % of the span under `"
         << front.budgets[b].budget.name << "`";
    }
  }
  md << ".\n";
  return md.str();
}

std::string Summary(const Study& s, const StudyFront& front) {
  std::vector<std::string> names;
  for (const StudyController& c : s.controllers) names.push_back(c.name);
  std::ostringstream md;
  md << "# Trade-off study\n\n"
     << "Each controller tuned at " << s.weights.size() << " values of `" << s.sweep.weight << "` from "
     << Num(s.weights.front()) << " to " << Num(s.weights.back()) << " (" << s.starts
     << " starts per point, the best by tuning cost kept), each tuned gain set judged on "
     << s.validation.scenarios.size() << " held-out scenarios (CVODE) and " << s.validation.monte_carlo.samples
     << " Monte Carlo plants: the means over those runs.\n\n";
  if (!front.complete) {
    md << "**Incomplete**: " << front.missing.size() << " points missing (front.json lists them and why).\n\n";
  }
  std::vector<std::string> verdicts;  // per budget
  std::vector<double> shares;         // per budget: % of the chattering span fassmc leads
  for (const StudyFrontBudget& b : front.budgets) {
    verdicts.emplace_back();
    shares.emplace_back();
    md << BudgetSection(s, b, names, &verdicts.back(), &shares.back());
  }
  md << BetweenBudgets(front, verdicts, shares);
  return md.str();
}

// The gnuplot data and plot clauses of fronts.{png,svg}: every point as a
// marker, the non-dominated ones joined (the front), a colour per
// controller and a dash per budget.
struct FrontPlots {
  std::ostringstream data, plots[2];  // plots: against chattering, against energy
  int block = 0;                      // gnuplot data blocks so far
};
void AddFrontPlot(const StudyFrontController& c, int colour, int dash, const std::string& title, Versus x,
                  FrontPlots* out) {
  std::vector<std::pair<double, double>> all, joined;
  for (const StudyFrontPoint& p : c.points) {
    const FrontPoint f = Against(p.metrics.objectives, x);
    const std::pair<double, double> xy{f.x, 1e3 * f.y};
    all.push_back(xy);
    if (x == Versus::kChattering ? p.non_dominated : p.non_dominated_energy) joined.push_back(xy);
  }
  std::sort(joined.begin(), joined.end());
  for (const auto* v : {&all, &joined}) {
    for (const auto& [a, y] : *v) out->data << FormatExact(a) << " " << FormatExact(y) << "\n";
    out->data << "\n\n";
  }
  std::ostringstream& plots = out->plots[x == Versus::kChattering ? 0 : 1];
  const std::string lc = std::string("lc rgb '") + kColours[colour % 6] + "'";
  plots << (plots.tellp() > 0 ? ", " : "") << "$D index " << out->block << " with points pt 6 " << lc
        << " notitle, $D index " << out->block + 1 << " with linespoints lw 1.5 pt 7 dt " << dash << " " << lc
        << " title '" << title << "'";
  out->block += 2;
}

// fronts.{png,svg}: RMS error against chattering and against energy, log axes.
void DrawFronts(const std::string& dir, const StudyFront& front, const Reporter& report) {
  FrontPlots p;
  const size_t nb = front.budgets.size();
  for (size_t b = 0; b < nb; ++b) {
    const StudyFrontBudget& fb = front.budgets[b];
    for (size_t c = 0; c < fb.controllers.size(); ++c) {
      const StudyFrontController& fc = fb.controllers[c];
      if (fc.points.empty()) continue;
      const std::string title = fc.name + (nb > 1 ? " (" + fb.budget.name + ")" : "");
      for (Versus x : {Versus::kChattering, Versus::kEnergy}) AddFrontPlot(fc, c, b + 1, title, x, &p);
    }
  }
  if (p.block == 0) return;
  std::string body = "$D << EOD\n" + p.data.str() + "EOD\nset multiplot layout 1,2\nset grid\nset logscale xy\n"
                     "set key top right noenhanced\nset ylabel 'RMS planar error [mm]'\n"
                     "set title 'Tracking against chattering (lines join the non-dominated points)' noenhanced\n"
                     "set xlabel 'chattering index [N m/s]' noenhanced\nplot " +
                     p.plots[0].str() +
                     "\nset title 'Tracking against control energy (lines join the non-dominated points)' noenhanced\n"
                     "set xlabel 'control energy [N^2 m^2 s]' noenhanced\nplot " +
                     p.plots[1].str() + "\nunset multiplot\n";
  std::string error;
  if (!RenderFigures({{body, dir + "/fronts", 1400, 600}}, &error)) report.Note("no figures: %s", error.c_str());
}

// The lengths of the finished jobs, by kind.
void JobLengths(const Plan& plan, const Records& rec, StudyScaling* out) {
  std::map<StudyJobKind, std::vector<double>> by_kind;
  for (int i = 0; i < plan.graph.size(); ++i) {
    if (rec.Done(i)) by_kind[plan.Kind(i)].push_back(rec.seconds[i]);
  }
  double total = 0.0;
  for (auto& [kind, v] : by_kind) {
    std::sort(v.begin(), v.end());
    double sum = 0;
    for (double x : v) sum += x;
    total += sum;
    if (!out->jobs) out->jobs.emplace();
    out->jobs->Of(kind) = StudyJobLengths{static_cast<int>(v.size()), sum, v.front(), v[v.size() / 2],
                                          v[std::min(v.size() - 1, v.size() * 9 / 10)], v.back()};
  }
  out->job_seconds_total = total;
}

// The schedule of the finished jobs, each as long as it was measured, on
// more workers (a simulation of the scheduler).
void SimulatedRuns(const Plan& plan, const Records& rec, StudyScaling* out) {
  std::vector<int> index(plan.graph.size(), -1);
  std::vector<double> durations;
  std::vector<std::vector<int>> deps;
  std::vector<int> priority;
  for (int i = 0; i < plan.graph.size(); ++i) {
    if (!rec.Done(i)) continue;
    index[i] = static_cast<int>(durations.size());
    durations.push_back(rec.seconds[i]);
    priority.push_back(plan.graph.priority[i]);
    deps.emplace_back();
    for (int d : plan.graph.deps[i]) {
      if (index[d] >= 0) deps.back().push_back(index[d]);
    }
  }
  if (durations.empty()) return;
  const double t1 = SimulateSchedule(durations, deps, priority, 1);
  for (int n : {1, 2, 8, 64, 256}) {
    const double t = SimulateSchedule(durations, deps, priority, n);
    out->simulated.push_back({n, t, t1 / t});
  }
  out->simulated_note = "list scheduling of the measured job lengths with the study's priorities, communication free";
}

// scaling.json: how long the jobs took, and what more workers would give.
StudyScaling Scaling(const Plan& plan, const Records& rec, double wall, int workers, const char* cluster) {
  StudyScaling sc;
  sc.cluster = cluster;
  sc.workers = workers;
  sc.wall_time_s = wall;
  JobLengths(plan, rec, &sc);
  SimulatedRuns(plan, rec, &sc);
  return sc;
}

// Writes front.json, summary.md (and scaling.json, the figures).
struct Results {
  StudyFront front;
  std::string summary;
};
Results WriteResults(const std::string& dir, const Study& s, const StudyCalibration& cal, const Plan& plan,
                     const Records& rec, const StudyScaling* scaling, bool figures, const Reporter& report) {
  Results r{Front(s, cal, plan, rec), ""};
  r.summary = Summary(s, r.front);
  WriteFileAtomic(dir + "/front.json", FileText(r.front));
  WriteFileAtomic(dir + "/summary.md", r.summary);
  if (scaling) WriteFileAtomic(dir + "/scaling.json", FileText(*scaling));
  if (figures) DrawFronts(dir, r.front, report);
  return r;
}

// study.json: what the folder is a study of, written before the first job.
StudyMeta MetaOf(const Study& s, const StudyShard& shard, const std::string& robot_file) {
  StudyMeta m;
  m.study_sha256 = s.sha256;
  m.shard = shard;
  m.config = kConfigCopy;
  m.robot = robot_file.empty() ? "" : kRobotCopy;
  return m;
}

// What a study folder holds before its first job: the study file and robot
// (which merge reads back) and study.json.
void WriteStudyInputs(const std::string& dir, const Study& s, const std::string& robot_file, const StudyShard& shard) {
  MakeDirectories(dir + "/input");
  WriteFileAtomic(dir + "/" + kConfigCopy, s.text);
  if (!robot_file.empty()) WriteFileAtomic(dir + "/" + kRobotCopy, ReadJsonFile(robot_file).text);
  WriteFileAtomic(dir + "/study.json", FileText(MetaOf(s, shard, robot_file)));
}

bool DirIsEmpty(const std::string& dir) { return !fs::exists(dir) || fs::is_empty(dir); }

// The study folder's study.json, checked to be of this study.
StudyMeta ReadMeta(const std::string& dir, const Study& s, const std::string& why) {
  const std::string path = dir + "/study.json";
  const StudyMeta m = ReadStudyMeta(path);
  ExpectStudyDigest(m, path, s.sha256, why);
  return m;
}

// What one evaluation of each controller costs on one core [s].
StudyCalibration Calibrate(const Study& s, const Reporter& report) {
  report.Note("timing one evaluation of each controller (one core)");
  StudyCalibration cal;
  cal.study_sha256 = s.sha256;
  cal.repeats = kCalibrationRepeats;
  for (size_t c = 0; c < s.controllers.size(); ++c) {
    const TuningJob job = PointJob(s, static_cast<int>(c), 0, 1);
    const double t = TimeEvaluation(job, kCalibrationRepeats);
    cal.seconds_per_evaluation[s.controllers[c].name] = t;
    report.Note("calibration: one evaluation of %s takes %.3f s", s.controllers[c].name.c_str(), t);
  }
  return cal;
}

// Before any work: a shard runs on one process, and --out is a folder that
// none of the inputs is.
void CheckStudyFlags(const StudyArgs& args, const Cluster& cluster, const StudyShard& shard) {
  if (cluster.mpi() && shard.n > 1) throw ConfigError("--shard: a shard runs on one process; not under mpirun");
  const std::string& dir = args.out;
  if (fs::exists(dir) && !fs::is_directory(dir)) throw ConfigError("--out: " + dir + " is a file, not a folder");
  for (const FlagPath& in : std::vector<FlagPath>{{"--config", args.config}, {"--robot", args.robot},
                                                  {"--calibration", args.calibration}}) {
    if (!in.path.empty() && SamePath(in.path, dir)) throw ConfigError("--out: " + dir + " is also " + in.flag);
  }
}

// A resumed study's records (its folder checked to be of this study and
// shard), or the check that a new study's folder is empty.
void OpenStudyFolder(const StudyArgs& args, const Study& s, const StudyShard& shard, const Plan& plan, Records* rec) {
  const std::string& dir = args.out;
  if (!args.resume) {
    if (!DirIsEmpty(dir)) {
      throw ConfigError("--out: " + dir + " is not empty; give --resume to continue the study in it, or a new folder");
    }
    return;
  }
  if (!fs::exists(dir + "/study.json")) throw ConfigError("--resume: " + dir + " holds no study (no study.json)");
  const StudyMeta m =
      ReadMeta(dir, s, "the folder is a study of another file (or the file or --robot changed since)");
  if (!(m.shard == shard)) throw ConfigError(dir + "/study.json", FieldName(m, m.shard), "the folder is of another --shard");
  LoadRecords(dir, s, plan, rec);
}

// The calibration the time budgets use: --calibration's, a resumed study's,
// or (a budget in seconds, none given) measured now; written to the folder
// when a budget needs it. The study's inputs are written first.
StudyCalibration StudyCalibrationFor(const StudyArgs& args, const Study& s, const StudyShard& shard,
                                     const Reporter& report) {
  const std::string& dir = args.out;
  StudyCalibration cal;
  if (!args.calibration.empty()) {
    cal = ReadCalibration(args.calibration, s);
  } else if (args.resume && fs::exists(dir + "/calibration.json")) {
    cal = ReadCalibration(dir + "/calibration.json", s);
  }
  WriteStudyInputs(dir, s, s.robot_file, shard);
  // The time budgets become numbers of evaluations, measured once, so that
  // the jobs are functions of their requests (and reruns give the same fronts).
  if (s.NeedsCalibration() && cal.seconds_per_evaluation.empty()) cal = Calibrate(s, report);
  if (s.NeedsCalibration()) WriteFileAtomic(dir + "/calibration.json", FileText(cal));
  return cal;
}

// What the study will run, before it starts.
void SayPlan(const Study& s, const Plan& plan, const StudyArgs& args, const StudyShard& shard, const Cluster& cluster,
             int to_run, int workers, const Reporter& report) {
  const long mine = std::count_if(plan.points.begin(), plan.points.end(), [](const Point& p) { return p.mine; });
  const std::string share = shard.n > 1 ? " (shard " + args.shard + ")" : "";
  const char* unit = cluster.mpi() ? (workers == 1 ? "MPI rank" : "MPI ranks") : (workers == 1 ? "thread" : "threads");
  report.Note("%zu controllers x %zu weights x %zu budgets = %ld points%s, %d jobs to run on %d %s",
              s.controllers.size(), s.weights.size(), s.budgets.size(), mine, share.c_str(), to_run, workers, unit);
}

// A job that finished: its record, and for a validation the point's gain
// set and the fronts so far, so that a study killed at any moment (a rank
// lost: mpirun ends every process) still says what it has and lacks.
void Finished(const std::string& dir, const Study& s, const StudyCalibration& cal, const Plan& plan, int job,
              const std::string& result, double seconds, int worker, Records* rec, const Reporter& report) {
  if (plan.Kind(job) == StudyJobKind::kTune) {
    rec->result[job] = json::parse(result);
  } else {
    rec->judged[job] = ParseValidationJobResult(result);
  }
  rec->seconds[job] = seconds;
  rec->worker[job] = worker;
  WriteRecord(dir, s, plan, *rec, job);
  if (plan.Kind(job) == StudyJobKind::kValidate) {
    WritePointGains(dir, s, plan, *rec, plan.point_of[job], &report);
    WriteResults(dir, s, cal, plan, *rec, nullptr, false, report);
  }
}

}  // namespace

int RunStudy(const StudyArgs& args) {
  ClusterScope scope;
  const Study s = ReadStudy(args.config, args.robot);
  const StudyShard shard = ParseShard(args.shard);
  Plan plan = MakePlan(s, shard);
  const auto run_job = [&](const std::string& request) {
    const json r = RunJob(s, ParseStudyJobRequest(request), InterruptFlag());
    return r.is_null() ? std::string() : r.dump();
  };
  // A worker rank: wait for the coordinator's word, then serve jobs.
  if (scope.ServeIfWorker(plan.graph, run_job, InterruptFlag())) return 0;
  Cluster* cluster = &scope.cluster();
  Reporter report("study", args.quiet);
  const std::string& dir = args.out;
  CheckStudyFlags(args, *cluster, shard);
  Records rec(plan.graph.size());
  OpenStudyFolder(args, s, shard, plan, &rec);
  const StudyCalibration cal = StudyCalibrationFor(args, s, shard, report);
  for (int j = 0; j < plan.graph.size(); ++j) plan.graph.done[j] = plan.graph.done[j] || rec.Done(j);
  const int to_run = static_cast<int>(std::count(plan.graph.done.begin(), plan.graph.done.end(), false));
  const int workers = cluster->Workers(args.threads);
  SayPlan(s, plan, args, shard, *cluster, to_run, workers, report);
  scope.Go();

  JobHooks hooks;
  hooks.request = [&](int job) { return WriteFields(Request(s, cal, plan, rec, job)).dump(); };
  hooks.run = run_job;
  int done = 0;
  hooks.finished = [&](int job, const std::string& result, double seconds, int worker) {
    if (result.empty()) return;
    Finished(dir, s, cal, plan, job, result, seconds, worker, &rec, report);
    char detail[64];
    std::snprintf(detail, sizeof detail, ": %.1f s on %s %d", seconds, cluster->mpi() ? "rank" : "worker", worker);
    report.Progress(++done, to_run, plan.name[job] + detail);
  };
  const Stopwatch watch;
  const JobsOutcome outcome = cluster->Run(plan.graph, hooks, args.threads, InterruptFlag());
  const StudyScaling scaling = Scaling(plan, rec, watch.Seconds(), workers, cluster->kind());
  report.EndProgress();
  const Results results = WriteResults(dir, s, cal, plan, rec, &scaling, args.figures, report);
  report.Text("%s", results.summary.c_str());
  report.Result("wrote %s/{front.json,summary.md,fronts.png,fronts.svg,scaling.json} and gains/", dir.c_str());
  if (outcome.interrupted || outcome.unfinished > 0) {
    report.Error("stopped with %d of %d jobs unfinished; %s keeps every finished one (continue with --resume)",
                 outcome.unfinished, to_run, dir.c_str());
    return outcome.interrupted ? 130 : 1;
  }
  return 0;
}

namespace {

// The shards' records, each folder checked to be of the study `s` (read from
// the first), all with one calibration (*calibration: none without one).
Records ReadShards(const MergeArgs& args, const Study& s, const Plan& plan,
                   std::optional<StudyCalibration>* calibration) {
  const std::string& first = args.shards.front();
  Records rec(plan.graph.size());
  for (const std::string& d : args.shards) {
    if (SamePath(d, args.out)) throw ConfigError("--out: " + args.out + " is also one of the shards");
    if (!fs::exists(d + "/study.json")) throw ConfigError(d + ": not a study folder (no study.json)");
    ReadMeta(d, s, "a study of another file than " + first + "'s");
    const std::string path = d + "/calibration.json";
    std::optional<StudyCalibration> c;
    if (fs::exists(path)) c = ReadCalibration(path, s);
    if (&d == &first) *calibration = c;
    if (c.has_value() != calibration->has_value() || (c && FileText(*c) != FileText(**calibration))) {
      const StudyCalibration any;
      throw ConfigError(path, FieldName(any, any.seconds_per_evaluation),
                        "differs from " + first + "'s: run every shard with one --calibration file");
    }
    Records r(plan.graph.size());
    LoadRecords(d, s, plan, &r);
    for (int j = 0; j < plan.graph.size(); ++j) rec.Take(r, j);
  }
  return rec;
}

}  // namespace

int RunMerge(const MergeArgs& args) {
  if (args.shards.empty()) throw ConfigError("merge: expected the shards' folders");
  Reporter report("merge", args.quiet);
  const std::string& first = args.shards.front();
  if (!fs::exists(first + "/study.json")) throw ConfigError(first + ": not a study folder (no study.json)");
  const std::string robot = fs::exists(first + "/" + kRobotCopy) ? first + "/" + kRobotCopy : "";
  const Study s = ReadStudy(first + "/" + kConfigCopy, robot);
  const Plan plan = MakePlan(s, StudyShard{});
  std::optional<StudyCalibration> calibration;
  const Records rec = ReadShards(args, s, plan, &calibration);
  if (!DirIsEmpty(args.out)) throw ConfigError("--out: " + args.out + " is not empty; give a new folder");
  WriteStudyInputs(args.out, s, robot, StudyShard{});
  if (calibration) WriteFileAtomic(args.out + "/calibration.json", FileText(*calibration));
  for (int j = 0; j < plan.graph.size(); ++j) {
    if (!rec.Done(j)) continue;
    WriteRecord(args.out, s, plan, rec, j);
    if (plan.Kind(j) == StudyJobKind::kValidate) WritePointGains(args.out, s, plan, rec, plan.point_of[j]);
  }
  const StudyScaling scaling = Scaling(plan, rec, 0.0, static_cast<int>(args.shards.size()), "shards");
  const Results results =
      WriteResults(args.out, s, calibration.value_or(StudyCalibration()), plan, rec, &scaling, args.figures, report);
  report.Text("%s", results.summary.c_str());
  report.Result("wrote %s", args.out.c_str());
  return results.front.complete ? 0 : 1;
}

}  // namespace fassmc
