// The gain search on problems with known answers: a weighted quadratic is
// minimized to its minimum by gradient-based and derivative-free algorithms,
// the search never leaves the bounds and stops on the box's corner when the
// minimum is outside, a budget of evaluations stops it with kMaxEval, an
// interrupt set before or during the search stops it with kInterrupted and
// keeps the best point, and a throwing objective stops it with kFailed.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <stdexcept>

#include "tuning/search.h"

namespace fassmc::tuning {
namespace {

// f(x) = sum_i w_i (x_i - a_i)^2, minimum 0 at a.
struct Quadratic {
  std::vector<double> a{0.3, -0.7, 1.1}, w{1.0, 4.0, 0.5};
  std::vector<std::vector<double>> seen;  // every point evaluated
  double operator()(const std::vector<double>& x, std::vector<double>* grad) {
    seen.push_back(x);
    double f = 0.0;
    if (grad) grad->assign(x.size(), 0.0);
    for (size_t i = 0; i < x.size(); ++i) {
      f += w[i] * (x[i] - a[i]) * (x[i] - a[i]);
      if (grad) (*grad)[i] = 2.0 * w[i] * (x[i] - a[i]);
    }
    return f;
  }
};

SearchResult SearchQuadratic(Quadratic* q, const SearchOptions& opt, const std::vector<double>& lower = {-2, -2, -2},
                 const std::vector<double>& upper = {2, 2, 2}, const std::atomic<bool>* interrupt = nullptr) {
  const Objective f = [q](const std::vector<double>& x, std::vector<double>* g) { return (*q)(x, g); };
  return Search(f, {1.5, 1.5, -1.5}, lower, upper, opt, interrupt, {});
}

TEST(SearchTest, QuadraticIsMinimizedWithAndWithoutGradients) {
  for (const std::string algorithm : {"LD_LBFGS", "LD_MMA", "LD_SLSQP", "LN_BOBYQA", "LN_SBPLX"}) {
    SearchOptions opt;
    opt.algorithm = algorithm;
    opt.maxeval = 2000;
    opt.ftol_rel = 0.0;
    opt.xtol_rel = 1e-10;
    Quadratic q;
    const SearchResult r = SearchQuadratic(&q, opt);
    ASSERT_EQ(r.x_best.size(), 3u);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(r.x_best[i], q.a[i], 1e-4) << algorithm << ", x[" << i << "]";
    EXPECT_LT(r.cost_best, 1e-8) << algorithm;
    EXPECT_STREQ(SearchStopName(r.stop_reason), "converged") << algorithm;
    EXPECT_EQ(r.evaluations, static_cast<int>(q.seen.size())) << algorithm;
    EXPECT_EQ(r.cost_start, q(std::vector<double>{1.5, 1.5, -1.5}, nullptr)) << algorithm;
    // The history improves monotonically and ends at the best cost.
    ASSERT_FALSE(r.history.empty());
    for (size_t k = 1; k < r.history.size(); ++k) EXPECT_LT(r.history[k][2], r.history[k - 1][2]);
    EXPECT_EQ(r.history.back()[2], r.cost_best);
  }
}

TEST(SearchTest, TheSearchStaysWithinTheBounds) {
  for (const std::string algorithm : {"LD_LBFGS", "LN_SBPLX", "GN_CRS2_LM"}) {
    SearchOptions opt;
    opt.algorithm = algorithm;
    opt.maxeval = 3000;
    Quadratic q;
    // The minimum (0.3, -0.7, 1.1) is outside in x_1 and x_2: the best point is on the faces.
    const std::vector<double> lower{-1.0, 0.0, -1.0}, upper{1.0, 1.0, 1.0};
    const SearchResult r = SearchQuadratic(&q, opt, lower, upper);
    for (const auto& x : q.seen) {
      for (int i = 0; i < 3; ++i) {
        ASSERT_GE(x[i], lower[i]) << algorithm;
        ASSERT_LE(x[i], upper[i]) << algorithm;
      }
    }
    EXPECT_NEAR(r.x_best[0], 0.3, 1e-2) << algorithm;
    EXPECT_NEAR(r.x_best[1], 0.0, 1e-2) << algorithm;
    EXPECT_NEAR(r.x_best[2], 1.0, 1e-2) << algorithm;
  }
}

TEST(SearchTest, TheEvaluationBudgetStopsTheSearch) {
  SearchOptions opt;
  opt.algorithm = "LN_SBPLX";
  opt.maxeval = 7;
  Quadratic q;
  const SearchResult r = SearchQuadratic(&q, opt);
  EXPECT_EQ(r.stop_reason, StopReason::kMaxEval);
  EXPECT_STREQ(SearchStopName(r.stop_reason), "maxeval");
  EXPECT_EQ(r.evaluations, 7);
  EXPECT_EQ(q.seen.size(), 7u);
}

TEST(SearchTest, AnInterruptBeforeTheSearchStopsItAtTheStart) {
  SearchOptions opt;
  std::atomic<bool> stop{true};
  Quadratic q;
  const SearchResult r = SearchQuadratic(&q, opt, {-2, -2, -2}, {2, 2, 2}, &stop);
  EXPECT_EQ(r.stop_reason, StopReason::kInterrupted);
  EXPECT_STREQ(SearchStopName(r.stop_reason), "interrupted");
  EXPECT_EQ(r.evaluations, 0);
  EXPECT_TRUE(q.seen.empty());
  EXPECT_EQ(r.x_best, (std::vector<double>{1.5, 1.5, -1.5})) << "the start is the best point known";
}

TEST(SearchTest, AnInterruptDuringTheSearchKeepsTheBestPoint) {
  for (const std::string algorithm : {"LD_LBFGS", "LN_SBPLX"}) {
    SearchOptions opt;
    opt.algorithm = algorithm;
    opt.ftol_rel = 0.0;
    opt.xtol_rel = 1e-12;  // so that it runs past five evaluations
    std::atomic<bool> stop{false};
    Quadratic q;
    std::vector<double> best_x;
    double best = INFINITY;
    const Objective f = [&](const std::vector<double>& x, std::vector<double>* g) {
      const double v = q(x, g);
      if (v < best) best = v, best_x = x;
      if (q.seen.size() == 5) stop = true;  // raised inside the fifth evaluation
      return v;
    };
    const SearchResult r = Search(f, {1.5, 1.5, -1.5}, {-2, -2, -2}, {2, 2, 2}, opt, &stop, {});
    EXPECT_EQ(r.stop_reason, StopReason::kInterrupted) << algorithm;
    EXPECT_EQ(r.evaluations, 5) << algorithm << ": no evaluation after the flag";
    EXPECT_EQ(q.seen.size(), 5u) << algorithm;
    EXPECT_EQ(r.cost_best, best) << algorithm;
    EXPECT_EQ(r.x_best, best_x) << algorithm;
  }
}

TEST(SearchTest, AThrowingObjectiveFailsTheSearchAndKeepsTheBestPoint) {
  SearchOptions opt;
  opt.algorithm = "LN_SBPLX";
  Quadratic q;
  const Objective f = [&](const std::vector<double>& x, std::vector<double>* g) {
    if (q.seen.size() == 3) throw std::runtime_error("boom");
    return q(x, g);
  };
  const SearchResult r = Search(f, {1.5, 1.5, -1.5}, {-2, -2, -2}, {2, 2, 2}, opt, nullptr, {});
  EXPECT_EQ(r.stop_reason, StopReason::kFailed);
  EXPECT_STREQ(SearchStopName(r.stop_reason), "failed");
  EXPECT_EQ(r.evaluations, 3);
  EXPECT_EQ(r.message, "forced stop");
  EXPECT_LE(r.cost_best, r.cost_start);
}

TEST(SearchTest, StopNamesAreTheGainSetsWords) {
  EXPECT_STREQ(SearchStopName(StopReason::kConverged), "converged");
  EXPECT_STREQ(SearchStopName(StopReason::kRoundoff), "converged");
  EXPECT_STREQ(SearchStopName(StopReason::kMaxEval), "maxeval");
  EXPECT_STREQ(SearchStopName(StopReason::kMaxTime), "maxtime");
  EXPECT_STREQ(SearchStopName(StopReason::kInterrupted), "interrupted");
  EXPECT_STREQ(SearchStopName(StopReason::kFailed), "failed");
}

// The seed decides a stochastic search: the same one repeats it point for
// point, another one does not.
TEST(SearchTest, TheSeedMakesAStochasticSearchReproducible) {
  auto points = [](unsigned seed) {
    SearchOptions opt;
    opt.algorithm = "GN_CRS2_LM";
    opt.maxeval = 60;
    opt.seed = seed;
    Quadratic q;
    SearchQuadratic(&q, opt);
    return q.seen;
  };
  EXPECT_EQ(points(3), points(3));
  EXPECT_NE(points(3), points(4));
}

}  // namespace
}  // namespace fassmc::tuning
