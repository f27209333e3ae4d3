// Judging a controller on held-out scenarios and perturbed plants
// (docs/tuning.md, validation).
#include "app/workflows/validation.h"

#include <random>

#include "common/parallel.h"
#include "models/registry.h"

namespace fassmc {
namespace {

template <class Mech>
std::vector<JudgedRun> Judge(const ValidationJob& job, const ControllerSetup& controller, int threads,
                             const std::atomic<bool>* interrupt) {
  const Scenario& first = job.scenarios.front().second;
  const std::vector<RobotParams<double>> plants = DrawPlants(first, job.monte_carlo);
  const ActiveJointModel<Mech> model(controller.model);
  const int ns = static_cast<int>(job.scenarios.size());
  std::vector<JudgedRun> runs(ns + plants.size());
  for (int k = 0; k < ns; ++k) runs[k].name = job.scenarios[k].first;
  for (size_t i = 0; i < plants.size(); ++i) runs[ns + i].name = "monte_carlo/" + std::to_string(i + 1);
  for (JudgedRun& r : runs) r.status = SimStatus::kInterrupted;
  ParallelFor(static_cast<int>(runs.size()), threads, [&](int k) {
    if (interrupt && interrupt->load()) return;
    Scenario sc = k < ns ? job.scenarios[k].second : first;
    sc.sim.stop = interrupt;
    const ActiveJointModel<Mech> plant(k < ns ? MakePlantParams(sc.robot, sc.plant) : plants[k - ns]);
    runs[k].status = RunForMetrics<Mech>(plant, sc, model, controller.controller, &runs[k].metrics, &runs[k].message);
  });
  return runs;
}

}  // namespace

std::vector<RobotParams<double>> DrawPlants(const Scenario& base, const MonteCarloOptions& mc) {
  std::mt19937_64 rng(mc.seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<RobotParams<double>> plants;
  const RobotParams<double> nominal = MakePlantParams(base.robot, base.plant);
  for (int i = 0; i < mc.samples; ++i) {
    RobotParams<double> p = nominal;
    if (p.tree_values) {  // a URDF robot: each link's mass and inertia drawn
      auto tree = std::make_shared<ClosedTree<double>>(*p.tree_values);
      for (TreeBody<double>& b : tree->tree.bodies) {
        const double s_m = 1 + mc.mass_spread * u(rng);
        b.inertia = b.inertia.Scaled(s_m, 1 + mc.inertia_spread * u(rng));
      }
      p.tree_values = tree;
      p.tree = tree;
    }
    for (double* m : {&p.m1, &p.m2, &p.m_p}) *m *= 1 + mc.mass_spread * u(rng);
    for (double* I : {&p.I1, &p.I2, &p.I_p}) *I *= 1 + mc.inertia_spread * u(rng);
    for (double* f : {&p.b_v, &p.f_c}) *f *= 1 + mc.friction_spread * u(rng);
    plants.push_back(p);
  }
  return plants;
}

std::vector<JudgedRun> JudgeController(const ValidationJob& job, const ControllerSetup& controller, int threads,
                                       const std::atomic<bool>* interrupt) {
  std::vector<JudgedRun> runs;
  DispatchRobot(job.base.robot, [&](auto tag) {
    runs = Judge<typename decltype(tag)::template Of<double>>(job, controller, threads, interrupt);
  });
  return runs;
}

}  // namespace fassmc
