// The shapes of the generic mechanism fassmc compiles (docs/urdf.md#the-generic-mechanism):
// a URDF robot runs on the one whose number of actuated joints is its own and
// whose capacity holds its tree's coordinates, planar or spatial alike (its
// bodies' points are in space; its task says which coordinates are a
// position, PositionDimOf).
#pragma once

#include <vector>

#include "models/tree/tree_mechanism.h"

namespace fassmc {

// The most tree coordinates a URDF robot may have.
inline constexpr int kMaxUrdfTreeQ = 16;

template <typename T>
using Urdf2 = TreeMechanism<T, TreeShape<2, 3, kMaxUrdfTreeQ>>;
template <typename T>
using Urdf3 = TreeMechanism<T, TreeShape<3, 3, kMaxUrdfTreeQ>>;

// The dimension of a closed tree's space: 3 when its task has z, else 2.
inline int SpaceDimOf(const std::vector<TaskCoordinate>& coordinates) {
  for (TaskCoordinate c : coordinates) {
    if (c == TaskCoordinate::kZ) return 3;
  }
  return 2;
}

}  // namespace fassmc

// X(Name) for every shape.
#define FASSMC_FOR_EACH_TREE_MECHANISM(X) X(Urdf2) X(Urdf3)
