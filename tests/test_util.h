// Shared helpers of the property tests: workspace samples and Jet states.
#pragma once

#include <ceres/jet.h>

#include <random>
#include <string>
#include <vector>

#include "models/active_joint_model.h"
#include "models/registry.h"

namespace fassmc::testing {

using Jet1 = ceres::Jet<double, 1>;

// A Jet with value a and derivative d (Jet1(a, k) would set the unit vector e_k).
inline Jet1 MakeJet(double a, double d) {
  Jet1 j(a);
  j.v[0] = d;
  return j;
}

// Poses around the mechanism's home pose, reachable and away from
// singularities (both measures above `margin`), with their joint angles.
template <class Mech>
struct WorkspaceSample {
  Vec<double, Mech::kNumTask> X;
  Vec<double, Mech::kNumActive> theta;
};

template <class Mech>
std::vector<WorkspaceSample<Mech>> SampleWorkspace(const ActiveJointModel<Mech>& model, int count,
                                                   double radius = 0.15, double margin = 0.05,
                                                   unsigned seed = 7) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<WorkspaceSample<Mech>> out;
  for (int tries = 0; tries < 100 * count && static_cast<int>(out.size()) < count; ++tries) {
    WorkspaceSample<Mech> s;
    s.X = model.HomePose();
    s.X[0] += radius * u(rng);
    s.X[1] += radius * u(rng);
    // A third coordinate: the platform angle phi (yaw) by up to 0.4 rad, a
    // height z by up to `radius` (the Delta's workspace around its home pose).
    const std::vector<std::string> names = model.TaskNames();
    for (int j = 2; j < Mech::kNumTask; ++j) {
      const bool angle = names[j] == "phi" || names[j] == "yaw" || names[j] == "roll" || names[j] == "pitch";
      s.X[j] += (angle ? 0.4 : radius) * u(rng);
    }
    if (!model.InverseKinematics(s.X, &s.theta)) continue;
    typename ActiveJointModel<Mech>::Pose q;
    model.CalcPose(s.theta, s.X, &q);
    const auto sing = model.CalcSingularity(q);
    if (sing.inverse < margin || sing.direct < margin) continue;
    out.push_back(s);
  }
  return out;
}

template <int N>
Vec<double, N> RandomVector(std::mt19937* rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  Vec<double, N> v;
  for (int i = 0; i < N; ++i) v[i] = u(*rng);
  return v;
}

}  // namespace fassmc::testing
