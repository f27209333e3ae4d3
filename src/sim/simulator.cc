#include "sim/simulator.h"

#include <cmath>
#include <stdexcept>

#include "models/mechanism_list.h"

namespace fassmc {

const char* IntegratorName(IntegratorType t) {
  return t == IntegratorType::kCvode ? "cvode" : "rk4";
}

const char* SimStatusName(SimStatus s) {
  switch (s) {
    case SimStatus::kOk: return "ok";
    case SimStatus::kUnreachable: return "unreachable";
    case SimStatus::kSingular: return "singular";
    case SimStatus::kDiverged: return "diverged";
    case SimStatus::kKinematicsFailed: return "kinematics_failed";
    case SimStatus::kControllerFailed: return "controller_failed";
    case SimStatus::kIntegratorFailed: return "integrator_failed";
  }
  return "?";
}

void SimOptions::Validate() const {
  if (!(std::isfinite(control_rate_hz) && control_rate_hz > 0)) {
    throw std::invalid_argument("control_rate_hz: expected a positive rate [Hz]");
  }
  if (!(std::isfinite(duration) && duration > 0)) {
    throw std::invalid_argument("duration: expected a positive time [s]");
  }
  if (duration * control_rate_hz > 1e8) {
    throw std::invalid_argument("duration: more than 1e8 control samples; shorten it or lower the rate");
  }
  if (rk4_substeps < 1 || rk4_substeps > 1000) {
    throw std::invalid_argument("rk4_substeps: expected an integer from 1 to 1000");
  }
  if (!(cvode_rtol > 0 && cvode_rtol < 1)) throw std::invalid_argument("cvode_rtol: expected a number in (0, 1)");
  if (!(cvode_atol > 0 && std::isfinite(cvode_atol))) throw std::invalid_argument("cvode_atol: expected a positive number");
  if (!(singularity_threshold >= 0 && singularity_threshold < 1)) {
    throw std::invalid_argument("singularity_threshold: expected a number in [0, 1)");
  }
  if (!(max_speed > 0)) throw std::invalid_argument("max_speed: expected a positive speed [rad/s]");
  for (double v : initial_offset) {
    if (!std::isfinite(v)) throw std::invalid_argument("initial_offset: expected finite numbers");
  }
}

int SimOptions::num_samples() const {
  return static_cast<int>(std::llround(duration * control_rate_hz));
}

#define FASSMC_INSTANTIATE_SIM(M)                                                           \
  template SimResult<M<double>> Simulate(const ActiveJointModel<M<double>>&,               \
                                         const PlantOptions&,                               \
                                         const ActiveJointModel<M<double>>&,                \
                                         Controller<M<double>>*, const TrajectoryOptions&, \
                                         const SimOptions&, const SampleObserver<M<double>>&);
FASSMC_FOR_EACH_MECHANISM(FASSMC_INSTANTIATE_SIM)
#undef FASSMC_INSTANTIATE_SIM

}  // namespace fassmc
