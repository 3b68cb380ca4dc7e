#include "geometry/field/expression.hpp"

#include <fmt/format.h>

#include <cctype>
#include <charconv>
#include <cmath>
#include <numbers>
#include <vector>

namespace raycast::field {
namespace {

struct Function {
  std::string_view name;
  Op op;
  int arity;  // -1: two or more (min, max)
};
constexpr Function kFunctions[] = {
    {"pow", Op::kPow, 2},   {"sqrt", Op::kSqrt, 1}, {"abs", Op::kAbs, 1},     {"min", Op::kMin, -1},
    {"max", Op::kMax, -1},  {"sin", Op::kSin, 1},   {"cos", Op::kCos, 1},     {"tan", Op::kTan, 1},
    {"exp", Op::kExp, 1},   {"log", Op::kLog, 1},   {"atan2", Op::kAtan2, 2}, {"floor", Op::kFloor, 1},
};

class Parser {
 public:
  Parser(std::string_view text, Tape& tape, Reg x, Reg y, Reg z) : s_(text), tape_(tape), x_(x), y_(y), z_(z) {}

  Reg run() {
    skip();
    if (pos_ >= s_.size()) throw SyntaxError(pos_, "the expression is empty");
    const Reg r = sum(0);
    skip();
    if (pos_ < s_.size()) {
      if (s_[pos_] == ')') throw SyntaxError(pos_, "')' without a matching '('");
      throw SyntaxError(pos_, fmt::format("expected an operator or the end of the expression, found {}",
                                          shown(pos_)));
    }
    return r;
  }

 private:
  void skip() {
    while (pos_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[pos_]))) ++pos_;
  }
  bool eat(char c) {
    skip();
    if (pos_ < s_.size() && s_[pos_] == c) {
      ++pos_;
      return true;
    }
    return false;
  }
  std::string shown(size_t at) const {
    if (at >= s_.size()) return "the end of the expression";
    const unsigned char c = static_cast<unsigned char>(s_[at]);
    if (std::isalpha(c) || c == '_') {
      size_t e = at;
      while (e < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[e])) || s_[e] == '_')) ++e;
      return fmt::format("'{}'", s_.substr(at, e - at));
    }
    if (c < 0x20 || c >= 0x7f) return fmt::format("byte 0x{:02x}", c);
    return fmt::format("'{}'", s_[at]);
  }
  void deeper(int depth) const {
    if (depth > kMaxExpressionDepth)
      throw SyntaxError(pos_, fmt::format("the expression is nested more than {} deep", kMaxExpressionDepth));
  }

  // sum := product (('+' | '-') product)*
  Reg sum(int depth) {
    deeper(depth);
    Reg r = product(depth + 1);
    while (true) {
      if (eat('+'))
        r = tape_.binary(Op::kAdd, r, product(depth + 1));
      else if (eat('-'))
        r = tape_.binary(Op::kSub, r, product(depth + 1));
      else
        return r;
    }
  }
  // product := unary (('*' | '/') unary)*
  Reg product(int depth) {
    deeper(depth);
    Reg r = unary(depth + 1);
    while (true) {
      if (eat('*'))
        r = tape_.binary(Op::kMul, r, unary(depth + 1));
      else if (eat('/'))
        r = tape_.binary(Op::kDiv, r, unary(depth + 1));
      else
        return r;
    }
  }
  // unary := ('-' | '+') unary | power
  Reg unary(int depth) {
    deeper(depth);
    if (eat('-')) return tape_.unary(Op::kNeg, unary(depth + 1));
    if (eat('+')) return unary(depth + 1);
    return power(depth + 1);
  }
  // power := primary ('^' unary)?   right-associative; the exponent may be signed (2^-x)
  Reg power(int depth) {
    deeper(depth);
    const Reg base = primary(depth + 1);
    if (!eat('^')) return base;
    const Reg e = unary(depth + 1);
    return raise(base, e);
  }
  Reg raise(Reg base, Reg e) {
    if (tape_.is_constant(e)) {
      const double n = tape_.constant_value(e);
      if (n == std::nearbyint(n) && std::fabs(n) <= 64) return tape_.power_int(base, static_cast<int>(n));
    }
    return tape_.binary(Op::kPow, base, e);
  }
  Reg primary(int depth) {
    deeper(depth);
    skip();
    if (pos_ >= s_.size()) throw SyntaxError(pos_, "expected a number, x, y, z, a function or '(' at the end of the expression");
    const char c = s_[pos_];
    if (c == '(') {
      const size_t open = pos_++;
      const Reg r = sum(depth + 1);
      if (!eat(')')) {
        skip();
        if (pos_ >= s_.size()) throw SyntaxError(open, "'(' is never closed");
        throw SyntaxError(pos_, fmt::format("expected ')' or an operator, found {}", shown(pos_)));
      }
      return r;
    }
    if (std::isdigit(static_cast<unsigned char>(c)) || c == '.') return number();
    if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') return name(depth);
    throw SyntaxError(pos_, fmt::format("expected a number, x, y, z, a function or '(', found {}", shown(pos_)));
  }
  Reg number() {
    const size_t start = pos_;
    size_t e = pos_;
    while (e < s_.size() && std::isdigit(static_cast<unsigned char>(s_[e]))) ++e;
    if (e < s_.size() && s_[e] == '.') {
      ++e;
      while (e < s_.size() && std::isdigit(static_cast<unsigned char>(s_[e]))) ++e;
    }
    if (e == start + 1 && s_[start] == '.') throw SyntaxError(start, "'.' is not a number");
    if (e < s_.size() && (s_[e] == 'e' || s_[e] == 'E')) {
      size_t k = e + 1;
      if (k < s_.size() && (s_[k] == '+' || s_[k] == '-')) ++k;
      if (k >= s_.size() || !std::isdigit(static_cast<unsigned char>(s_[k])))
        throw SyntaxError(e, "the number's exponent has no digits");
      while (k < s_.size() && std::isdigit(static_cast<unsigned char>(s_[k]))) ++k;
      e = k;
    }
    double v = 0;
    const auto res = std::from_chars(s_.data() + start, s_.data() + e, v);
    if (res.ec != std::errc() || !std::isfinite(v))
      throw SyntaxError(start, fmt::format("'{}' is not a finite number", s_.substr(start, e - start)));
    pos_ = e;
    if (pos_ < s_.size() && (std::isalpha(static_cast<unsigned char>(s_[pos_])) || s_[pos_] == '_'))
      throw SyntaxError(pos_, fmt::format("expected an operator after the number, found {} (write '2*x', not '2x')", shown(pos_)));
    return tape_.constant(v);
  }
  Reg name(int depth) {
    const size_t start = pos_;
    while (pos_ < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[pos_])) || s_[pos_] == '_')) ++pos_;
    const std::string_view id = s_.substr(start, pos_ - start);
    if (id == "x") return x_;
    if (id == "y") return y_;
    if (id == "z") return z_;
    if (id == "pi" || id == "PI") return tape_.constant(std::numbers::pi);
    for (const Function& f : kFunctions) {
      if (f.name != id) continue;
      skip();
      if (!eat('('))
        throw SyntaxError(pos_, fmt::format("expected '(' after the function {}, found {}", id, shown(pos_)));
      std::vector<Reg> args;
      skip();
      if (pos_ < s_.size() && s_[pos_] == ')') throw SyntaxError(pos_, fmt::format("{}() needs an argument", id));
      while (true) {
        args.push_back(sum(depth + 1));
        if (eat(',')) continue;
        if (eat(')')) break;
        skip();
        throw SyntaxError(pos_, fmt::format("expected ',' or ')' in {}(), found {}", id, shown(pos_)));
      }
      const int n = static_cast<int>(args.size());
      if (f.arity > 0 && n != f.arity)
        throw SyntaxError(start, fmt::format("{}() takes {} argument{}, found {}", id, f.arity,
                                             f.arity == 1 ? "" : "s", n));
      if (f.arity < 0 && n < 2) throw SyntaxError(start, fmt::format("{}() takes two or more arguments", id));
      if (f.op == Op::kPow) return raise(args[0], args[1]);
      if (f.arity == 1) return tape_.unary(f.op, args[0]);
      Reg r = args[0];
      for (size_t i = 1; i < args.size(); ++i) r = tape_.binary(f.op, r, args[i]);
      return r;
    }
    std::string known;
    for (const Function& f : kFunctions) known += fmt::format("{}{}", known.empty() ? "" : " ", f.name);
    throw SyntaxError(start, fmt::format("unknown name '{}' (the expression knows x, y, z, pi and {})", id, known));
  }

  std::string_view s_;
  size_t pos_ = 0;
  Tape& tape_;
  Reg x_, y_, z_;
};

}  // namespace

Reg emit_expression(std::string_view text, Tape& tape, Reg x, Reg y, Reg z) {
  return Parser(text, tape, x, y, z).run();
}

Tape compile_expression(std::string_view text) {
  Tape tape;
  tape.finish(emit_expression(text, tape, tape.x(), tape.y(), tape.z()));
  return tape;
}

}  // namespace raycast::field
