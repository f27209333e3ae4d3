// The NLopt wrapper of the core: the first evaluation is x0 clamped into the
// bounds, the best point is the lowest value evaluated, an exception from
// the objective stops the search and is kept (never thrown through NLopt),
// and the stop reasons have one name each.
#include <gtest/gtest.h>

#include <stdexcept>

#include "optim/nlopt_minimize.h"

namespace fassmc {
namespace {

double Bowl(const std::vector<double>& x) { return (x[0] - 0.25) * (x[0] - 0.25) + (x[1] + 0.5) * (x[1] + 0.5); }

TEST(NloptMinimizeTest, StartsFromTheClampedStartAndKeepsTheLowestValue) {
  std::vector<std::vector<double>> seen;
  std::vector<double> values;
  const MinimizeObjective f = [&](const std::vector<double>& x, std::vector<double>* grad) {
    EXPECT_EQ(grad, nullptr) << "a derivative-free algorithm asks for no gradient";
    seen.push_back(x);
    values.push_back(Bowl(x));
    return values.back();
  };
  MinimizeOptions opt;
  opt.algorithm = "LN_SBPLX";
  opt.maxeval = 40;
  const MinimizeResult r = NloptMinimize(f, {3.0, -0.2}, {-1.0, -1.0}, {1.0, 1.0}, opt);
  ASSERT_FALSE(seen.empty());
  EXPECT_EQ(seen[0], (std::vector<double>{1.0, -0.2}));
  EXPECT_EQ(r.evaluations, static_cast<int>(seen.size()));
  size_t best = 0;
  for (size_t k = 0; k < values.size(); ++k) if (values[k] < values[best]) best = k;
  EXPECT_EQ(r.f_best, values[best]);
  EXPECT_EQ(r.x_best, seen[best]);
  EXPECT_EQ(r.stop_reason, StopReason::kMaxEval);
}

TEST(NloptMinimizeTest, AnExceptionFromTheObjectiveIsKeptAndStopsTheSearch) {
  int calls = 0;
  const MinimizeObjective f = [&](const std::vector<double>& x, std::vector<double>*) {
    if (++calls == 4) throw std::runtime_error("objective broke");
    return Bowl(x);
  };
  MinimizeOptions opt;
  opt.maxeval = 100;
  MinimizeResult r;
  ASSERT_NO_THROW(r = NloptMinimize(f, {0.0, 0.0}, {-1.0, -1.0}, {1.0, 1.0}, opt));
  EXPECT_EQ(r.stop_reason, StopReason::kFailed);
  EXPECT_EQ(r.evaluations, 3);
  EXPECT_EQ(calls, 4) << "nothing evaluated after the exception";
  ASSERT_TRUE(r.error);
  EXPECT_THROW(std::rethrow_exception(r.error), std::runtime_error);
  // Without the exception the search goes on (the check above can fail).
  calls = -1000;
  const MinimizeResult ok = NloptMinimize(f, {0.0, 0.0}, {-1.0, -1.0}, {1.0, 1.0}, opt);
  EXPECT_FALSE(ok.error);
  EXPECT_GT(ok.evaluations, 3);
}

TEST(NloptMinimizeTest, UnknownAlgorithmsAreRejected) {
  MinimizeOptions opt;
  opt.algorithm = "LN_NOPE";
  const MinimizeObjective f = [](const std::vector<double>& x, std::vector<double>*) { return Bowl(x); };
  EXPECT_THROW(NloptMinimize(f, {0.0, 0.0}, {-1.0, -1.0}, {1.0, 1.0}, opt), std::invalid_argument);
}

TEST(NloptMinimizeTest, EveryStopReasonHasItsName) {
  EXPECT_STREQ(StopReasonName(StopReason::kConverged), "converged");
  EXPECT_STREQ(StopReasonName(StopReason::kMaxEval), "maxeval");
  EXPECT_STREQ(StopReasonName(StopReason::kMaxTime), "maxtime");
  EXPECT_STREQ(StopReasonName(StopReason::kInterrupted), "interrupted");
  EXPECT_STREQ(StopReasonName(StopReason::kRoundoff), "roundoff");
  EXPECT_STREQ(StopReasonName(StopReason::kFailed), "failed");
}

}  // namespace
}  // namespace fassmc
