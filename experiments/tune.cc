// fassmc tune and fassmc gradcheck: a tuning job's search with NLopt, and the
// check of its exact gradient against central differences.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>

#include "commands.h"
#include "interrupt.h"
#include "common/version.h"
#include "io/files.h"
#include "io/run_output.h"
#include "io/sha256.h"
#include "io/tuning_config.h"
#include "metrics/metrics.h"
#include "models/registry.h"
#include "tuning/problem.h"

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

template <class Tag>
tuning::TuningProblem<Tag> MakeProblem(const TuningJob& job) {
  return tuning::TuningProblem<Tag>(job.base.robot, job.base.controller,
                                    tuning::MakeTunables(job.base.controller, job.groups, job.bounds), job.scenarios,
                                    job.cost);
}

template <class Tag>
int Tune(const TuningJob& job, const TuneArgs& args) {
  using Mech = typename Tag::template Of<double>;
  const tuning::TuningProblem<Tag> problem = MakeProblem<Tag>(job);
  const auto& tunables = problem.tunables();
  const std::vector<double> x0 = tuning::StartVector(tunables);
  std::vector<double> lower, upper;
  tuning::VectorBounds(tunables, &lower, &upper);
  const bool gradient = job.search.NeedsGradient();
  std::string last_reason;
  auto objective = [&](const std::vector<double>& x, std::vector<double>* grad) {
    std::string why;
    const double J = grad ? problem.CostAndGradient(x, grad, &why) : problem.Cost(x, &why);
    if (!why.empty()) last_reason = why;
    return J;
  };
  if (!args.quiet) {
    std::fprintf(stderr, "fassmc tune: %s, %zu tunables, %zu scenarios, %s (%s), at most %d evaluations / %.0f s\n",
                 job.base.controller.type.c_str(), tunables.size(), job.scenarios.size(),
                 job.search.algorithm.c_str(), gradient ? "exact gradients" : "derivative-free",
                 job.search.maxeval, job.search.maxtime);
  }
  auto progress = [&](const tuning::SearchProgress& p) {
    if (args.quiet) return;
    const double left_eval = (job.search.maxeval - p.evaluation) / std::max(p.evaluations_per_second, 1e-9);
    const double left = std::min(job.search.maxtime - p.elapsed, left_eval);
    std::fprintf(stderr, "\r  evaluation %4d  cost %.6g  best %.6g  %.1f eval/s  at most %.0f s left   ", p.evaluation,
                 p.cost, p.best_cost, p.evaluations_per_second, std::max(0.0, left));
    std::fflush(stderr);
  };
  // SIGINT / SIGTERM stop the search; the best gains so far are still written.
  const tuning::SearchResult r = [&] {
    const InterruptScope interrupt;
    return tuning::Search(objective, x0, lower, upper, job.search, interrupt.flag(), progress);
  }();
  if (!args.quiet) std::fprintf(stderr, "\n");

  // The gain set: the tuned controller, costs and metrics before and after, provenance.
  const std::vector<double> best = problem.Values(r.x_best);
  const ControllerOptions tuned = tuning::WithValues(job.base.controller, tunables, best);
  nlohmann::json g;
  g["fassmc_gain_set"] = 1;
  g["robot"] = {{"type", job.base.robot.type}, {"num_joints", job.base.robot.num_chains()}};
  // The full robot the controller was tuned on: the model it runs on when loaded.
  g["model"] = RobotToJson(job.base.robot);
  g["controller"] = ControllerToJson(tuned);
  g["cost_start"] = r.cost_start;
  g["cost_end"] = r.cost_best;
  nlohmann::json scen = nlohmann::json::array();
  std::vector<double> J0, J1;
  std::string why;
  problem.Cost(x0, &why, &J0);
  problem.Cost(r.x_best, &why, &J1);
  for (size_t s = 0; s < job.scenarios.size(); ++s) {
    scen.push_back({{"name", job.scenarios[s].name},
                    {"cost_before", J0[s]},
                    {"cost_after", J1[s]},
                    {"metrics_before", ScenarioMetrics<Mech>(job.base.robot, job.base.controller, job.scenarios[s])},
                    {"metrics_after", ScenarioMetrics<Mech>(job.base.robot, tuned, job.scenarios[s])}});
  }
  g["scenarios"] = scen;
  nlohmann::json tj = nlohmann::json::array();
  for (size_t k = 0; k < tunables.size(); ++k) {
    tj.push_back({{"name", tunables[k].name}, {"start", tunables[k].value}, {"end", best[k]},
                  {"lower", tunables[k].lower}, {"upper", tunables[k].upper}, {"log_space", tunables[k].log_space}});
  }
  g["tunables"] = tj;
  g["algorithm"] = job.search.algorithm;
  if (job.search.algorithm == "G_MLSL_LDS") g["local_algorithm"] = job.search.local_algorithm;
  g["gradient"] = gradient ? "automatic differentiation" : "none";
  g["evaluations"] = r.evaluations;
  g["wall_time_s"] = r.wall_time;
  g["stop_reason"] = tuning::SearchStopName(r.stop_reason);
  // When the search first came within 1 % of the best cost it found.
  for (const auto& h : r.history) {
    if (h[2] <= r.cost_best * 1.01) {
      g["within_1pct_of_best"] = {{"evaluation", h[0]}, {"wall_time_s", h[1]}};
      break;
    }
  }
  nlohmann::json hist = nlohmann::json::array();
  for (const auto& h : r.history) hist.push_back({{"evaluation", h[0]}, {"wall_time_s", h[1]}, {"best_cost", h[2]}});
  g["history"] = hist;
  if (!last_reason.empty()) g["last_failed_run"] = last_reason;
  g["cost"] = {{"error", job.cost.error}, {"weight_error", job.cost.weight_error}, {"time_weight", job.cost.time_weight},
               {"weight_energy", job.cost.weight_energy}, {"weight_chattering", job.cost.weight_chattering},
               {"aggregate", job.cost.aggregate}};
  g["provenance"] = {{"config", job.file}, {"config_sha256", Sha256Hex(job.config_text)},
                     {"fassmc_version", kVersion}, {"git_commit", kGitCommit}, {"seed", job.search.seed}};
  if (!job.robot_file.empty()) g["provenance"]["robot_file"] = job.robot_file;
  WriteFileAtomic(args.out, g.dump(2) + "\n");
  if (!args.quiet) {
    std::printf("fassmc tune: cost %.6g -> %.6g (%s after %d evaluations, %.1f s); wrote %s\n", r.cost_start,
                r.cost_best, tuning::SearchStopName(r.stop_reason), r.evaluations, r.wall_time, args.out.c_str());
  }
  return r.stop_reason == StopReason::kInterrupted ? 130 : 0;
}

template <class Tag>
int Gradcheck(const TuningJob& job, const GradcheckArgs& args) {
  const tuning::TuningProblem<Tag> problem = MakeProblem<Tag>(job);
  const auto& tunables = problem.tunables();
  const std::vector<double> x = tuning::StartVector(tunables);
  std::string why;
  std::vector<double> grad;
  const auto t0 = std::chrono::steady_clock::now();
  const double J = problem.CostAndGradient(x, &grad, &why);
  const double t_ad = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!why.empty()) throw std::runtime_error("the run at the starting gains failed: " + why);
  nlohmann::json out;
  out["cost"] = J;
  out["tunables"] = nlohmann::json::array();
  double worst = 0.0;
  std::printf("%-16s %16s %16s %12s\n", "tunable", "ad", "fd", "rel_error");
  for (size_t k = 0; k < tunables.size(); ++k) {
    const double h = job.fd_step * std::max(1.0, std::abs(x[k]));
    std::vector<double> xp = x, xm = x;
    xp[k] += h;
    xm[k] -= h;
    const double fd = (problem.Cost(xp, &why) - problem.Cost(xm, &why)) / (2 * h);
    const double abs_err = std::abs(grad[k] - fd);
    const double rel = abs_err <= 1e-9 ? 0.0 : abs_err / std::max(std::abs(fd), std::abs(grad[k]));
    worst = std::max(worst, rel);
    std::printf("%-16s %16.9g %16.9g %12.3g\n", tunables[k].name.c_str(), grad[k], fd, rel);
    out["tunables"].push_back({{"name", tunables[k].name}, {"ad", grad[k]}, {"fd", fd}, {"rel_error", rel},
                               {"abs_error", abs_err}, {"log_space", tunables[k].log_space}});
  }
  out["max_rel_error"] = worst;
  out["fd_step"] = job.fd_step;
  out["gradient_time_s"] = t_ad;
  std::printf("max relative error %.3g (relative errors under an absolute difference of 1e-9 count as 0)\n", worst);
  if (!args.out.empty()) WriteFileAtomic(args.out, out.dump(2) + "\n");
  return 0;
}

}  // namespace

int RunTune(const TuneArgs& args) {
  const TuningJob job = ReadTuningJob(args.config, args.robot);
  int status = 0;
  DispatchMechanism(job.base.robot.type, [&](auto tag) { status = Tune<decltype(tag)>(job, args); });
  return status;
}

int RunGradcheck(const GradcheckArgs& args) {
  TuningJob job = ReadTuningJob(args.config, args.robot);
  if (job.base.controller.type == "smc" || job.base.controller.type == "sync_smc") {
    throw ConfigError(args.config + ": controller.type: " + job.base.controller.type +
                      " uses sign(), which has no derivative; gradcheck needs smc_bl or fassmc");
  }
  int status = 0;
  DispatchMechanism(job.base.robot.type, [&](auto tag) { status = Gradcheck<decltype(tag)>(job, args); });
  return status;
}

}  // namespace fassmc
