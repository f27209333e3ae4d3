// Bound-constrained minimization with NLopt, the one wrapper of the project:
// the gain search (tuning/) and the excitation design (identification/) both
// call it. It keeps the best point it has evaluated whatever happens, and
// stops on an interrupt flag checked before every evaluation. No NLopt type
// appears here: algorithms go by NLopt's names ("LD_LBFGS", "LN_SBPLX", ...).
#pragma once

#include <atomic>
#include <exception>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "common/fields.h"

namespace fassmc {

struct MinimizeOptions {
  std::string algorithm = "LN_SBPLX";   // NLopt's name of the algorithm
  std::string local_algorithm;          // of a multistart's local searches ("" for none)
  int maxeval = 0;                      // evaluations; 0: no limit
  double maxtime = 0.0;                 // [s]; 0: no limit
  double ftol_rel = 0.0;                // relative tolerances (also the local search's); 0: off
  double xtol_rel = 0.0;
  std::optional<unsigned> seed;         // of NLopt's random numbers; empty: left as they are
};

// Why a search ended.
enum class StopReason {
  kConverged,    // a tolerance (ftol, xtol) or NLopt's own success
  kMaxEval,      // the evaluation budget is spent
  kMaxTime,      // the time limit is reached
  kInterrupted,  // the interrupt flag stopped it
  kRoundoff,     // round-off errors limited the progress
  kFailed,       // NLopt failed, or the objective threw (MinimizeResult::error)
};
template <>
struct EnumTable<StopReason> {
  static constexpr const char* kNoun = "stop reason";
  static constexpr std::array<std::pair<StopReason, const char*>, 6> kEntries{
      {{StopReason::kConverged, "converged"},
       {StopReason::kMaxEval, "maxeval"},
       {StopReason::kMaxTime, "maxtime"},
       {StopReason::kInterrupted, "interrupted"},
       {StopReason::kRoundoff, "roundoff"},
       {StopReason::kFailed, "failed"}}};
};
inline const char* StopReasonName(StopReason r) { return EnumName(r); }

struct MinimizeResult {
  std::vector<double> x_best;    // the best point evaluated; x0 before any evaluation
  double f_best = std::numeric_limits<double>::infinity();
  int evaluations = 0;           // completed evaluations of the objective
  StopReason stop_reason = StopReason::kFailed;
  std::string message;           // NLopt's own outcome, for the record
  std::exception_ptr error;      // what the objective threw, if it did (the search stopped there)
};

// f(x, grad) returns the objective and, when grad is not null (gradient-based
// algorithms), fills the gradient (grad arrives sized to x, filled with 0).
using MinimizeObjective = std::function<double(const std::vector<double>& x, std::vector<double>* grad)>;

// Minimizes f within [lower, upper] from x0 (clamped into the bounds). Once
// *interrupt is set the search stops before the next evaluation (kInterrupted).
// An exception from f stops the search and is kept in `error`, never thrown
// through NLopt; an evaluation that threw does not count. Throws
// std::invalid_argument when NLopt rejects the settings (an unknown
// algorithm, bounds of the wrong size).
MinimizeResult NloptMinimize(const MinimizeObjective& f, const std::vector<double>& x0,
                             const std::vector<double>& lower, const std::vector<double>& upper,
                             const MinimizeOptions& opt, const std::atomic<bool>* interrupt = nullptr);

}  // namespace fassmc
