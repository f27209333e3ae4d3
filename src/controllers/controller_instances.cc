// The double instantiations of both controllers for every registered
// mechanism: the commands, the tuning problems and the benchmarks all make
// them (MakeController), and compile them here once instead.
#include "controllers/controller_factory.h"

namespace fassmc {

#define FASSMC_INSTANTIATE_CONTROLLERS(M)              \
  template class SlidingModeController<M<double>>;     \
  template class ComputedTorqueController<M<double>>;
FASSMC_FOR_EACH_MECHANISM(FASSMC_INSTANTIATE_CONTROLLERS)
FASSMC_FOR_EACH_TREE_MECHANISM(FASSMC_INSTANTIATE_CONTROLLERS)
#undef FASSMC_INSTANTIATE_CONTROLLERS

}  // namespace fassmc
