// Short names for the fixed-size Eigen types used across the core. Every size
// is a compile-time constant of a mechanism, so nothing in a control or
// integration step allocates.
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>

namespace fassmc {

template <typename T, int N>
using Vec = Eigen::Matrix<T, N, 1>;
template <typename T, int R, int C>
using Mat = Eigen::Matrix<T, R, C>;
template <typename T>
using Vec2 = Eigen::Matrix<T, 2, 1>;

// Unit vector e(a) = (cos a, sin a) and its normal n(a) = (-sin a, cos a).
template <typename T>
Vec2<T> UnitVector(const T& a) {
  using std::cos;
  using std::sin;
  return Vec2<T>(cos(a), sin(a));
}

}  // namespace fassmc
