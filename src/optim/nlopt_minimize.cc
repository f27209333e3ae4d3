#include "optim/nlopt_minimize.h"

#include <nlopt.hpp>

#include <algorithm>
#include <stdexcept>

namespace fassmc {
namespace {

// What the C callback sees: the objective, the interrupt, the result it fills.
struct Context {
  const MinimizeObjective* f;
  const std::atomic<bool>* interrupt;
  nlopt::opt* solver;
  MinimizeResult* r;
  bool interrupted = false;
};

// One evaluation. An interrupt or an exception stops the search (force_stop)
// and returns the best value so far, so nothing crosses the C callback.
double Evaluate(unsigned n, const double* x, double* grad, void* data) {
  Context& c = *static_cast<Context*>(data);
  if (c.interrupt && c.interrupt->load()) {
    c.interrupted = true;
    c.solver->force_stop();
    return c.r->f_best;
  }
  const std::vector<double> xv(x, x + n);
  std::vector<double> g;
  if (grad) g.assign(n, 0.0);
  double value;
  try {
    value = (*c.f)(xv, grad ? &g : nullptr);
  } catch (...) {
    c.r->error = std::current_exception();
    c.solver->force_stop();
    return c.r->f_best;
  }
  if (grad) std::copy_n(g.begin(), std::min<size_t>(g.size(), n), grad);
  ++c.r->evaluations;
  if (value < c.r->f_best) {
    c.r->f_best = value;
    c.r->x_best = xv;
  }
  return value;
}

// The local search of a multistart, the bounds and the stopping criteria.
void Configure(const MinimizeOptions& opt, unsigned n, const std::vector<double>& lower,
               const std::vector<double>& upper, nlopt::opt* solver) {
  if (!opt.local_algorithm.empty()) {
    nlopt::opt local(opt.local_algorithm.c_str(), n);
    local.set_ftol_rel(opt.ftol_rel);
    local.set_xtol_rel(opt.xtol_rel);
    solver->set_local_optimizer(local);
  }
  solver->set_lower_bounds(lower);
  solver->set_upper_bounds(upper);
  solver->set_maxeval(opt.maxeval);
  solver->set_maxtime(opt.maxtime);
  solver->set_ftol_rel(opt.ftol_rel);
  solver->set_xtol_rel(opt.xtol_rel);
}

}  // namespace

MinimizeResult NloptMinimize(const MinimizeObjective& f, const std::vector<double>& x0,
                             const std::vector<double>& lower, const std::vector<double>& upper,
                             const MinimizeOptions& opt, const std::atomic<bool>* interrupt) {
  const unsigned n = static_cast<unsigned>(x0.size());
  if (opt.seed) nlopt::srand(*opt.seed);
  nlopt::opt solver(opt.algorithm.c_str(), n);
  Configure(opt, n, lower, upper, &solver);
  MinimizeResult r;
  r.x_best = x0;
  Context ctx{&f, interrupt, &solver, &r};
  solver.set_min_objective(Evaluate, &ctx);

  // From x0 clamped into the bounds; NLopt's outcome, its exceptions included.
  std::vector<double> x = x0;
  for (unsigned k = 0; k < n; ++k) x[k] = std::min(std::max(x[k], lower[k]), upper[k]);
  double fx = 0.0;
  nlopt::result result = nlopt::FAILURE;
  bool roundoff = false;
  try {
    result = solver.optimize(x, fx);
    r.message = "nlopt result " + std::to_string(static_cast<int>(result));
  } catch (const nlopt::roundoff_limited&) {
    roundoff = true;
    r.message = "roundoff limited";
  } catch (const nlopt::forced_stop&) {
    result = nlopt::FORCED_STOP;
    r.message = "forced stop";
  } catch (const std::exception& e) {
    r.message = e.what();
  }
  if (ctx.interrupted) r.stop_reason = StopReason::kInterrupted;
  else if (roundoff) r.stop_reason = StopReason::kRoundoff;
  else if (result == nlopt::MAXEVAL_REACHED) r.stop_reason = StopReason::kMaxEval;
  else if (result == nlopt::MAXTIME_REACHED) r.stop_reason = StopReason::kMaxTime;
  else if (result > 0) r.stop_reason = StopReason::kConverged;
  else r.stop_reason = StopReason::kFailed;
  return r;
}

}  // namespace fassmc
