// The double instantiations of the model of every shape of the generic
// mechanism (models/tree/tree_shapes.h), apart from the hand-written
// mechanisms' so that they compile in parallel and with the inlining the
// tree's many small spatial operations need (src/CMakeLists.txt).
#include "models/active_joint_model.h"
#include "models/tree/tree_shapes.h"

namespace fassmc {

#define FASSMC_INSTANTIATE_MODEL(M) template class ActiveJointModel<M<double>>;
FASSMC_FOR_EACH_TREE_MECHANISM(FASSMC_INSTANTIATE_MODEL)
#undef FASSMC_INSTANTIATE_MODEL

}  // namespace fassmc
