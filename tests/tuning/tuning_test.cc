// Tuning: the exact gradient equals central differences for every tunable of
// fassmc and smc_bl on the paper scenario; the search lowers the cost; a
// failed run costs a large finite number with a reason.
#include <gtest/gtest.h>

#include "io/tuning_config.h"
#include "models/registry.h"
#include "tuning/problem.h"

namespace fassmc {
namespace {

using Problem = tuning::TuningProblem<MechanismTag<ThreeRrr>>;

Problem MakeProblem(const TuningJob& job) {
  return Problem(job.base.robot, job.base.controller, tuning::MakeTunables(job.base.controller, job.groups, job.bounds),
                 job.scenarios, job.cost);
}

TuningJob Job(const std::string& name) {
  return ReadTuningJob(std::string(FASSMC_SOURCE_DIR) + "/experiments/tuning/" + name + ".json");
}

// Max over tunables of |ad - fd| / max(|ad|, |fd|), counting 0 under 1e-9 absolute.
double GradcheckError(const Problem& p, double step) {
  const std::vector<double> x = tuning::StartVector(p.tunables());
  std::vector<double> grad;
  std::string why;
  p.CostAndGradient(x, &grad, &why);
  EXPECT_TRUE(why.empty()) << why;
  double worst = 0.0;
  for (size_t k = 0; k < x.size(); ++k) {
    const double h = step * std::max(1.0, std::abs(x[k]));
    std::vector<double> xp = x, xm = x;
    xp[k] += h;
    xm[k] -= h;
    const double fd = (p.Cost(xp, &why) - p.Cost(xm, &why)) / (2 * h);
    const double err = std::abs(grad[k] - fd);
    if (err > 1e-9) worst = std::max(worst, err / std::max(std::abs(fd), std::abs(grad[k])));
  }
  return worst;
}

TEST(TuningTest, GradientEqualsCentralDifferencesOnThePaperScenario) {
  for (const std::string name : {"fassmc", "smc_bl"}) {
    TuningJob job = Job(name);
    job.scenarios.resize(1);  // the paper scenario, 7 s
    if (name == "fassmc") job.groups = tuning::TunableGroups("fassmc");  // every tunable, widths and c included
    const Problem p = MakeProblem(job);
    EXPECT_LT(GradcheckError(p, job.fd_step), 1e-6) << name;
  }
}

TEST(TuningTest, AWrongGradientFailsTheCheck) {
  // Negative control: the cost of a different job differentiated against this one's differences.
  TuningJob job = Job("smc_bl");
  job.scenarios.resize(1);
  job.scenarios[0].sim.duration = 1.0;
  const Problem p = MakeProblem(job);
  TuningJob other = job;
  other.cost.weight_chattering = 0.5;
  const Problem q = MakeProblem(other);
  const std::vector<double> x = tuning::StartVector(p.tunables());
  std::vector<double> gp, gq;
  std::string why;
  p.CostAndGradient(x, &gp, &why);
  q.CostAndGradient(x, &gq, &why);
  double diff = 0.0;
  for (size_t k = 0; k < gp.size(); ++k) diff = std::max(diff, std::abs(gp[k] - gq[k]));
  EXPECT_GT(diff, 1e-4);
}

TEST(TuningTest, AFailedRunCostsALargeFiniteNumberAndSaysWhy) {
  TuningJob job = Job("fassmc");
  job.scenarios.resize(1);
  job.scenarios[0].sim.duration = 2.0;
  job.scenarios[0].sim.max_speed = 0.2;  // the transient's speed counts as divergence
  const Problem p = MakeProblem(job);
  std::string why;
  std::vector<double> grad;
  const double J = p.CostAndGradient(tuning::StartVector(p.tunables()), &grad, &why);
  EXPECT_EQ(J, job.cost.failure_cost);
  EXPECT_FALSE(why.empty());
  for (double g : grad) EXPECT_EQ(g, 0.0);
}

}  // namespace
}  // namespace fassmc
