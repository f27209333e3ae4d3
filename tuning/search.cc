#include "tuning/search.h"

#include <nlopt.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace fassmc::tuning {

const std::vector<std::string>& SearchAlgorithms() {
  static const std::vector<std::string> names{"LD_LBFGS", "LD_MMA", "LD_SLSQP", "LN_BOBYQA", "LN_SBPLX",
                                              "LN_NELDERMEAD", "GN_ISRES", "GN_CRS2_LM", "GN_DIRECT_L",
                                              "G_MLSL_LDS"};
  return names;
}

namespace {
bool Known(const std::string& a) {
  const auto& n = SearchAlgorithms();
  return std::find(n.begin(), n.end(), a) != n.end();
}
std::string KnownList() {
  std::string s;
  for (const auto& a : SearchAlgorithms()) s += (s.empty() ? "" : ", ") + a;
  return s;
}
}  // namespace

bool SearchOptions::NeedsGradient() const {
  if (algorithm == "G_MLSL_LDS") return local_algorithm.rfind("LD_", 0) == 0;
  return algorithm.rfind("LD_", 0) == 0;
}

void SearchOptions::Validate() const {
  if (!Known(algorithm)) throw std::invalid_argument("algorithm: unknown algorithm \"" + algorithm + "\" (expected one of " + KnownList() + ")");
  if (algorithm == "G_MLSL_LDS" && (!Known(local_algorithm) || local_algorithm.rfind("L", 0) != 0)) {
    throw std::invalid_argument("local_algorithm: expected a local algorithm (LD_* or LN_*), got \"" + local_algorithm + "\"");
  }
  if (maxeval < 1) throw std::invalid_argument("maxeval: expected a positive number of evaluations");
  if (!(maxtime > 0)) throw std::invalid_argument("maxtime: expected a positive time [s]");
  if (!(ftol_rel >= 0) || !(xtol_rel >= 0)) throw std::invalid_argument("ftol_rel: expected non-negative tolerances");
}

SearchResult Search(const Objective& f, const std::vector<double>& x0, const std::vector<double>& lower,
                    const std::vector<double>& upper, const SearchOptions& opt,
                    const std::atomic<bool>* interrupt,
                    const std::function<void(const SearchProgress&)>& progress) {
  const unsigned n = static_cast<unsigned>(x0.size());
  nlopt::srand(opt.seed);
  nlopt::opt solver(opt.algorithm.c_str(), n);
  if (opt.algorithm == "G_MLSL_LDS") {
    nlopt::opt local(opt.local_algorithm.c_str(), n);
    local.set_ftol_rel(opt.ftol_rel);
    local.set_xtol_rel(opt.xtol_rel);
    solver.set_local_optimizer(local);
  }
  solver.set_lower_bounds(lower);
  solver.set_upper_bounds(upper);
  solver.set_maxeval(opt.maxeval);
  solver.set_maxtime(opt.maxtime);
  solver.set_ftol_rel(opt.ftol_rel);
  solver.set_xtol_rel(opt.xtol_rel);

  SearchResult r;
  r.x_best = x0;
  r.cost_best = std::numeric_limits<double>::infinity();
  const auto start = std::chrono::steady_clock::now();
  bool interrupted = false;
  struct Context {
    const Objective* f;
    SearchResult* r;
    const std::atomic<bool>* interrupt;
    bool* interrupted;
    nlopt::opt* solver;
    const std::function<void(const SearchProgress&)>* progress;
    std::chrono::steady_clock::time_point start;
  } ctx{&f, &r, interrupt, &interrupted, &solver, &progress, start};
  auto objective = [](unsigned, const double* x, double* grad, void* data) -> double {
    Context& c = *static_cast<Context*>(data);
    if (c.interrupt && c.interrupt->load()) {
      *c.interrupted = true;
      c.solver->force_stop();
      return c.r->cost_best;
    }
    const std::vector<double> xv(x, x + c.r->x_best.size());
    std::vector<double> g;
    double J;
    try {
      J = (*c.f)(xv, grad ? &g : nullptr);
    } catch (...) {
      c.solver->force_stop();  // no exception crosses the C callback
      return c.r->cost_best;
    }
    if (grad) std::copy(g.begin(), g.end(), grad);
    ++c.r->evaluations;
    if (c.r->evaluations == 1) c.r->cost_start = J;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - c.start).count();
    if (J < c.r->cost_best) {
      c.r->cost_best = J;
      c.r->x_best = xv;
      c.r->history.push_back({double(c.r->evaluations), elapsed, J});
    }
    if (*c.progress) (*c.progress)({c.r->evaluations, J, c.r->cost_best, elapsed, c.r->evaluations / std::max(elapsed, 1e-9)});
    return J;
  };
  solver.set_min_objective(objective, &ctx);
  std::vector<double> x = x0;
  for (unsigned k = 0; k < n; ++k) x[k] = std::min(std::max(x[k], lower[k]), upper[k]);
  double fx = 0.0;
  nlopt::result result = nlopt::FAILURE;
  try {
    result = solver.optimize(x, fx);
    r.message = "nlopt result " + std::to_string(static_cast<int>(result));
  } catch (const nlopt::roundoff_limited&) {
    result = nlopt::SUCCESS;
    r.message = "roundoff limited";
  } catch (const nlopt::forced_stop&) {
    result = nlopt::FORCED_STOP;
    r.message = "forced stop";
  } catch (const std::exception& e) {
    r.message = e.what();
  }
  r.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (interrupted || (interrupt && interrupt->load())) r.stop_reason = "interrupted";
  else if (result == nlopt::MAXEVAL_REACHED) r.stop_reason = "maxeval";
  else if (result == nlopt::MAXTIME_REACHED) r.stop_reason = "maxtime";
  else if (result > 0) r.stop_reason = "converged";
  else r.stop_reason = "failed";
  if (r.evaluations == 0) r.cost_best = r.cost_start;
  return r;
}

}  // namespace fassmc::tuning
