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
#include <utility>

namespace fassmc {

template <typename T, int kMax>
class SmallLu {
 public:
  using Matrix = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, 0, kMax, kMax>;

  // Factors P A = L U; a zero pivot leaves the solves with infinities or
  // NaN, as Eigen's factorization does. Column-oriented on the column-major
  // storage, so the inner loops run down contiguous columns.
  SmallLu() = default;
  explicit SmallLu(const Matrix& a) : lu_(a) {
    using std::abs;
    const int n = static_cast<int>(lu_.rows());
    T* m = lu_.data();
    for (int k = 0; k < n; ++k) {
      T* col_k = m + k * n;
      int pivot = k;
      for (int i = k + 1; i < n; ++i) {
        if (abs(col_k[i]) > abs(col_k[pivot])) pivot = i;
      }
      perm_[k] = pivot;
      if (pivot != k) {
        for (int j = 0; j < n; ++j) std::swap(m[k + j * n], m[pivot + j * n]);
      }
      const T d = col_k[k];
      for (int i = k + 1; i < n; ++i) col_k[i] /= d;
      for (int j = k + 1; j < n; ++j) {
        T* col_j = m + j * n;
        const T u = col_j[k];
        for (int i = k + 1; i < n; ++i) col_j[i] -= col_k[i] * u;
      }
    }
  }

  // A^-1 b, column by column.
  template <typename Derived>
  Eigen::Matrix<T, Eigen::Dynamic, Derived::ColsAtCompileTime, 0, kMax, Derived::MaxColsAtCompileTime> Solve(
      const Eigen::MatrixBase<Derived>& b) const {
    const int n = static_cast<int>(lu_.rows());
    Eigen::Matrix<T, Eigen::Dynamic, Derived::ColsAtCompileTime, 0, kMax, Derived::MaxColsAtCompileTime> x = b;
    const T* m = lu_.data();
    for (int c = 0; c < x.cols(); ++c) {
      T* y = x.data() + c * n;
      for (int k = 0; k < n; ++k) {
        if (perm_[k] != k) std::swap(y[k], y[perm_[k]]);
      }
      for (int j = 0; j < n; ++j) {  // L y = P b, L unit lower triangular, by columns
        const T yj = y[j];
        for (int i = j + 1; i < n; ++i) y[i] -= m[i + j * n] * yj;
      }
      for (int j = n - 1; j >= 0; --j) {  // U x = y, by columns
        y[j] /= m[j + j * n];
        const T yj = y[j];
        for (int i = 0; i < j; ++i) y[i] -= m[i + j * n] * yj;
      }
    }
    return x;
  }

  // The factorization in scalar U (the pivots kept: they were chosen on the values).
  template <typename U, class F>
  SmallLu<U, kMax> Convert(F c) const {
    SmallLu<U, kMax> out;
    out.lu_ = c(lu_);
    out.perm_ = perm_;
    return out;
  }

  // det A: the product of U's diagonal, with the sign of the row swaps.
  T Determinant() const {
    T det = T(1);
    for (int k = 0; k < lu_.rows(); ++k) det *= perm_[k] != k ? T(-lu_(k, k)) : lu_(k, k);
    return det;
  }

 private:
  template <typename U, int kM>
  friend class SmallLu;
  Matrix lu_;
  std::array<int, kMax> perm_{};
};

}  // namespace fassmc
