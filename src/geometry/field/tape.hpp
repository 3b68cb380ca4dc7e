// A field expression compiled once to a flat tape: instruction i computes
// register i from earlier registers (single assignment, no tree walk per
// sample), the last register is the field's value. One evaluator, templated
// on the number type, serves points (double), pieces of a ray (Interval),
// gradients (Dual<double, 3>) and derivative ranges (Dual<Interval, 1>).
// The registers live in a fixed array on the stack: no allocation per
// sample, so tapes are limited to kMaxLength instructions.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "geometry/field/dual.hpp"
#include "geometry/field/interval.hpp"
#include "math/vec.hpp"

namespace raycast::field {

enum class Op : uint8_t {
  kConst,  // c
  kX,      // the point's coordinates
  kY,
  kZ,
  kAdd,  // a + b
  kSub,
  kMul,
  kDiv,
  kNeg,     // -a
  kPowInt,  // a ^ n (n an integer constant)
  kPow,     // a ^ b
  kSqrt,
  kAbs,
  kMin,
  kMax,
  kSin,
  kCos,
  kTan,
  kExp,
  kLog,
  kAtan2,  // atan2(a, b)
  kFloor,
};

struct Instr {
  Op op = Op::kConst;
  int32_t n = 0;       // kPowInt's exponent
  uint32_t a = 0, b = 0;  // operand registers
  double c = 0;        // kConst's value
};

/// A register index on a tape.
using Reg = uint32_t;

class Tape {
 public:
  static constexpr size_t kMaxLength = 2048;

  /// The input registers (0, 1, 2: x, y, z) are made by the constructor.
  Tape();

  Reg x() const { return 0; }
  Reg y() const { return 1; }
  Reg z() const { return 2; }
  Reg constant(double c);
  /// An operation; constant operands are folded (the same double
  /// arithmetic the evaluator would do).
  Reg unary(Op op, Reg a);
  Reg binary(Op op, Reg a, Reg b);
  Reg power_int(Reg a, int n);
  /// The field is the value of register r (the last one, once finish() has run).
  void finish(Reg r);

  bool is_constant(Reg r) const { return code_[r].op == Op::kConst; }
  double constant_value(Reg r) const { return code_[r].c; }
  size_t size() const { return code_.size(); }
  bool too_long() const { return code_.size() > kMaxLength; }
  const std::vector<Instr>& code() const { return code_; }
  /// The tape as text, one instruction a line ("r5 = mul r3 r4").
  std::string listing() const;

  template <class T>
  T eval(const T& px, const T& py, const T& pz) const;

  double value(const Vec3& p) const { return eval<double>(p.x, p.y, p.z); }
  Interval range(const Interval& x, const Interval& y, const Interval& z) const {
    return eval<Interval>(x, y, z);
  }
  /// The value and gradient at p.
  Dual<double, 3> gradient(const Vec3& p) const;

  // ---- Distance bounds, for sphere tracing (geometry/primitives/implicit) ----
  /// A Lipschitz constant L proven for the whole field: |f(p) - f(q)| <=
  /// L |p - q| everywhere (1 for a true distance; the field nodes compose
  /// theirs), +inf where none is known (an expression, an ellipsoid, a twist).
  double lipschitz() const { return lipschitz_; }
  void set_lipschitz(double l) { lipschitz_ = l; }

  /// Lipschitz bounds cell by cell over a box: the box cut into kCells³
  /// cells, each cell's bound the largest gradient length interval
  /// arithmetic of the gradient (Dual<Interval, 3>) allows over the cell,
  /// grown by a relative 1e-6 so that rounding of the ray's points does not
  /// leave it; +inf where the field may jump or is unbounded there (a
  /// floor's step, atan2's cut, a division by 0, sqrt at 0), and never more
  /// than lipschitz(). A field that is continuous with a bounded gradient on
  /// a convex cell is Lipschitz there with the gradient's largest length.
  static constexpr int kCells = 8;
  struct Cells {
    Vec3 lo{0, 0, 0}, size{0, 0, 0};  // the box's corner and a cell's size
    std::vector<double> bound;        // kCells³ bounds, x fastest; empty: none
    double at(int i, int j, int k) const {
      return bound[(static_cast<size_t>(k) * kCells + static_cast<size_t>(j)) * kCells + static_cast<size_t>(i)];
    }
  };
  void bound_cells(const Vec3& lo, const Vec3& hi);
  const Cells& cells() const { return cells_; }
  /// Whether sphere tracing has anything to step by: a global constant or cells.
  bool has_bounds() const { return std::isfinite(lipschitz_) || !cells_.bound.empty(); }

 private:
  Reg push(const Instr& in);
  std::vector<Instr> code_;
  double lipschitz_ = std::numeric_limits<double>::infinity();
  Cells cells_;
};

/// min and max of doubles propagate NaN, as the intervals' do (std::min's
/// answer would depend on the operands' order).
inline double min_of(double a, double b) { return std::isnan(a) || std::isnan(b) ? a + b : std::min(a, b); }
inline double max_of(double a, double b) { return std::isnan(a) || std::isnan(b) ? a + b : std::max(a, b); }
template <class T>
T min_of(const T& a, const T& b) {
  return min(a, b);
}
template <class T>
T max_of(const T& a, const T& b) {
  return max(a, b);
}

template <class T>
T apply(const Instr& in, const T* r) {
  const T& a = r[in.a];
  const T& b = r[in.b];
  switch (in.op) {
    case Op::kConst:
    case Op::kX:
    case Op::kY:
    case Op::kZ:
      break;  // set by eval
    case Op::kAdd:
      return a + b;
    case Op::kSub:
      return a - b;
    case Op::kMul:
      return a * b;
    case Op::kDiv:
      return a / b;
    case Op::kNeg:
      return -a;
    case Op::kPowInt:
      return pow_int(a, in.n);
    case Op::kPow: {
      using std::pow;
      return pow(a, b);
    }
    case Op::kSqrt: {
      using std::sqrt;
      return sqrt(a);
    }
    case Op::kAbs: {
      using std::abs;
      return abs(a);
    }
    case Op::kMin:
      return min_of(a, b);
    case Op::kMax:
      return max_of(a, b);
    case Op::kSin: {
      using std::sin;
      return sin(a);
    }
    case Op::kCos: {
      using std::cos;
      return cos(a);
    }
    case Op::kTan: {
      using std::tan;
      return tan(a);
    }
    case Op::kExp: {
      using std::exp;
      return exp(a);
    }
    case Op::kLog: {
      using std::log;
      return log(a);
    }
    case Op::kAtan2: {
      using std::atan2;
      return atan2(a, b);
    }
    case Op::kFloor: {
      using std::floor;
      return floor(a);
    }
  }
  return a;
}

/// A constant of the evaluator's number type.
inline double constant_of(double c, const double*) { return c; }
inline Interval constant_of(double c, const Interval*) { return Interval::point(c); }
template <class B, int N>
Dual<B, N> constant_of(double c, const Dual<B, N>*) {
  return Dual<B, N>::constant(B{c});
}

template <class T>
T Tape::eval(const T& px, const T& py, const T& pz) const {
  T r[kMaxLength];
  const size_t n = code_.size();
  r[0] = px;
  r[1] = py;
  r[2] = pz;
  for (size_t i = 3; i < n; ++i) {
    const Instr& in = code_[i];
    r[i] = in.op == Op::kConst ? constant_of(in.c, static_cast<const T*>(nullptr)) : apply(in, r);
  }
  return r[n - 1];
}

}  // namespace raycast::field
