// Tuning: the exact gradient equals central differences for every tunable of
// fassmc and smc_bl on the paper scenario, and the same check fails a wrong
// gradient; a failed run costs a large finite number with a reason.
#include <gtest/gtest.h>

#include <cmath>

#include "io/tuning_config.h"
#include "models/registry.h"
#include "tuning/gradcheck.h"
#include "tuning/problem.h"

namespace fassmc {
namespace {

using Problem = tuning::TuningProblem<MechanismTag<ThreeRrr>>;

Problem MakeProblem(const TuningJob& job) {
  return Problem(job.base.robot, job.base.controller, tuning::MakeTunables(job.base.controller, job.groups, job.bounds),
                 job.scenarios, job.cost);
}

TuningJob Job(const std::string& name) {
  return ReadTuningJob(std::string(FASSMC_SOURCE_DIR) + "/experiments/paper/tuning/" + name + ".json");
}

// The exact gradient at the starting gains (the run must succeed).
std::vector<double> GradientAtStart(const Problem& p) {
  std::vector<double> grad;
  std::string why;
  p.CostAndGradient(tuning::StartVector(p.tunables()), &grad, &why);
  EXPECT_TRUE(why.empty()) << why;
  return grad;
}

// Central differences of the cost at the starting gains.
std::vector<double> DifferencesAtStart(const Problem& p, double step) {
  return tuning::CalcCentralDifferences(
      [&](const std::vector<double>& x) {
        std::string why;
        return p.Cost(x, &why);
      },
      tuning::StartVector(p.tunables()), step);
}

// The tolerance of the paper scenario's gradient check.
constexpr double kGradcheckTolerance = 1e-6;

TEST(TuningTest, GradientEqualsCentralDifferencesOnThePaperScenario) {
  for (const std::string name : {"fassmc", "smc_bl"}) {
    TuningJob job = Job(name);
    job.scenarios.resize(1);  // the paper scenario, 7 s
    if (name == "fassmc") job.groups = tuning::TunableGroups("fassmc");  // every tunable, widths and c included
    const Problem p = MakeProblem(job);
    const tuning::GradcheckResult r = tuning::CompareGradients(GradientAtStart(p), DifferencesAtStart(p, job.gradient.fd_step));
    EXPECT_EQ(r.entries.size(), p.tunables().size()) << name;
    EXPECT_LT(r.max_rel_error, kGradcheckTolerance) << name;
  }
}

// Negative controls: the same check fails the exact gradient with one
// component off by 1e-3 relative, and the exact gradient of another cost.
TEST(TuningTest, AWrongGradientFailsTheCheck) {
  TuningJob job = Job("smc_bl");
  job.scenarios.resize(1);
  job.scenarios[0].sim.duration = 1.0;
  const Problem p = MakeProblem(job);
  const std::vector<double> grad = GradientAtStart(p);
  const std::vector<double> fd = DifferencesAtStart(p, job.gradient.fd_step);
  EXPECT_LT(tuning::CompareGradients(grad, fd).max_rel_error, kGradcheckTolerance) << "the exact gradient passes";
  int perturbed = 0;
  for (size_t k = 0; k < grad.size(); ++k) {
    // Only where the change stands clear of the absolute floor of the check.
    if (1e-3 * std::abs(grad[k]) < 100 * tuning::kGradcheckAbsoluteFloor) continue;
    std::vector<double> wrong = grad;
    wrong[k] *= 1 + 1e-3;
    const tuning::GradcheckResult r = tuning::CompareGradients(wrong, fd);
    EXPECT_GT(r.max_rel_error, kGradcheckTolerance) << p.tunables()[k].name;
    EXPECT_NEAR(r.entries[k].rel_error, 1e-3, 1e-5) << p.tunables()[k].name;
    ++perturbed;
  }
  EXPECT_EQ(perturbed, static_cast<int>(grad.size())) << "every component of this job is far from zero";
  // The gradient of a cost with another chattering weight, against this cost's differences.
  TuningJob other = job;
  other.cost.weight_chattering = 0.5;
  EXPECT_GT(tuning::CompareGradients(GradientAtStart(MakeProblem(other)), fd).max_rel_error, kGradcheckTolerance);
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
