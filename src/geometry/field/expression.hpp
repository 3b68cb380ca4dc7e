// The implicit() expression language: numbers, x y z, pi, + - * /, ^
// (right-associative, binding tighter than a unary minus: -x^2 = -(x^2)),
// pow(a, b), sqrt abs min max sin cos tan exp log atan2 floor (angles in
// radians), parentheses. Parsed once and emitted into a Tape with the
// point's coordinates given as registers, so a field node can use an
// expression in any frame.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>

#include "geometry/field/tape.hpp"

namespace raycast::field {

/// A malformed expression: the message and the byte offset in the text.
class SyntaxError : public std::runtime_error {
 public:
  SyntaxError(size_t offset, const std::string& message) : std::runtime_error(message), offset_(offset) {}
  size_t offset() const { return offset_; }

 private:
  size_t offset_;
};

/// Deepest nesting of parentheses and operators (the parser recurses).
inline constexpr int kMaxExpressionDepth = 200;

/// Emits the expression into `tape` with x, y, z the given registers and
/// returns its register. Throws SyntaxError.
Reg emit_expression(std::string_view text, Tape& tape, Reg x, Reg y, Reg z);

/// A whole tape of the expression in the point's own coordinates.
Tape compile_expression(std::string_view text);

}  // namespace raycast::field
