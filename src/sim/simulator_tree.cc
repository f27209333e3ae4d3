// The simulator's instantiations for the generic mechanism's shapes
// (models/tree/tree_shapes.h), compiled apart from the hand-written
// mechanisms' with deep inlining (src/CMakeLists.txt).
#include "models/tree/tree_shapes.h"
#include "sim/simulator.h"

namespace fassmc {

#define FASSMC_INSTANTIATE_SIM(M)                                                           \
  template SimResult<M<double>> Simulate(const ActiveJointModel<M<double>>&,               \
                                         const PlantOptions&,                               \
                                         const ActiveJointModel<M<double>>&,                \
                                         Controller<M<double>>*, const TrajectoryOptions&, \
                                         const SimOptions&, const SampleObserver<M<double>>&);
FASSMC_FOR_EACH_TREE_MECHANISM(FASSMC_INSTANTIATE_SIM)
#undef FASSMC_INSTANTIATE_SIM

}  // namespace fassmc
