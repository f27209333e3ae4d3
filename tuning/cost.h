// The differentiable closed-loop cost of a tuning job, templated on the
// scalar so that one code path gives the cost (double) and its exact gradient
// (Jets through the whole sampled-data RK4 loop). Per scenario s, over its
// control samples t_k with period h and duration D:
//   J_s = w_e (1/D) sum_k (1 + w_t t_k) |e_k|^2 h          e: P's position error [mm] (x, y[, z]) or joint errors [mrad]
//       + w_u (1/D) sum_k |tau_k|^2 h                         control energy per second [N^2 m^2]
//       + w_c (1/D) sum_k sum_i (sqrt(dtau^2 + eps^2) - eps)  smooth total variation per second [N m/s]
// and the scenarios are combined as their mean or a smooth worst case,
// T log(mean_s exp(J_s / T)). A run that diverges or meets a singularity
// costs `failure_cost` (finite) and says why.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "controllers/controller_factory.h"
#include "metrics/metrics.h"
#include "sim/simulator.h"
#include "trajectories/trajectory.h"
#include "tuning/tunables.h"

namespace fassmc::tuning {

enum class CostError { kPlanar, kJoint };        // planar error [mm] or joint errors [mrad]
enum class CostAggregate { kMean, kLogSumExp };  // mean or smooth worst case

}  // namespace fassmc::tuning

namespace fassmc {
template <>
struct EnumTable<tuning::CostError> {
  static constexpr const char* kNoun = "error";
  static constexpr std::array<std::pair<tuning::CostError, const char*>, 2> kEntries{
      {{tuning::CostError::kPlanar, "planar"}, {tuning::CostError::kJoint, "joint"}}};
};
template <>
struct EnumTable<tuning::CostAggregate> {
  static constexpr const char* kNoun = "aggregate";
  static constexpr std::array<std::pair<tuning::CostAggregate, const char*>, 2> kEntries{
      {{tuning::CostAggregate::kMean, "mean"}, {tuning::CostAggregate::kLogSumExp, "logsumexp"}}};
};
}  // namespace fassmc

namespace fassmc::tuning {

struct CostOptions {
  CostError error = CostError::kPlanar;
  double weight_error = 1.0;
  double time_weight = 0.0;           // ITAE-like weighting (1 + w_t t) [1/s]
  double weight_energy = 0.0;
  double weight_chattering = 0.0;
  double chattering_smoothing = 1e-3; // eps [N m]
  CostAggregate aggregate = CostAggregate::kMean;
  double temperature = 1.0;           // of the log-sum-exp
  double failure_cost = 1e6;
  void Validate() const;              // throws FieldError naming the key

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(error, "planar: the platform's position error [mm] (x, y; x, y, z for a spatial robot); "
                                 "joint: the joint errors [mrad]"));
    a->Visit(FASSMC_FIELD(weight_error, "w_e, weight of the squared error").NonNegative("weight"));
    a->Visit(FASSMC_FIELD(time_weight, "w_t in (1 + w_t t), an ITAE-like weighting [1/s]").NonNegative("weight"));
    a->Visit(FASSMC_FIELD(weight_energy, "w_u, weight of the control energy per second").NonNegative("weight"));
    a->Visit(FASSMC_FIELD(weight_chattering, "w_c, weight of the torque's smooth total variation per second").NonNegative("weight"));
    a->Visit(FASSMC_FIELD(chattering_smoothing, "eps of the smooth total variation [N m]").Positive("torque [N m]"));
    a->Visit(FASSMC_FIELD(aggregate, "how scenarios combine: mean, or logsumexp (a smooth worst case)"));
    a->Visit(FASSMC_FIELD(temperature, "T of the log-sum-exp").Positive("number"));
    a->Visit(FASSMC_FIELD(failure_cost, "the cost of a run that fails (finite)").Within(0, 1e300, true, false, "a positive finite number"));
  }
};

// One scenario of the job: the plant, trajectory and simulation it runs.
struct TuningScenario {
  std::string name;
  RobotParams<double> plant_params;
  PlantOptions plant;
  TrajectoryOptions trajectory;
  SimOptions sim;
};

// Accumulates J_s from the samples of one run.
template <class Mech>
class CostAccumulator {
 public:
  using T = typename Mech::Scalar;
  // `position_dim`: how many task coordinates are P's position (PositionDimOf).
  CostAccumulator(const CostOptions& c, double h, double duration, int position_dim)
      : c_(c), h_(h), duration_(duration), position_dim_(position_dim) {}

  void Add(const SimSample<Mech>& s) {
    using std::sqrt;
    T e2 = T(0);
    if (c_.error == CostError::kJoint) {
      e2 = T(1e6) * (s.theta - s.theta_d).squaredNorm();
    } else {
      // The position coordinates: x, y, and z for a spatial robot.
      for (int j = 0; j < position_dim_; ++j) {
        const T ej = s.X[j] - s.X_d[j];
        e2 += ej * ej;
      }
      e2 = T(1e6) * e2;
    }
    error_ += (T(1) + T(c_.time_weight) * s.t) * e2 * T(h_);
    if (have_prev_) {
      energy_ += prev_tau_.squaredNorm() * T(h_);
      if (c_.weight_chattering > 0) {
        const T eps = T(c_.chattering_smoothing);
        for (int i = 0; i < Mech::kNumActive; ++i) {
          const T d = s.tau[i] - prev_tau_[i];
          variation_ += sqrt(d * d + eps * eps) - eps;
        }
      }
    }
    prev_tau_ = s.tau;
    have_prev_ = true;
  }

  // What carries from one sample to the next: the previous torque (n
  // values) and whether there is one. Loading it starts the sums afresh, so
  // that Value() is then the contribution of the samples added since.
  void SaveState(T* prev_tau, bool* have_prev) const {
    for (int i = 0; i < Mech::kNumActive; ++i) prev_tau[i] = prev_tau_[i];
    *have_prev = have_prev_;
  }
  void LoadState(const T* prev_tau, bool have_prev) {
    for (int i = 0; i < Mech::kNumActive; ++i) prev_tau_[i] = prev_tau[i];
    have_prev_ = have_prev;
    error_ = energy_ = variation_ = T(0);
  }

  T Value() const {
    const T inv = T(1.0 / duration_);
    return T(c_.weight_error) * error_ * inv + T(c_.weight_energy) * energy_ * inv +
           T(c_.weight_chattering) * variation_ * inv;
  }

 private:
  const CostOptions& c_;
  double h_, duration_;
  int position_dim_;
  T error_ = T(0), energy_ = T(0), variation_ = T(0);
  Vec<T, Mech::kNumActive> prev_tau_ = Vec<T, Mech::kNumActive>::Zero();
  bool have_prev_ = false;
};

// J_s of one scenario with the controller `base` whose tunables take
// `values`; failure_cost, with *reason, when the run does not complete.
template <class Mech>
typename Mech::Scalar ScenarioCost(const RobotParams<double>& robot, const ControllerOptions& base,
                                   const std::vector<Tunable>& tunables,
                                   const std::vector<typename Mech::Scalar>& values,
                                   const TuningScenario& sc, const CostOptions& cost, std::string* reason) {
  using T = typename Mech::Scalar;
  const ActiveJointModel<Mech> model(robot.Cast<T>());
  const ActiveJointModel<Mech> plant(sc.plant_params.Cast<T>());
  SlidingModeController<Mech> controller(model, base.sliding_mode);
  ApplyTunables(tunables, values, &controller);
  SimOptions sim = sc.sim;
  sim.keep_samples = false;
  sim.controller_log = false;
  CostAccumulator<Mech> acc(cost, 1.0 / sim.control_rate_hz, sim.duration, PositionDimOf(model.TaskNames()));
  const SimResult<Mech> run = Simulate(plant, sc.plant, model, &controller, sc.trajectory, sim,
                                       SampleObserver<Mech>([&](const SimSample<Mech>& s) { acc.Add(s); }));
  if (!run.ok()) {
    *reason = sc.name + ": " + SimStatusName(run.status) + " (" + run.message + ")";
    return T(cost.failure_cost);
  }
  const T J = acc.Value();
  using std::isfinite;
  if (!isfinite(J)) {
    *reason = sc.name + ": non-finite cost";
    return T(cost.failure_cost);
  }
  return J;
}

// The scenarios' costs combined.
template <typename T>
T Aggregate(const std::vector<T>& J, const CostOptions& c) {
  using std::exp;
  using std::log;
  T sum = T(0);
  if (c.aggregate == CostAggregate::kLogSumExp) {
    T m = J[0];
    for (const T& j : J) if (j > m) m = j;
    for (const T& j : J) sum += exp((j - m) / T(c.temperature));
    return m + T(c.temperature) * log(sum / T(double(J.size())));
  }
  for (const T& j : J) sum += j;
  return sum / T(double(J.size()));
}

}  // namespace fassmc::tuning
