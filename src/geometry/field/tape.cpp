#include "geometry/field/tape.hpp"

#include <fmt/format.h>

#include <cstring>
#include <unordered_map>

namespace raycast::field {

Tape::Tape() {
  code_.push_back({Op::kX});
  code_.push_back({Op::kY});
  code_.push_back({Op::kZ});
}

Reg Tape::push(const Instr& in) {
  code_.push_back(in);
  return static_cast<Reg>(code_.size() - 1);
}

Reg Tape::constant(double c) {
  Instr in;
  in.op = Op::kConst;
  in.c = c;
  return push(in);
}

Reg Tape::unary(Op op, Reg a) {
  Instr in;
  in.op = op;
  in.a = a;
  if (is_constant(a)) {
    const double r[1] = {code_[a].c};
    Instr folded = in;
    folded.a = 0;
    return constant(apply(folded, r));
  }
  return push(in);
}

Reg Tape::binary(Op op, Reg a, Reg b) {
  Instr in;
  in.op = op;
  in.a = a;
  in.b = b;
  if (is_constant(a) && is_constant(b)) {
    const double r[2] = {code_[a].c, code_[b].c};
    Instr folded = in;
    folded.a = 0;
    folded.b = 1;
    return constant(apply(folded, r));
  }
  return push(in);
}

Reg Tape::power_int(Reg a, int n) {
  if (n == 1) return a;
  Instr in;
  in.op = Op::kPowInt;
  in.a = a;
  in.n = n;
  if (is_constant(a)) {
    const double r[1] = {code_[a].c};
    Instr folded = in;
    folded.a = 0;
    return constant(apply(folded, r));
  }
  return push(in);
}

namespace {
bool is_binary(Op op) {
  return op == Op::kAdd || op == Op::kSub || op == Op::kMul || op == Op::kDiv || op == Op::kPow || op == Op::kMin ||
         op == Op::kMax || op == Op::kAtan2;
}
bool is_unary(Op op) { return op >= Op::kNeg && !is_binary(op); }
}  // namespace

void Tape::finish(Reg r) {
  // Common subexpressions once: an instruction equal to an earlier one
  // (the same operation on the same registers, after those are merged in
  // turn) is replaced by it, so a field text that repeats a term (a smooth
  // minimum names its operands twice) evaluates it once. The same
  // arithmetic in the same order: the values are the same bits.
  {
    std::vector<Reg> canon(code_.size());
    std::unordered_map<std::string, Reg> seen;
    for (size_t i = 0; i < code_.size(); ++i) {
      Instr& in = code_[i];
      const bool has_a = is_unary(in.op) || is_binary(in.op), has_b = is_binary(in.op);
      if (has_a) in.a = canon[in.a];
      if (has_b) in.b = canon[in.b];
      std::string key(sizeof(Op) + sizeof(int32_t) + 2 * sizeof(Reg) + sizeof(double), '\0');
      char* k = key.data();
      std::memcpy(k, &in.op, sizeof(Op));
      std::memcpy(k + sizeof(Op), &in.n, sizeof(int32_t));
      const Reg a = has_a ? in.a : 0, b = has_b ? in.b : 0;
      std::memcpy(k + sizeof(Op) + sizeof(int32_t), &a, sizeof(Reg));
      std::memcpy(k + sizeof(Op) + sizeof(int32_t) + sizeof(Reg), &b, sizeof(Reg));
      const double c = in.op == Op::kConst ? in.c : 0;
      std::memcpy(k + sizeof(Op) + sizeof(int32_t) + 2 * sizeof(Reg), &c, sizeof(double));
      const auto [it, fresh] = seen.try_emplace(std::move(key), static_cast<Reg>(i));
      canon[i] = fresh ? static_cast<Reg>(i) : it->second;
    }
    r = canon[r];
  }
  // Only what the result uses stays (folded constants' operands go), in
  // the same order, so every operand still comes before its use.
  std::vector<uint8_t> live(code_.size(), 0);
  live[0] = live[1] = live[2] = 1;
  live[r] = 1;
  for (size_t i = r + 1; i-- > 3;) {
    if (!live[i]) continue;
    const Instr& in = code_[i];
    if (is_unary(in.op) || is_binary(in.op)) live[in.a] = 1;
    if (is_binary(in.op)) live[in.b] = 1;
  }
  std::vector<Reg> index(code_.size(), 0);
  std::vector<Instr> kept;
  for (size_t i = 0; i <= std::max<size_t>(r, 2); ++i) {  // the inputs always stay
    if (!live[i]) continue;
    Instr in = code_[i];
    in.a = index[in.a];
    in.b = index[in.b];
    index[i] = static_cast<Reg>(kept.size());
    kept.push_back(in);
  }
  code_ = std::move(kept);
  r = index[r];
  // The value must be the last register; an input or an earlier one is
  // copied (x + 0 would round differently only for -0).
  if (r != code_.size() - 1 || r < 3) {
    Instr in;
    in.op = Op::kMax;  // max(r, r) = r, for every number type
    in.a = r;
    in.b = r;
    code_.push_back(in);
  }
}

Dual<double, 3> Tape::gradient(const Vec3& p) const {
  Dual<double, 3> x, y, z;
  x.v = p.x;
  y.v = p.y;
  z.v = p.z;
  x.d = {1, 0, 0};
  y.d = {0, 1, 0};
  z.d = {0, 0, 1};
  return eval(x, y, z);
}

void Tape::bound_cells(const Vec3& lo, const Vec3& hi) {
  cells_ = {};
  if (!is_finite(lo) || !is_finite(hi) || !(lo.x < hi.x && lo.y < hi.y && lo.z < hi.z)) return;
  Cells c;
  c.lo = lo;
  c.size = (hi - lo) * (1.0 / kCells);
  c.bound.resize(static_cast<size_t>(kCells) * kCells * kCells);
  bool any = false;
  std::vector<Dual<Interval, 3>> regs(code_.size());
  for (int k = 0; k < kCells; ++k)
    for (int j = 0; j < kCells; ++j)
      for (int i = 0; i < kCells; ++i) {
        Dual<Interval, 3> p[3];
        const int idx[3] = {i, j, k};
        for (int a = 0; a < 3; ++a) {
          const double c0 = lo[a] + c.size[a] * idx[a], c1 = lo[a] + c.size[a] * (idx[a] + 1);
          const double pad = 1e-6 * c.size[a];
          p[a] = Dual<Interval, 3>::constant(Interval{c0 - pad, c1 + pad});
          p[a].d[static_cast<size_t>(a)] = Interval::point(1);
        }
        // Every register's range finite: the field has no NaN point and no
        // partly left domain in the cell (whose "whole" an enclosing min
        // or max could hide from the result's range).
        regs[0] = p[0];
        regs[1] = p[1];
        regs[2] = p[2];
        bool finite_value = true;
        for (size_t r = 3; r < code_.size(); ++r) {
          const Instr& in = code_[r];
          regs[r] = in.op == Op::kConst ? Dual<Interval, 3>::constant(Interval::point(in.c)) : apply(in, regs.data());
          finite_value &= std::isfinite(regs[r].v.lo) && std::isfinite(regs[r].v.hi);
        }
        const Dual<Interval, 3>& g = regs.back();
        double sum = 0;
        for (const Interval& gi : g.d) {
          const double m = std::max(std::fabs(gi.lo), std::fabs(gi.hi));
          sum += m * m;
        }
        // Rounded up: the square root and the sum of squares are within a few ulps.
        double l = std::sqrt(sum) * (1 + 1e-12);
        if (!std::isfinite(l) || !finite_value) l = std::numeric_limits<double>::infinity();
        l = std::min(l, lipschitz_);
        any |= std::isfinite(l);
        c.bound[(static_cast<size_t>(k) * kCells + static_cast<size_t>(j)) * kCells + static_cast<size_t>(i)] = l;
      }
  if (any) cells_ = std::move(c);
}

std::string Tape::listing() const {
  static constexpr const char* kNames[] = {"const", "x",   "y",   "z",   "add", "sub",   "mul",  "div",
                                           "neg",   "powi", "pow", "sqrt", "abs", "min",  "max",  "sin",
                                           "cos",   "tan", "exp", "log", "atan2", "floor"};
  std::string out;
  for (size_t i = 0; i < code_.size(); ++i) {
    const Instr& in = code_[i];
    out += fmt::format("r{} = {}", i, kNames[static_cast<int>(in.op)]);
    if (in.op == Op::kConst) out += fmt::format(" {}", in.c);
    if (in.op >= Op::kAdd) out += fmt::format(" r{}", in.a);
    if (in.op == Op::kPowInt) out += fmt::format(" {}", in.n);
    if (in.op == Op::kAdd || in.op == Op::kSub || in.op == Op::kMul || in.op == Op::kDiv ||
        in.op == Op::kPow || in.op == Op::kMin || in.op == Op::kMax || in.op == Op::kAtan2)
      out += fmt::format(" r{}", in.b);
    out += '\n';
  }
  return out;
}

}  // namespace raycast::field
