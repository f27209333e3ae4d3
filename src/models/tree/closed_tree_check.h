// Assembling a closed tree at its home pose and checking it is a parallel
// robot fassmc can compute with (docs/urdf.md#closures): the loops close at
// the home pose, the closure rows kept are independent, and its mobility
// (the coordinates less the rank of the closures) equals the number of
// actuated joints and of task coordinates, which determine it there.
#pragma once

#include <Eigen/Core>

#include "models/tree/closed_tree.h"

namespace fassmc {

// Closes the loops at the task pose `home` by Newton from q0 (least squares
// over every closure row, so redundant rows do no harm), keeps in ct->rows
// the independent rows there, and returns the configuration. Throws
// FieldError naming the field: "home" when the loops cannot be closed
// there, "actuated" or "task" (with both numbers) when the mobility is not
// their count, "actuated" when they do not determine the passive joints at
// home (a singular choice), "task" when the task coordinates do not
// determine the configuration.
Eigen::VectorXd AssembleClosedTree(ClosedTree<double>* ct, const Eigen::VectorXd& home, const Eigen::VectorXd& q0);

}  // namespace fassmc
