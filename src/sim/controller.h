// The digital controller interface: called once per control sample with the
// measured active-joint state and the joint references, it returns the torque
// that the zero-order hold applies until the next sample. A controller owns
// its internal state (integrals, adaptive weights) and its own model of the
// robot; it never sees the plant's parameters.
#pragma once

#include <string>
#include <vector>

#include "common/eigen_types.h"

namespace fassmc {

template <class Mech>
struct ControlInput {
  using T = typename Mech::Scalar;
  static constexpr int kN = Mech::kNumActive;
  static constexpr int kNX = Mech::kNumTask;
  T t;                                     // sample time [s]
  Vec<T, kN> theta, dtheta;                // measured [rad, rad/s]
  Vec<T, kN> theta_d, dtheta_d, ddtheta_d; // references from exact IK
  Vec<T, kNX> X_d;                         // task reference (warm start for the model's FK)
  T dt;                                    // sample period [s]
};

template <class Mech>
class Controller {
 public:
  using T = typename Mech::Scalar;
  static constexpr int kN = Mech::kNumActive;
  virtual ~Controller() = default;

  // Back to the initial internal state, before a run.
  virtual void Reset() = 0;
  // The torque at one sample. False on a numerical failure (its model's
  // forward kinematics failed, say), with the reason in error().
  virtual bool Compute(const ControlInput<Mech>& in, Vec<T, kN>* tau) = 0;
  virtual const char* name() const = 0;
  // Internal state written to the log beside the torques, one value per name.
  virtual std::vector<std::string> LogNames() const { return {}; }
  virtual void LogValues(std::vector<T>* values) const { values->clear(); }

  const std::string& error() const { return error_; }

 protected:
  std::string error_;
};

}  // namespace fassmc
