// Short names for the fixed-size Eigen types used across the core. Every size
// is a compile-time constant of a mechanism, so nothing in a control or
// integration step allocates.
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>

#include <type_traits>
#include <utility>

namespace fassmc {

template <typename T, int N>
using Vec = Eigen::Matrix<T, N, 1>;
template <typename T, int R, int C>
using Mat = Eigen::Matrix<T, R, C>;
template <typename T>
using Vec2 = Eigen::Matrix<T, 2, 1>;
template <typename T>
using Vec3 = Eigen::Matrix<T, 3, 1>;

// Unit vector e(a) = (cos a, sin a) and its normal n(a) = (-sin a, cos a).
template <typename T>
Vec2<T> UnitVector(const T& a) {
  using std::cos;
  using std::sin;
  return Vec2<T>(cos(a), sin(a));
}

namespace internal {
template <typename T, typename = void>
struct HasValueMethod : std::false_type {};
template <typename T>
struct HasValueMethod<T, std::void_t<decltype(std::declval<const T&>().value())>> : std::true_type {};
}  // namespace internal

// The value of a scalar without its derivatives: x itself in floating point;
// for a scalar that carries derivatives, its value() (a reverse-mode
// variable) or its member `a` (a Jet).
template <typename T>
double ValueOf(const T& x) {
  if constexpr (std::is_floating_point<T>::value) {
    return x;
  } else if constexpr (internal::HasValueMethod<T>::value) {
    return x.value();
  } else {
    return x.a;
  }
}

// x as a constant of T: the same value, no derivatives.
template <typename T>
T Constant(const T& x) {
  return T(ValueOf(x));
}

}  // namespace fassmc
