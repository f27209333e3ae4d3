// One search of `job` and its gain set: tune's and every study tuning's
// (docs/tuning.md).
#include "app/workflows/tune_run.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "common/stopwatch.h"
#include "controllers/controller_factory.h"
#include "metrics/metrics.h"
#include "models/registry.h"
#include "sim/simulator.h"

namespace fassmc {
namespace {

// The metrics of one scenario under a controller (RK4, double).
template <class Mech>
RunOutcome ScenarioMetrics(const RobotParams<double>& robot, const ControllerOptions& c, const tuning::TuningScenario& sc) {
  const ActiveJointModel<Mech> model(robot), plant(sc.plant_params);
  auto controller = MakeController<Mech>(c, model);
  const SimResult<Mech> run = Simulate(plant, sc.plant, model, controller.get(), sc.trajectory, sc.sim);
  return MakeRunOutcome(CalcTrackingMetrics(run), run.status);
}

// What the search's objective measured besides the cost: the reason of the
// last failed run, and the time in gradient evaluations and their number.
struct ObjectiveRecord {
  std::string last_reason;
  double gradient_s = 0.0;
  int gradients = 0;
};

// The gain set's costs and metrics, before (at x0, the controller `from`)
// and after (at the search's best), per scenario; and what one gradient
// cost in cost evaluations.
template <class Tag>
void MeasureOutcome(const TuningJob& job, const tuning::TuningProblem<Tag>& problem, const std::vector<double>& x0,
                    const ControllerOptions& from, const ObjectiveRecord& rec, TuneOutcome* outcome) {
  using Mech = typename Tag::template Of<double>;
  std::vector<double> J0, J1;
  std::string why;
  const Stopwatch cost_watch;
  problem.Cost(x0, &why, &J0);
  const double cost_s = cost_watch.Seconds();
  if (rec.gradients > 0 && cost_s > 0) outcome->gradient_cost_evaluations = rec.gradient_s / rec.gradients / cost_s;
  problem.Cost(outcome->search.x_best, &why, &J1);
  for (size_t s = 0; s < job.scenarios.size(); ++s) {
    outcome->scenarios.push_back({job.scenarios[s].name, J0[s], J1[s],
                                  ScenarioMetrics<Mech>(job.base.robot, from, job.scenarios[s]),
                                  ScenarioMetrics<Mech>(job.base.robot, outcome->tuned, job.scenarios[s])});
  }
}

// One search of `job` and its gain set: tune's and every study tuning's.
template <class Tag>
TuneRunResult RunTuningOf(const TuningJob& job, const TuneRunOptions& o) {
  const tuning::TuningProblem<Tag> problem = MakeProblem<Tag>(job, o.threads);
  const auto& tunables = problem.tunables();
  const std::vector<double> start = tuning::StartVector(tunables);
  const std::vector<double>& x0 = o.x0.empty() ? start : o.x0;
  std::vector<double> lower, upper;
  tuning::VectorBounds(tunables, &lower, &upper);
  ObjectiveRecord rec;
  auto objective = [&](const std::vector<double>& x, std::vector<double>* grad) {
    std::string why;
    const Stopwatch watch;
    const double J = grad ? problem.CostAndGradient(x, grad, &why) : problem.Cost(x, &why);
    if (grad) {
      rec.gradient_s += watch.Seconds();
      ++rec.gradients;
    }
    if (!why.empty()) rec.last_reason = why;
    return J;
  };
  const tuning::SearchResult r =
      tuning::Search(objective, x0, lower, upper, job.search, o.interrupt, o.progress, o.replay, o.on_evaluation);

  // The gain set: the tuned controller, costs and metrics before and after, provenance.
  const ControllerOptions from =
      o.x0.empty() ? job.base.controller : tuning::WithValues(job.base.controller, tunables, problem.Values(x0));
  TuneOutcome outcome;
  outcome.tunables = tunables;
  outcome.best = problem.Values(r.x_best);
  outcome.tuned = tuning::WithValues(job.base.controller, tunables, outcome.best);
  outcome.search = r;
  outcome.gradient = job.search.NeedsGradient();
  outcome.last_failed_run = rec.last_reason;
  outcome.on_bounds = FindOnBounds(tunables, r.x_best);
  MeasureOutcome(job, problem, x0, from, rec, &outcome);
  return {r, MakeGainSet(job, outcome)};
}

}  // namespace

TuneRunResult RunTuning(const TuningJob& job, const TuneRunOptions& options) {
  TuneRunResult r;
  DispatchRobot(job.base.robot, [&](auto tag) { r = RunTuningOf<decltype(tag)>(job, options); });
  return r;
}

std::optional<TuningStart> RunTuningStart(const TuningJob& job, unsigned seed, int start,
                                          const std::atomic<bool>* interrupt) {
  TuneRunOptions o;
  o.threads = 1;
  o.interrupt = interrupt;
  o.x0 = StartPoint(job, seed, start);
  TuneRunResult r = RunTuning(job, o);
  if (r.search.stop_reason == StopReason::kInterrupted) return std::nullopt;
  TuningStart t;
  t.cost = r.search.cost_best;
  t.evaluations = r.search.evaluations;
  t.stop_reason = tuning::SearchStopName(r.search.stop_reason);
  for (const TunedValue& v : r.gain_set.tunables) t.values.push_back(v.end);
  t.gain_set = std::move(r.gain_set);
  return t;
}

int BestStart(const std::map<int, double>& costs) {
  int best = -1;
  for (const auto& [k, cost] : costs) {
    if (best < 0 || cost < costs.at(best)) best = k;
  }
  return best;
}

std::vector<OnBound> FindOnBounds(const std::vector<tuning::Tunable>& tunables, const std::vector<double>& x) {
  std::vector<double> lower, upper;
  tuning::VectorBounds(tunables, &lower, &upper);
  std::vector<OnBound> out;
  for (size_t k = 0; k < tunables.size() && k < x.size(); ++k) {
    const double span = upper[k] - lower[k];
    const auto near = [&](double bound) { return std::abs(x[k] - bound) <= 1e-9 * std::max(std::abs(bound), span); };
    const double value = tuning::TunableValue(tunables[k], x[k]);
    if (near(lower[k])) {
      out.push_back({tunables[k].name, BoundSide::kLower, value});
    } else if (near(upper[k])) {
      out.push_back({tunables[k].name, BoundSide::kUpper, value});
    }
  }
  return out;
}

void WarnOnBounds(const Reporter& reporter, const std::vector<OnBound>& on_bounds, const std::string& whose) {
  for (const OnBound& b : on_bounds) {
    // The group's bounds are tuning.bounds' to widen, but the centres': theirs
    // follow their spacing, so that they stay ordered.
    const std::string group = b.name.substr(0, b.name.find('['));
    const std::string hint = group == "centers"
                                 ? "a centre keeps within 0.45 of its spacing, so that the centres stay ordered"
                                 : "consider widening tuning.bounds." + group;
    reporter.Warning("%s%s ended on its %s bound (%.6g): the bound, not the cost, stopped it; %s",
                     whose.empty() ? "" : (whose + ": ").c_str(), b.name.c_str(), EnumName(b.bound), b.value,
                     hint.c_str());
  }
}

void SearchBounds(const TuningJob& job, std::vector<double>* lower, std::vector<double>* upper,
                  std::vector<double>* start) {
  const std::vector<tuning::Tunable> tunables = tuning::MakeTunables(job.base.controller, job.groups, job.bounds);
  tuning::VectorBounds(tunables, lower, upper);
  *start = tuning::StartVector(tunables);
}

std::vector<double> StartPoint(const TuningJob& job, unsigned seed, int start) {
  std::vector<double> lower, upper, x;
  SearchBounds(job, &lower, &upper, &x);
  if (start == 0) return x;
  std::seed_seq seq{seed, static_cast<unsigned>(job.base.controller.type), static_cast<unsigned>(start)};
  std::mt19937_64 rng(seq);
  for (size_t k = 0; k < x.size(); ++k) {
    const double u = std::generate_canonical<double, 64>(rng);
    x[k] = lower[k] + u * (upper[k] - lower[k]);
  }
  return x;
}

double TimeEvaluation(const TuningJob& job, int repeats) {
  double best = std::numeric_limits<double>::infinity();
  DispatchRobot(job.base.robot, [&](auto tag) {
    const auto problem = MakeProblem<decltype(tag)>(job, 1);
    const std::vector<double> x = tuning::StartVector(problem.tunables());
    std::vector<double> grad;
    std::string why;
    for (int k = 0; k < std::max(1, repeats); ++k) {
      const Stopwatch watch;
      if (job.search.NeedsGradient()) {
        problem.CostAndGradient(x, &grad, &why);
      } else {
        problem.Cost(x, &why);
      }
      best = std::min(best, watch.Seconds());
    }
  });
  return best;
}

}  // namespace fassmc
