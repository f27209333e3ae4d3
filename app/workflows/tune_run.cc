// One search of `job` and its gain set: tune's and every study tuning's
// (docs/tuning.md).
#include "app/workflows/tune_run.h"

#include <algorithm>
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
nlohmann::json ScenarioMetrics(const RobotParams<double>& robot, const ControllerOptions& c,
                               const tuning::TuningScenario& sc) {
  const ActiveJointModel<Mech> model(robot), plant(sc.plant_params);
  auto controller = MakeController<Mech>(c, model);
  const SimResult<Mech> run = Simulate(plant, sc.plant, model, controller.get(), sc.trajectory, sc.sim);
  nlohmann::json m = MetricsToJson(CalcTrackingMetrics(run));
  m["status"] = SimStatusName(run.status);
  return m;
}

// One search of `job` and its gain set: tune's and every study tuning's.
template <class Tag>
TuneRunResult RunTuningOf(const TuningJob& job, const TuneRunOptions& o) {
  using Mech = typename Tag::template Of<double>;
  const tuning::TuningProblem<Tag> problem = MakeProblem<Tag>(job, o.threads);
  const auto& tunables = problem.tunables();
  const std::vector<double> start = tuning::StartVector(tunables);
  const std::vector<double>& x0 = o.x0.empty() ? start : o.x0;
  std::vector<double> lower, upper;
  tuning::VectorBounds(tunables, &lower, &upper);
  const bool gradient = job.search.NeedsGradient();
  std::string last_reason;
  double gradient_s = 0.0;  // time in gradient evaluations, and their number
  int gradients = 0;
  auto objective = [&](const std::vector<double>& x, std::vector<double>* grad) {
    std::string why;
    const Stopwatch watch;
    const double J = grad ? problem.CostAndGradient(x, grad, &why) : problem.Cost(x, &why);
    if (grad) {
      gradient_s += watch.Seconds();
      ++gradients;
    }
    if (!why.empty()) last_reason = why;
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
  outcome.gradient = gradient;
  outcome.last_failed_run = last_reason;
  outcome.scenarios = nlohmann::json::array();
  std::vector<double> J0, J1;
  std::string why;
  const Stopwatch cost_watch;
  problem.Cost(x0, &why, &J0);
  const double cost_s = cost_watch.Seconds();
  if (gradients > 0 && cost_s > 0) outcome.gradient_cost_evaluations = gradient_s / gradients / cost_s;
  problem.Cost(r.x_best, &why, &J1);
  for (size_t s = 0; s < job.scenarios.size(); ++s) {
    outcome.scenarios.push_back(
        {{"name", job.scenarios[s].name},
         {"cost_before", J0[s]},
         {"cost_after", J1[s]},
         {"metrics_before", ScenarioMetrics<Mech>(job.base.robot, from, job.scenarios[s])},
         {"metrics_after", ScenarioMetrics<Mech>(job.base.robot, outcome.tuned, job.scenarios[s])}});
  }
  return {r, GainSetToJson(job, outcome)};
}

}  // namespace

TuneRunResult RunTuning(const TuningJob& job, const TuneRunOptions& options) {
  TuneRunResult r;
  DispatchMechanism(job.base.robot.type, [&](auto tag) { r = RunTuningOf<decltype(tag)>(job, options); });
  return r;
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
  DispatchMechanism(job.base.robot.type, [&](auto tag) {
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
