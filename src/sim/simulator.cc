#include "sim/simulator.h"

#include <cmath>
#include <sstream>

#include "models/mechanism_list.h"
#include "models/tree/tree_shapes.h"

namespace fassmc {

void SimOptions::Validate() const {
  SimOptions copy = *this;
  CheckFields(&copy, FieldContext{});
  if (duration * control_rate_hz > 1e8) {
    throw FieldError("duration", "more than 1e8 control samples; shorten it or lower the rate");
  }
  for (size_t k = 0; k < fuzzy_snapshots.size(); ++k) {
    const std::string key = "fuzzy_snapshots[" + std::to_string(k) + "]";
    if (k > 0 && !(fuzzy_snapshots[k] > fuzzy_snapshots[k - 1])) throw FieldError(key, "expected increasing times");
    if (fuzzy_snapshots[k] > duration) {
      std::ostringstream m;
      m << "expected a time within the run (duration " << duration << " s), got " << fuzzy_snapshots[k];
      throw FieldError(key, m.str());
    }
  }
}

void SimOptions::Resolve(int num_task) {
  if (initial_offset.empty()) {
    for (int j = 0; j < num_task; ++j) initial_offset.push_back(SpecInitialOffset(j));
  }
  CheckFields(this, FieldContext{0, num_task});
  Validate();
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
FASSMC_FOR_EACH_TREE_MECHANISM(FASSMC_INSTANTIATE_SIM)
#undef FASSMC_INSTANTIATE_SIM

}  // namespace fassmc
