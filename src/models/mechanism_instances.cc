// The double instantiations of the model of every registered mechanism, so
// that the rest of the project compiles the Eigen-heavy code once.
#include "models/active_joint_model.h"
#include "models/mechanism_list.h"
#include "models/tree/tree_shapes.h"

namespace fassmc {

const char* FkStatusMessage(FkStatus s) {
  switch (s) {
    case FkStatus::kOk: return "ok";
    case FkStatus::kNoConvergence: return "Newton did not converge";
    case FkStatus::kSingular: return "the pose is at a direct-kinematic singularity";
    case FkStatus::kWorkingModeFlip: return "a chain left its working mode";
    case FkStatus::kBranchJump: return "Newton jumped to another assembly branch";
    case FkStatus::kNonFinite: return "non-finite values";
  }
  return "?";
}

#define FASSMC_INSTANTIATE_MODEL(M) template class ActiveJointModel<M<double>>;
FASSMC_FOR_EACH_MECHANISM(FASSMC_INSTANTIATE_MODEL)
FASSMC_FOR_EACH_TREE_MECHANISM(FASSMC_INSTANTIATE_MODEL)
#undef FASSMC_INSTANTIATE_MODEL

}  // namespace fassmc
