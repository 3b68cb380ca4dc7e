// The shared text cursor of the mesh readers (STL ASCII, OBJ, PLY's header
// and ASCII body, OFF): tokens (runs of non-blank bytes) with their 1-based
// line and column, comments, `\` continuations, and numbers read with
// std::from_chars on views of the file, never iostreams. Every message
// names FILE:LINE:COL. Internal to src/io (not a public header).
#pragma once

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <string>
#include <string_view>
#include <system_error>

#include "raycast/error.hpp"

namespace raycast::text {

inline bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

/// The length of a UTF-8 byte-order mark at the start of `text` (3 or 0).
/// Windows editors write one; every text reader skips it, and counts columns
/// from after it, so that 1:1 is the first character a user sees.
inline size_t bom_length(std::string_view text) {
  return text.size() >= 3 && text.substr(0, 3) == "\xEF\xBB\xBF" ? 3 : 0;
}

inline char lower(char c) { return c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c; }

/// ASCII case-insensitive equality.
inline bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (lower(a[i]) != lower(b[i])) return false;
  return true;
}

/// A token for an error message: quoted, control and non-ASCII bytes
/// escaped, long ones cut.
std::string quote(std::string_view s);

enum class Parsed { kOk, kBad, kOutOfRange };

// The whole token as a double. from_chars takes no leading '+'; OBJ writers
// sometimes emit one.
inline Parsed parse_double(std::string_view s, double& out) {
  if (s.size() > 1 && s[0] == '+' && s[1] != '-' && s[1] != '+') s.remove_prefix(1);
  const char* end = s.data() + s.size();
  const auto [ptr, ec] = std::from_chars(s.data(), end, out);
  if (ptr != end || s.empty()) return Parsed::kBad;
  if (ec == std::errc::result_out_of_range) {
    // Overflow is an error; underflow (1e-400) rounds to a tiny number or 0.
    const std::string copy(s);
    out = std::strtod(copy.c_str(), nullptr);
    return std::isfinite(out) ? Parsed::kOk : Parsed::kOutOfRange;
  }
  return ec == std::errc() ? Parsed::kOk : Parsed::kBad;
}

inline Parsed parse_int(std::string_view s, int64_t& out) {
  if (s.size() > 1 && s[0] == '+' && s[1] != '-' && s[1] != '+') s.remove_prefix(1);
  const char* end = s.data() + s.size();
  const auto [ptr, ec] = std::from_chars(s.data(), end, out);
  if (ptr != end || s.empty()) return Parsed::kBad;
  if (ec == std::errc::result_out_of_range) return Parsed::kOutOfRange;
  return ec == std::errc() ? Parsed::kOk : Parsed::kBad;
}

struct Token {
  std::string_view text;  // empty at the end of a line or of the file
  int line = 0;
  int column = 0;
};

// Walks text by tokens (runs of non-blank bytes) and lines, keeping the
// 1-based line and column of every token.
class TextCursor {
 public:
  TextCursor(std::string_view text, const std::string& file, char comment, bool continuation)
      : s_(text),
        file_(file),
        comment_(comment),
        continuation_(continuation),
        pos_(bom_length(text)),
        line_start_(pos_) {}

  // Skips blanks, a comment and `\`-newline continuations; stops at '\n' or the end.
  void skip_blanks() {
    while (pos_ < s_.size()) {
      const char c = s_[pos_];
      if (is_blank(c)) {
        ++pos_;
      } else if (comment_ != 0 && c == comment_) {
        while (pos_ < s_.size() && s_[pos_] != '\n') ++pos_;  // a comment ends at the real line end
      } else if (at_continuation()) {
        pos_ = s_.find('\n', pos_) + 1;
        new_line();
      } else {
        break;
      }
    }
  }
  bool at_line_end() {
    skip_blanks();
    return pos_ >= s_.size() || s_[pos_] == '\n';
  }
  bool at_eof() const { return pos_ >= s_.size(); }
  // The next token on this line; empty (at the line's end) when there is none.
  Token next_in_line() {
    skip_blanks();
    Token t{{}, line_, column()};
    const size_t start = pos_;
    while (pos_ < s_.size() && s_[pos_] != '\n' && !is_blank(s_[pos_]) &&
           !(comment_ != 0 && s_[pos_] == comment_) && !at_continuation())
      ++pos_;
    t.text = s_.substr(start, pos_ - start);
    return t;
  }
  // The next token on any line; empty at the end of the file.
  Token next_token() {
    while (at_line_end() && !at_eof()) next_line();
    return next_in_line();
  }
  // Skips lines with nothing but blanks and comments; false at the end of the file.
  bool skip_blank_lines() {
    while (at_line_end()) {
      if (at_eof()) return false;
      next_line();
    }
    return true;
  }
  // Drops the rest of this line and its '\n'.
  void next_line() {
    while (pos_ < s_.size() && s_[pos_] != '\n') {
      if (at_continuation()) {
        pos_ = s_.find('\n', pos_) + 1;
        new_line();
      } else {
        ++pos_;
      }
    }
    if (pos_ < s_.size()) {
      ++pos_;
      new_line();
    }
  }
  // Where the cursor is, as a token (for "expected ..., found the end of the line").
  Token here() {
    skip_blanks();
    return Token{{}, line_, column()};
  }
  size_t offset() const { return pos_; }

  [[noreturn]] void fail(const Token& at, const std::string& message) const {
    throw Error(FileLoc{file_, at.line, at.column}, message);
  }

  // A finite number. `what` names it in messages ("x coordinate").
  double number(const Token& t, std::string_view what, bool finite = true) const {
    if (t.text.empty()) fail(t, fmt::format("expected a number ({}), found the end of the line", what));
    double v = 0;
    switch (parse_double(t.text, v)) {
      case Parsed::kBad:
        fail(t, fmt::format("expected a number ({}), found {}", what, quote(t.text)));
      case Parsed::kOutOfRange:
        fail(t, fmt::format("number {} is out of range ({})", quote(t.text), what));
      case Parsed::kOk:
        break;
    }
    if (finite && !std::isfinite(v))
      fail(t, fmt::format("{} is not a finite number: {}", what, quote(t.text)));
    return v;
  }
  int64_t integer(const Token& t, std::string_view what) const {
    if (t.text.empty()) fail(t, fmt::format("expected an integer ({}), found the end of the line", what));
    int64_t v = 0;
    switch (parse_int(t.text, v)) {
      case Parsed::kBad:
        fail(t, fmt::format("expected an integer ({}), found {}", what, quote(t.text)));
      case Parsed::kOutOfRange:
        fail(t, fmt::format("integer {} is out of range ({})", quote(t.text), what));
      case Parsed::kOk:
        break;
    }
    return v;
  }
  // A count from a header: a non-negative integer.
  uint64_t count(const Token& t, std::string_view what) const {
    const int64_t v = integer(t, what);
    if (v < 0) fail(t, fmt::format("{} must not be negative, found {}", what, v));
    return static_cast<uint64_t>(v);
  }
  // A 0-based vertex index below `vertices`.
  uint32_t index(const Token& t, uint64_t vertices) const {
    const int64_t v = integer(t, "a vertex index");
    if (v < 0 || static_cast<uint64_t>(v) >= vertices)
      fail(t, fmt::format("face index {} is out of range (the file has {} vertices)", v, vertices));
    return static_cast<uint32_t>(v);
  }

 private:
  bool at_continuation() const {
    if (!continuation_ || pos_ >= s_.size() || s_[pos_] != '\\') return false;
    size_t p = pos_ + 1;
    if (p < s_.size() && s_[p] == '\r') ++p;
    return p < s_.size() && s_[p] == '\n';
  }
  void new_line() {
    ++line_;
    line_start_ = pos_;
  }
  int column() const {
    return static_cast<int>(std::min<size_t>(pos_ - line_start_ + 1, std::numeric_limits<int>::max()));
  }

  std::string_view s_;
  const std::string& file_;
  char comment_;
  bool continuation_;
  size_t pos_;  // after a byte-order mark
  int line_ = 1;
  size_t line_start_;
};

}  // namespace raycast::text
