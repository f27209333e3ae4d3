// The true plant of a simulation and how it differs from the controller's
// model (docs/model.md#the-papers-scenario): other parameter values (masses and inertias scaled, any
// field overridden, friction), a disturbance d(t) entering beside friction,
//   M_a theta'' + C_a theta' + G_a + F_a + d(t) = tau,
// optional measurement noise, and an optional torque limit.
#pragma once

#include <cmath>
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "common/eigen_types.h"
#include "models/robot_params.h"

namespace fassmc {

// d_i(t) = offset_i + amplitude_i sin(2 pi f t + phase_i).
struct DisturbanceOptions {
  std::vector<double> amplitude;   // per joint [N m]; empty: no sinusoid
  double frequency_hz = 1.0;
  std::vector<double> phase_deg;   // per joint; empty: 360 (i - 1) / n
  std::vector<double> offset;      // per joint, constant [N m]; empty: none

  bool active() const { return !amplitude.empty() || !offset.empty(); }
  void Validate(int num_joints) const;  // throws FieldError

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(amplitude, "sinusoid amplitude per joint [N m]; empty: no sinusoid").PerJoint());
    a->Visit(FASSMC_FIELD(frequency_hz, "sinusoid frequency [Hz]").NonNegative("frequency [Hz]"));
    a->Visit(FASSMC_FIELD(phase_deg, "phase per joint [deg]; empty: 360 (i - 1) / n").PerJoint());
    a->Visit(FASSMC_FIELD(offset, "constant part per joint [N m]; empty: none").PerJoint());
  }

  template <typename T, int N>
  Vec<T, N> Eval(const T& t) const {
    using std::sin;
    Vec<T, N> d = Vec<T, N>::Zero();
    for (int i = 0; i < N; ++i) {
      if (!offset.empty()) d[i] += T(offset[i]);
      if (!amplitude.empty()) {
        const double ph = phase_deg.empty() ? 2.0 * M_PI * i / N : phase_deg[i] * M_PI / 180.0;
        d[i] += T(amplitude[i]) * sin(T(2.0 * M_PI * frequency_hz) * t + T(ph));
      }
    }
    return d;
  }
};

// Gaussian noise added to the measurements the controller sees (not to the state).
struct NoiseOptions {
  double theta_std = 0.0;    // [rad]
  double dtheta_std = 0.0;   // [rad/s]
  std::uint64_t seed = 1;
  bool active() const { return theta_std > 0 || dtheta_std > 0; }

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(theta_std, "angle noise [rad]").NonNegative("standard deviation [rad]"));
    a->Visit(FASSMC_FIELD(dtheta_std, "velocity noise [rad/s]").NonNegative("standard deviation [rad/s]"));
    a->Visit(FASSMC_FIELD(seed, "seed of the noise generator"));
  }
};

// From time t on, the plant carries `mass` at the platform point P, on top
// of its own m_p (a gripper's payload; the controller's model does not know
// it). It takes effect at the first control sample at or after t.
struct PayloadEvent {
  double t = 0.0;     // [s]
  double mass = 0.0;  // [kg], 0: nothing carried

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(t, "from this time on [s]").NonNegative("time [s]").Required());
    a->Visit(FASSMC_FIELD(mass, "the payload carried at P [kg] (0: none)").NonNegative("mass [kg]").Required());
  }
};

struct PlantOptions {
  // Robot fields the plant has other values of, applied first (e.g. {"m_p", 0.8}).
  std::map<std::string, double> overrides;
  double mass_scale = 1.0;      // multiplies m1, m2, m_p
  double inertia_scale = 1.0;   // multiplies I1, I2, I_p
  DisturbanceOptions disturbance;
  NoiseOptions noise;
  double torque_limit = 0.0;    // |tau_i| <= limit [N m]; 0: no limit
  std::vector<PayloadEvent> payload_events;  // in increasing time

  void Validate(int num_joints) const;  // throws FieldError
  // Repeats single per-joint numbers to `num_joints`, then validates.
  void Resolve(int num_joints) {
    CheckFields(this, FieldContext{num_joints, 0});
    CheckPayloadEvents();
  }
  void CheckPayloadEvents() const;  // times increasing; throws FieldError

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(overrides, "robot parameters (R_b, l1, ..., v_s) the plant has other values of")
                 .InlineMap().OneOf(ScalarFieldNames(), "robot parameter"));
    a->Visit(FASSMC_FIELD(mass_scale, "multiplies m1, m2, m_p").Positive("factor"));
    a->Visit(FASSMC_FIELD(inertia_scale, "multiplies I1, I2, I_p").Positive("factor"));
    a->Visit(FASSMC_FIELD(torque_limit, "|tau_i| <= limit [N m]; 0: no limit").NonNegative("torque [N m] (0: none)"));
    a->Visit(FASSMC_FIELD(disturbance, "d(t) = offset + amplitude sin(2 pi f t + phase), beside friction"));
    a->Visit(FASSMC_FIELD(noise, "Gaussian noise on what the controller measures"));
    a->Visit(FASSMC_FIELD(payload_events, "[{t, mass}] in increasing time: from t on the plant carries `mass` at P "
                                          "(from the first sample at or after t; the model does not know it)"));
  }
};

// The plant's parameters: the robot's, with the overrides, then the scales.
// Throws std::invalid_argument naming the field.
RobotParams<double> MakePlantParams(const RobotParams<double>& robot, const PlantOptions& plant);

}  // namespace fassmc
