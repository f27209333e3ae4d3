#include "tuning/search.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "common/stopwatch.h"

namespace fassmc::tuning {

const std::vector<std::string>& SearchAlgorithms() {
  static const std::vector<std::string> names{"LD_LBFGS", "LD_MMA", "LD_SLSQP", "LN_BOBYQA", "LN_SBPLX",
                                              "LN_NELDERMEAD", "GN_ISRES", "GN_CRS2_LM", "GN_DIRECT_L",
                                              "G_MLSL_LDS"};
  return names;
}


bool SearchOptions::NeedsGradient() const {
  if (algorithm == "G_MLSL_LDS") return local_algorithm.rfind("LD_", 0) == 0;
  return algorithm.rfind("LD_", 0) == 0;
}

void SearchOptions::Validate() const {
  SearchOptions copy = *this;
  CheckFields(&copy, FieldContext{});  // known algorithms, budgets, tolerances
  if (algorithm == "G_MLSL_LDS" && local_algorithm.rfind("L", 0) != 0) {
    throw FieldError("local_algorithm", "expected a local algorithm (LD_* or LN_*), got \"" + local_algorithm + "\"");
  }
}

const char* SearchStopName(StopReason r) {
  return r == StopReason::kRoundoff ? StopReasonName(StopReason::kConverged) : StopReasonName(r);
}

SearchResult Search(const Objective& f, const std::vector<double>& x0, const std::vector<double>& lower,
                    const std::vector<double>& upper, const SearchOptions& opt,
                    const std::atomic<bool>* interrupt,
                    const std::function<void(const SearchProgress&)>& progress, const SearchReplay* replay,
                    const std::function<void(const Evaluation&)>& on_evaluation) {
  MinimizeOptions m;
  m.algorithm = opt.algorithm;
  if (opt.algorithm == "G_MLSL_LDS") m.local_algorithm = opt.local_algorithm;
  m.maxeval = opt.maxeval;
  m.maxtime = opt.maxtime;
  m.ftol_rel = opt.ftol_rel;
  m.xtol_rel = opt.xtol_rel;
  m.seed = opt.seed;
  // The time the recorded run took counts against maxtime.
  const double recorded = replay && !replay->evaluations.empty() ? replay->evaluations.back().elapsed : 0.0;
  m.maxtime = std::max(opt.maxtime - recorded, 1e-3);

  // Every completed evaluation: the first cost, improvements with their time, progress.
  SearchResult r;
  r.cost_best = std::numeric_limits<double>::infinity();
  const Stopwatch watch;
  bool replaying = replay && !replay->evaluations.empty();
  auto objective = [&](const std::vector<double>& x, std::vector<double>* grad) {
    double J, elapsed;
    if (replaying && replay->evaluations[r.evaluations].x != x) {
      replaying = false;  // another path than the record's: evaluate from here on
      r.replay_diverged = true;
    }
    if (replaying) {
      const Evaluation& e = replay->evaluations[r.evaluations];
      if (grad && e.gradient.size() == x.size()) *grad = e.gradient;
      J = e.cost;
      elapsed = e.elapsed;
      ++r.replayed;
      replaying = r.replayed < static_cast<int>(replay->evaluations.size());
    } else {
      J = f(x, grad);
      elapsed = recorded + watch.Seconds();
    }
    ++r.evaluations;
    if (r.evaluations == 1) r.cost_start = J;
    if (J < r.cost_best) {
      r.cost_best = J;
      r.history.push_back({double(r.evaluations), elapsed, J});
    }
    if (progress) progress({r.evaluations, J, r.cost_best, elapsed, r.evaluations / std::max(elapsed, 1e-9)});
    if (on_evaluation) on_evaluation({x, J, grad ? *grad : std::vector<double>{}, elapsed});
    return J;
  };
  const MinimizeResult out = NloptMinimize(objective, x0, lower, upper, m, interrupt);
  r.wall_time = recorded + watch.Seconds();
  r.x_best = out.x_best;
  r.message = out.message;
  r.stop_reason = out.stop_reason;
  // An interrupt that came after the last evaluation still marks the job interrupted.
  if (interrupt && interrupt->load()) r.stop_reason = StopReason::kInterrupted;
  if (r.evaluations == 0) r.cost_best = r.cost_start;
  return r;
}

}  // namespace fassmc::tuning
