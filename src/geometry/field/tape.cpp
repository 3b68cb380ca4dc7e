#include "geometry/field/tape.hpp"

#include <fmt/format.h>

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
  for (size_t i = 0; i <= r; ++i) {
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
