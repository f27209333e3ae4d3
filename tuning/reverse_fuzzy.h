// The fuzzy system's weight operations (fuzzy/fuzzy_system.h) for the
// reverse-mode scalar, each one hand-written block on the tape instead of a
// record per product: with R rules and n outputs,
//   y_i = W_i^T phi_i                 VJP: W_i += g_i phi_i,  phi_i += g_i W_i
//   W'_i = W_i - (step s_i) phi_i     VJP: W_i += G_i,  phi_i -= step s_i G_i,
//                                          s_i -= step phi_i^T G_i,  step -= sum_i s_i phi_i^T G_i
// (g, G the adjoints of y and W'). Values are computed as the generic
// functions compute them; the adaptation law is linear in W, so the products
// need only the stored values of phi, s and step (and W for the outputs).
// Found by argument-dependent lookup where the core calls them unqualified.
#pragma once

#include <Eigen/Core>

#include <vector>

#include "tuning/reverse.h"

namespace fassmc::ad {
namespace internal {

// The distinct basis values of n outputs: one basis of `rules` on a grid
// (stride 0), n consecutive ones per joint.
inline int NumBasisValues(int rules, int stride, int n) { return stride == 0 ? rules : stride * (n - 1) + rules; }

// Whether any of `count` variables has a record.
inline bool AnyRecorded(const Var* v, int count) {
  for (int k = 0; k < count; ++k) {
    if (!v[k].constant()) return true;
  }
  return false;
}

// Room for a block's numbers at the end of the tape's block data: where they start.
inline double* GrowData(Tape* tape, size_t count, size_t* start) {
  std::vector<double>& d = tape->external_data();
  *start = d.size();
  d.resize(d.size() + count);
  return d.data() + *start;
}
inline int* GrowIndex(Tape* tape, size_t count, size_t* start) {
  std::vector<int>& d = tape->external_index();
  *start = d.size();
  d.resize(d.size() + count);
  return d.data() + *start;
}

// data: R, n, stride, then the basis values, then W column-major; index: the
// basis, W, then the first output y_0 (the n outputs are consecutive).
inline void WeightedOutputsVjp(double* adj, const double* data, const int* index, double scale) {
  const int R = static_cast<int>(data[0]), n = static_cast<int>(data[1]), stride = static_cast<int>(data[2]);
  const int nb = NumBasisValues(R, stride, n);
  const double* phi = data + 3;
  const double* W = phi + nb;
  const int* phi_idx = index;
  const int* W_idx = index + nb;
  const int y0 = index[nb + R * n];
  for (int i = 0; i < n; ++i) {
    const double g = scale * adj[y0 + i];
    adj[y0 + i] = 0.0;
    if (g == 0.0) continue;
    const double* p = phi + i * stride;
    const int* pi = phi_idx + i * stride;
    const double* w = W + i * R;
    const int* wi = W_idx + i * R;
    for (int r = 0; r < R; ++r) {
      adj[wi[r]] += g * p[r];
      adj[pi[r]] += g * w[r];
    }
  }
}

// data: R, n, stride, step, then the basis values, then s; index: the basis,
// W column-major, s, step, then the first output W'(0, 0) (R n consecutive,
// column-major).
inline void AdaptWeightsVjp(double* adj, const double* data, const int* index, double scale) {
  const int R = static_cast<int>(data[0]), n = static_cast<int>(data[1]), stride = static_cast<int>(data[2]);
  const double step = data[3];
  const int nb = NumBasisValues(R, stride, n);
  const double* phi = data + 4;
  const double* s = phi + nb;
  const int* phi_idx = index;
  const int* W_idx = index + nb;
  const int* s_idx = W_idx + R * n;
  const int step_idx = s_idx[n];
  double* G = adj + s_idx[n + 1];  // the outputs' adjoints, column-major
  double d_step = 0.0;
  for (int i = 0; i < n; ++i, G += R) {
    const double* p = phi + i * stride;
    const int* pi = phi_idx + i * stride;
    const int* wi = W_idx + i * R;
    const double a = step * s[i];
    double phi_G = 0.0;  // phi_i^T G_i
    for (int r = 0; r < R; ++r) {
      const double g = scale * G[r];
      G[r] = 0.0;
      adj[wi[r]] += g;
      adj[pi[r]] -= a * g;
      phi_G += p[r] * g;
    }
    adj[s_idx[i]] -= step * phi_G;
    d_step -= s[i] * phi_G;
  }
  adj[step_idx] += d_step;
}

}  // namespace internal

template <int N>
void FuzzyWeightedOutputs(const Var* basis, int stride, const Eigen::Matrix<Var, Eigen::Dynamic, N>& W, Var* y) {
  const int R = static_cast<int>(W.rows()), n = static_cast<int>(W.cols());
  const int nb = internal::NumBasisValues(R, stride, n);
  if (!internal::AnyRecorded(W.data(), R * n) && !internal::AnyRecorded(basis, nb)) {
    for (int i = 0; i < n; ++i) {
      double v = 0.0;
      for (int r = 0; r < R; ++r) v += W(r, i).value() * basis[i * stride + r].value();
      y[i] = Var(v);
    }
    return;
  }
  Tape* tape = Tape::Active();
  size_t d0, i0;
  double* data = internal::GrowData(tape, 3 + nb + R * n, &d0);
  int* index = internal::GrowIndex(tape, nb + R * n + 1, &i0);
  data[0] = R;
  data[1] = n;
  data[2] = stride;
  double* phi = data + 3;
  for (int k = 0; k < nb; ++k) {
    phi[k] = basis[k].value();
    index[k] = basis[k].index();
  }
  double* w = phi + nb;
  for (int k = 0; k < R * n; ++k) {
    w[k] = W.data()[k].value();
    index[nb + k] = W.data()[k].index();
  }
  const int first = tape->NewInputs(n);
  index[nb + R * n] = first;
  for (int i = 0; i < n; ++i) {
    double v = 0.0;
    for (int r = 0; r < R; ++r) v += w[i * R + r] * phi[i * stride + r];
    y[i] = Var::OfRecord(v, first + i);
  }
  tape->AddExternal(first, first + n, internal::WeightedOutputsVjp, d0, i0);
}

template <int N>
void FuzzyAdaptWeights(const Var* basis, int stride, const Var* s, const Var& step,
                       Eigen::Matrix<Var, Eigen::Dynamic, N>* W) {
  const int R = static_cast<int>(W->rows()), n = static_cast<int>(W->cols());
  const int nb = internal::NumBasisValues(R, stride, n);
  Var* w = W->data();
  if (!internal::AnyRecorded(w, R * n) && !internal::AnyRecorded(basis, nb) && !internal::AnyRecorded(s, n) &&
      step.constant()) {
    for (int i = 0; i < n; ++i) {
      const double a = step.value() * s[i].value();
      for (int r = 0; r < R; ++r) w[i * R + r] = Var(w[i * R + r].value() - a * basis[i * stride + r].value());
    }
    return;
  }
  Tape* tape = Tape::Active();
  size_t d0, i0;
  double* data = internal::GrowData(tape, 4 + nb + n, &d0);
  int* index = internal::GrowIndex(tape, nb + R * n + n + 2, &i0);
  data[0] = R;
  data[1] = n;
  data[2] = stride;
  data[3] = step.value();
  double* phi = data + 4;
  for (int k = 0; k < nb; ++k) {
    phi[k] = basis[k].value();
    index[k] = basis[k].index();
  }
  // W's indices only: the law is linear in W.
  for (int k = 0; k < R * n; ++k) index[nb + k] = w[k].index();
  double* sv = phi + nb;
  for (int i = 0; i < n; ++i) {
    sv[i] = s[i].value();
    index[nb + R * n + i] = s[i].index();
  }
  index[nb + R * n + n] = step.index();
  const int first = tape->NewInputs(R * n);
  index[nb + R * n + n + 1] = first;
  for (int i = 0; i < n; ++i) {
    const double a = data[3] * sv[i];
    for (int r = 0; r < R; ++r) {
      const int k = i * R + r;
      w[k] = Var::OfRecord(w[k].value() - a * phi[i * stride + r], first + k);
    }
  }
  tape->AddExternal(first, first + R * n, internal::AdaptWeightsVjp, d0, i0);
}

}  // namespace fassmc::ad
