// LU factorization with partial pivoting of a small square matrix whose
// size is known at run time only (a closed tree's Newton matrices and its
// passive block, docs/urdf.md#the-generic-mechanism). Eigen's PartialPivLU
// does the same for matrices of dynamic size through its blocked,
// cache-oriented code, whose overhead dominates at these sizes (6 to 16);
// this is the textbook elimination (Golub and Van Loan, algorithm 3.4.1) on
// the matrix's fixed capacity, templated on the scalar like the tree.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cmath>

namespace fassmc {

template <typename T, int kMax>
class SmallLu {
 public:
  using Matrix = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, 0, kMax, kMax>;

  // Factors P A = L U; a zero pivot leaves the solves with infinities or
  // NaN, as Eigen's factorization does.
  explicit SmallLu(const Matrix& a) : lu_(a) {
    using std::abs;
    const int n = static_cast<int>(lu_.rows());
    for (int k = 0; k < n; ++k) {
      int pivot = k;
      for (int i = k + 1; i < n; ++i) {
        if (abs(lu_(i, k)) > abs(lu_(pivot, k))) pivot = i;
      }
      perm_[k] = pivot;
      if (pivot != k) lu_.row(k).swap(lu_.row(pivot));
      for (int i = k + 1; i < n; ++i) {
        lu_(i, k) /= lu_(k, k);
        const T l = lu_(i, k);
        for (int j = k + 1; j < n; ++j) lu_(i, j) -= l * lu_(k, j);
      }
    }
  }

  // A^-1 b, column by column.
  template <typename Derived>
  Eigen::Matrix<T, Eigen::Dynamic, Derived::ColsAtCompileTime, 0, kMax, Derived::MaxColsAtCompileTime> Solve(
      const Eigen::MatrixBase<Derived>& b) const {
    const int n = static_cast<int>(lu_.rows());
    Eigen::Matrix<T, Eigen::Dynamic, Derived::ColsAtCompileTime, 0, kMax, Derived::MaxColsAtCompileTime> x = b;
    for (int c = 0; c < x.cols(); ++c) {
      for (int k = 0; k < n; ++k) {
        if (perm_[k] != k) std::swap(x(k, c), x(perm_[k], c));
      }
      for (int i = 1; i < n; ++i) {  // L y = P b, L unit lower triangular
        for (int j = 0; j < i; ++j) x(i, c) -= lu_(i, j) * x(j, c);
      }
      for (int i = n - 1; i >= 0; --i) {  // U x = y
        for (int j = i + 1; j < n; ++j) x(i, c) -= lu_(i, j) * x(j, c);
        x(i, c) /= lu_(i, i);
      }
    }
    return x;
  }

  // det A: the product of U's diagonal, with the sign of the row swaps.
  T Determinant() const {
    T det = T(1);
    for (int k = 0; k < lu_.rows(); ++k) det *= perm_[k] != k ? T(-lu_(k, k)) : lu_(k, k);
    return det;
  }

  // A^-1.
  Matrix Inverse() const { return Solve(Matrix::Identity(lu_.rows(), lu_.rows())); }

 private:
  Matrix lu_;
  std::array<int, kMax> perm_{};
};

}  // namespace fassmc
