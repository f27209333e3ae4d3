// Reverse-mode automatic differentiation by a tape: the scalar Var records
// every elementary operation whose result depends on a tape input, as up to
// two (parent, partial derivative) pairs, on the tape of its thread; a sweep
// from the last record to the first then gives the derivative of one output
// (or of any linear combination of outputs, by seeding several) with respect
// to every input at once, for a small constant times the cost of the
// recorded computation.
//
// It serves the discrete adjoint of the sampled-data loop (tuning/adjoint.h),
// which records one control period at a time: a tape stays small (a few
// thousand records) and is cleared between periods. Values that depend on no
// input are constants: they carry no record (index 0, the tape's sink) and
// survive a Clear(); a Var recorded before a Clear() must not be used after it.
//
// The core's templates take Var as they take a Jet: literals as T(0.5),
// comparisons on values, math found by argument-dependent lookup.
#pragma once

#include <Eigen/Core>

#include <cassert>
#include <cmath>
#include <limits>
#include <vector>

// Every operation is a few instructions around a double one: always inlined.
#define FASSMC_AD_INLINE inline __attribute__((always_inline))

namespace fassmc::ad {

class Tape {
 public:
  // One operation's result: d result = da d(node a) + db d(node b).
  struct Record {
    int a, b;
    double da, db;
  };

  Tape() {
    records_.resize(1 << 14);
    capacity_ = static_cast<int>(records_.size());
    Clear();
  }
  // A block of the computation whose vector-Jacobian product is written by
  // hand (where its structure makes that far cheaper than its records would
  // be): its outputs are the records [begin, end), made as inputs are, and
  // the sweep, on reaching them, calls vjp once with the adjoint, the block's
  // numbers (data, index: where AddExternal was told they start in
  // external_data() and external_index()) and a factor its products are
  // scaled by (1 but for fault injection). vjp reads the outputs' adjoints,
  // adds their share to the inputs' and leaves the outputs' entries zero.
  using Vjp = void (*)(double* adjoint, const double* data, const int* index, double scale);
  std::vector<double>& external_data() { return data_; }
  std::vector<int>& external_index() { return index_; }
  void AddExternal(int begin, int end, Vjp vjp, size_t data, size_t index) {
    assert(begin >= 1 && begin <= end && end == size_ && (externals_.empty() || externals_.back().end <= begin));
    externals_.push_back({begin, end, vjp, data, index, 1.0});
  }

  // Forgets every record; only record 0 (the sink constants point to) stays.
  void Clear() {
    records_[0] = {0, 0, 0.0, 0.0};
    size_ = 1;
    externals_.clear();
    data_.clear();
    index_.clear();
  }
  int size() const { return size_; }
  FASSMC_AD_INLINE int Push(int a, double da, int b, double db) {
    if (size_ == capacity_) Grow();
    records_[size_] = {a, b, da, db};
    return size_++;
  }
  // Multiplies the partial derivatives of records [begin, end) by `factor`
  // (fault injection, for tests of the checks).
  void ScalePartials(int begin, int end, double factor) {
    for (int i = begin; i < end; ++i) {
      records_[i].da *= factor;
      records_[i].db *= factor;
    }
    for (External& e : externals_) {
      if (e.begin >= begin && e.end <= end) e.scale *= factor;
    }
  }
  // A new independent variable (no parents).
  int NewInput() { return Push(0, 0.0, 0, 0.0); }
  // `count` new ones, consecutive: the first's index.
  int NewInputs(int count) {
    while (size_ + count > capacity_) Grow();
    const int first = size_;
    for (int k = 0; k < count; ++k) records_[size_ + k] = {0, 0, 0.0, 0.0};
    size_ += count;
    return first;
  }

  // The reverse sweep: on entry (*adjoint)[i] holds the seed of record i
  // (at least size() entries); on return, the derivative of the seeded
  // combination with respect to every input, in the inputs' entries.
  // Every other entry is left zero (the sink's, 0, holds garbage), so a
  // buffer swept once needs only its inputs' entries cleared to be seeded again.
  void Sweep(std::vector<double>* adjoint) const {
    assert(static_cast<int>(adjoint->size()) >= size());
    double* adj = adjoint->data();
    // The records above each hand-written block, then the block, from the last.
    int top = size_ - 1;
    for (auto e = externals_.rbegin(); e != externals_.rend(); ++e) {
      SweepRecords(adj, e->end, top);
      e->vjp(adj, data_.data() + e->data, index_.data() + e->index, e->scale);
      top = e->begin - 1;
    }
    SweepRecords(adj, 1, top);
  }

  // The tape operations of this thread are recorded on (set by TapeScope).
  static Tape*& Active() { return active_; }

 private:
  struct External {
    int begin, end;
    Vjp vjp;
    size_t data, index;
    double scale;
  };
  // Records hi down to lo.
  void SweepRecords(double* adj, int lo, int hi) const {
    const Record* r = records_.data();
    for (int i = hi; i >= lo; --i) {
      const double g = adj[i];
      if (r[i].a == 0 && r[i].b == 0) continue;  // an input keeps its derivative
      adj[i] = 0.0;
      adj[r[i].a] += r[i].da * g;
      adj[r[i].b] += r[i].db * g;
    }
  }
  __attribute__((noinline)) void Grow() {
    records_.resize(2 * records_.size());
    capacity_ = static_cast<int>(records_.size());
  }

  inline static thread_local Tape* active_ = nullptr;
  std::vector<Record> records_;
  int size_ = 1, capacity_ = 0;
  std::vector<External> externals_;
  std::vector<double> data_;
  std::vector<int> index_;
};

// Makes `tape` this thread's active tape for the scope's lifetime.
class TapeScope {
 public:
  explicit TapeScope(Tape* tape) : previous_(Tape::Active()) { Tape::Active() = tape; }
  ~TapeScope() { Tape::Active() = previous_; }
  TapeScope(const TapeScope&) = delete;
  TapeScope& operator=(const TapeScope&) = delete;

 private:
  Tape* previous_;
};

class Var {
 public:
  Var() = default;
  explicit Var(double v) : v_(v) {}
  // A new input on the active tape.
  static Var Input(double v) {
    Var x(v);
    x.i_ = Tape::Active()->NewInput();
    return x;
  }
  // The variable of record `index` (from Tape::NewInputs), of value v.
  static Var OfRecord(double v, int index) {
    Var x(v);
    x.i_ = index;
    return x;
  }
  double value() const { return v_; }
  int index() const { return i_; }  // 0: a constant
  bool constant() const { return i_ == 0; }

  // result = f(a) with f'(a) = da.
  FASSMC_AD_INLINE static Var Unary(double v, const Var& a, double da) {
    Var r(v);
    if (a.i_ != 0) r.i_ = Tape::Active()->Push(a.i_, da, 0, 0.0);
    return r;
  }
  // result = f(a, b) with partials da, db.
  FASSMC_AD_INLINE static Var Binary(double v, const Var& a, double da, const Var& b, double db) {
    Var r(v);
    if (a.i_ != 0 || b.i_ != 0) r.i_ = Tape::Active()->Push(a.i_, da, b.i_, db);
    return r;
  }

  Var& operator+=(const Var& b);
  Var& operator-=(const Var& b);
  Var& operator*=(const Var& b);
  Var& operator/=(const Var& b) {
    const double r = v_ / b.v_;
    return *this = Binary(r, *this, 1.0 / b.v_, b, -r / b.v_);
  }
  Var& operator+=(double b) { v_ += b; return *this; }
  Var& operator-=(double b) { v_ -= b; return *this; }
  Var& operator*=(double b) { return *this = Unary(v_ * b, *this, b); }
  Var& operator/=(double b) { return *this = Unary(v_ / b, *this, 1.0 / b); }

 private:
  double v_ = 0.0;
  int i_ = 0;
};

// ---- arithmetic
FASSMC_AD_INLINE Var operator+(const Var& a) { return a; }
FASSMC_AD_INLINE Var operator-(const Var& a) { return Var::Unary(-a.value(), a, -1.0); }
// Structural zeros and ones (a constant 0 or 1, as in Psi's identity block)
// leave no record: a + 0 and a * 1 are a, a * 0 is the constant a.value() * 0.
FASSMC_AD_INLINE Var operator+(const Var& a, const Var& b) {
  if (b.constant() && b.value() == 0.0) return a;
  if (a.constant() && a.value() == 0.0) return b;
  return Var::Binary(a.value() + b.value(), a, 1.0, b, 1.0);
}
FASSMC_AD_INLINE Var operator-(const Var& a, const Var& b) {
  if (b.constant() && b.value() == 0.0) return a;
  return Var::Binary(a.value() - b.value(), a, 1.0, b, -1.0);
}
FASSMC_AD_INLINE Var operator*(const Var& a, const Var& b) {
  if (b.constant()) {
    if (b.value() == 1.0) return a;
    if (b.value() == 0.0) return Var(a.value() * 0.0);
  } else if (a.constant()) {
    if (a.value() == 1.0) return b;
    if (a.value() == 0.0) return Var(0.0 * b.value());
  }
  return Var::Binary(a.value() * b.value(), a, b.value(), b, a.value());
}
FASSMC_AD_INLINE Var operator/(const Var& a, const Var& b) {
  const double r = a.value() / b.value();
  return Var::Binary(r, a, 1.0 / b.value(), b, -r / b.value());
}
FASSMC_AD_INLINE Var operator+(const Var& a, double b) { Var r = a; r += b; return r; }
FASSMC_AD_INLINE Var operator+(double a, const Var& b) { Var r = b; r += a; return r; }
FASSMC_AD_INLINE Var operator-(const Var& a, double b) { Var r = a; r -= b; return r; }
FASSMC_AD_INLINE Var operator-(double a, const Var& b) { return Var::Unary(a - b.value(), b, -1.0); }
FASSMC_AD_INLINE Var operator*(const Var& a, double b) { return Var::Unary(a.value() * b, a, b); }
FASSMC_AD_INLINE Var operator*(double a, const Var& b) { return Var::Unary(a * b.value(), b, a); }
FASSMC_AD_INLINE Var operator/(const Var& a, double b) { return Var::Unary(a.value() / b, a, 1.0 / b); }
FASSMC_AD_INLINE Var operator/(double a, const Var& b) {
  const double r = a / b.value();
  return Var::Unary(r, b, -r / b.value());
}

FASSMC_AD_INLINE Var& Var::operator+=(const Var& b) { return *this = *this + b; }
FASSMC_AD_INLINE Var& Var::operator-=(const Var& b) { return *this = *this - b; }
FASSMC_AD_INLINE Var& Var::operator*=(const Var& b) { return *this = *this * b; }

// ---- comparisons, on values
#define FASSMC_AD_COMPARE(op)                                                               \
  FASSMC_AD_INLINE bool operator op(const Var& a, const Var& b) { return a.value() op b.value(); } \
  FASSMC_AD_INLINE bool operator op(const Var& a, double b) { return a.value() op b; }             \
  FASSMC_AD_INLINE bool operator op(double a, const Var& b) { return a op b.value(); }
FASSMC_AD_COMPARE(<)
FASSMC_AD_COMPARE(>)
FASSMC_AD_COMPARE(<=)
FASSMC_AD_COMPARE(>=)
FASSMC_AD_COMPARE(==)
FASSMC_AD_COMPARE(!=)
#undef FASSMC_AD_COMPARE

// ---- functions (found by argument-dependent lookup beside std::)
FASSMC_AD_INLINE Var sqrt(const Var& a) {
  const double r = std::sqrt(a.value());
  return Var::Unary(r, a, 0.5 / r);
}
FASSMC_AD_INLINE Var exp(const Var& a) {
  const double r = std::exp(a.value());
  return Var::Unary(r, a, r);
}
FASSMC_AD_INLINE Var log(const Var& a) { return Var::Unary(std::log(a.value()), a, 1.0 / a.value()); }
FASSMC_AD_INLINE Var sin(const Var& a) { return Var::Unary(std::sin(a.value()), a, std::cos(a.value())); }
FASSMC_AD_INLINE Var cos(const Var& a) { return Var::Unary(std::cos(a.value()), a, -std::sin(a.value())); }
FASSMC_AD_INLINE Var tan(const Var& a) {
  const double r = std::tan(a.value());
  return Var::Unary(r, a, 1.0 + r * r);
}
FASSMC_AD_INLINE Var tanh(const Var& a) {
  const double r = std::tanh(a.value());
  return Var::Unary(r, a, 1.0 - r * r);
}
FASSMC_AD_INLINE Var acos(const Var& a) {
  return Var::Unary(std::acos(a.value()), a, -1.0 / std::sqrt(1.0 - a.value() * a.value()));
}
FASSMC_AD_INLINE Var asin(const Var& a) {
  return Var::Unary(std::asin(a.value()), a, 1.0 / std::sqrt(1.0 - a.value() * a.value()));
}
FASSMC_AD_INLINE Var atan(const Var& a) { return Var::Unary(std::atan(a.value()), a, 1.0 / (1.0 + a.value() * a.value())); }
// atan2(y, x): d/dy = x / (x^2 + y^2), d/dx = -y / (x^2 + y^2).
FASSMC_AD_INLINE Var atan2(const Var& y, const Var& x) {
  const double r2 = x.value() * x.value() + y.value() * y.value();
  return Var::Binary(std::atan2(y.value(), x.value()), y, x.value() / r2, x, -y.value() / r2);
}
// |a|, with derivative sign(a) (0 at 0, as for a Jet).
FASSMC_AD_INLINE Var abs(const Var& a) {
  const double s = a.value() > 0 ? 1.0 : (a.value() < 0 ? -1.0 : 0.0);
  return Var::Unary(std::abs(a.value()), a, s);
}
FASSMC_AD_INLINE Var fabs(const Var& a) { return abs(a); }
FASSMC_AD_INLINE Var pow(const Var& a, double b) {
  const double r = std::pow(a.value(), b);
  return Var::Unary(r, a, b * std::pow(a.value(), b - 1.0));
}
FASSMC_AD_INLINE Var abs2(const Var& a) { return a * a; }
FASSMC_AD_INLINE bool isfinite(const Var& a) { return std::isfinite(a.value()); }
FASSMC_AD_INLINE bool isnan(const Var& a) { return std::isnan(a.value()); }
FASSMC_AD_INLINE bool isinf(const Var& a) { return std::isinf(a.value()); }

}  // namespace fassmc::ad

namespace Eigen {

template <>
struct NumTraits<fassmc::ad::Var> : GenericNumTraits<fassmc::ad::Var> {
  using Var = fassmc::ad::Var;
  using Real = Var;
  using NonInteger = Var;
  using Nested = Var;
  using Literal = Var;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 1,
    ReadCost = 1,
    AddCost = 2,
    MulCost = 3
  };
  static Var epsilon() { return Var(std::numeric_limits<double>::epsilon()); }
  static Var dummy_precision() { return Var(1e-12); }
  static Var highest() { return Var(std::numeric_limits<double>::max()); }
  static Var lowest() { return Var(std::numeric_limits<double>::lowest()); }
  static Var infinity() { return Var(std::numeric_limits<double>::infinity()); }
  static Var quiet_NaN() { return Var(std::numeric_limits<double>::quiet_NaN()); }
  static int digits10() { return std::numeric_limits<double>::digits10; }
  static int digits() { return std::numeric_limits<double>::digits; }
};

template <typename BinaryOp>
struct ScalarBinaryOpTraits<fassmc::ad::Var, double, BinaryOp> {
  using ReturnType = fassmc::ad::Var;
};
template <typename BinaryOp>
struct ScalarBinaryOpTraits<double, fassmc::ad::Var, BinaryOp> {
  using ReturnType = fassmc::ad::Var;
};

}  // namespace Eigen
