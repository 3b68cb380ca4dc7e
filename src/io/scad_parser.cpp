#include "io/scad_parser.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <iterator>
#include <limits>
#include <memory>
#include <system_error>
#include <utility>

#include "io/text_cursor.hpp"

namespace raycast::scad {

bool Value::is_number_vector(std::size_t n) const {
  if (kind != Kind::Vector || items.size() != n) return false;
  return std::all_of(items.begin(), items.end(), [](const Value& v) { return v.is_number(); });
}

std::string Value::describe() const {
  switch (kind) {
    case Kind::Undef:
      return "undef";
    case Kind::Bool:
      return "a boolean";
    case Kind::Number:
      return "a number";
    case Kind::String:
      return "a string";
    case Kind::Vector:
      if (items.empty()) return "an empty vector";
      return fmt::format("a vector of {}", items.size());
    case Kind::Range:
      return "a range";
  }
  return "a value";
}

const Argument* Node::find_arg(std::string_view arg_name) const {
  for (const Argument& a : args) {
    if (!a.name.empty() && a.name == arg_name) return &a;
  }
  return nullptr;
}

const Argument* Node::positional(std::size_t index) const {
  for (const Argument& a : args) {
    if (!a.name.empty()) continue;
    if (index == 0) return &a;
    --index;
  }
  return nullptr;
}

namespace {

constexpr std::string_view kNotCsgTree =
    "variables and expressions are not part of the CSG-tree language (convert the .scad with openscad "
    "first)";

bool is_digit(char c) { return c >= '0' && c <= '9'; }
bool is_ident_start(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_'; }
bool is_ident_char(char c) { return is_ident_start(c) || is_digit(c); }

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// Source text made safe to quote in a message: printable ASCII only, and short.
std::string quote_raw(std::string_view text) {
  constexpr std::size_t kMax = 40;
  std::string out;
  for (std::size_t i = 0; i < text.size() && i < kMax; ++i) {
    unsigned char c = static_cast<unsigned char>(text[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      out += fmt::format("\\x{:02x}", c);
    }
  }
  if (text.size() > kMax) out += "...";
  return out;
}

void append_utf8(std::string& out, std::uint32_t cp) {
  if (cp < 0x80) {
    out += static_cast<char>(cp);
  } else if (cp < 0x800) {
    out += static_cast<char>(0xc0 | (cp >> 6));
    out += static_cast<char>(0x80 | (cp & 0x3f));
  } else if (cp < 0x10000) {
    out += static_cast<char>(0xe0 | (cp >> 12));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3f));
    out += static_cast<char>(0x80 | (cp & 0x3f));
  } else {
    out += static_cast<char>(0xf0 | (cp >> 18));
    out += static_cast<char>(0x80 | ((cp >> 12) & 0x3f));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3f));
    out += static_cast<char>(0x80 | (cp & 0x3f));
  }
}

enum class Tok { End, Ident, Number, String, Punct, Bad };

struct Token {
  Tok kind = Tok::End;
  std::string_view text;  // raw source text
  char punct = 0;
  double number = 0;
  std::string str;  // String: decoded contents; Bad: the error message
  std::int64_t line = 1;
  std::int64_t column = 1;
  // Bad only: where the error points, when not at the token start.
  std::int64_t bad_line = 0;
  std::int64_t bad_column = 0;
};

bool is_keyword(const Token& t) {
  return t.kind == Tok::Ident && (t.text == "true" || t.text == "false" || t.text == "undef");
}

// Lexing errors become Bad tokens rather than exceptions, so that looking one
// token ahead never reports an error before the parser has judged the tokens
// in front of it.
class Lexer {
 public:
  // A UTF-8 byte-order mark is skipped; columns count from after it.
  explicit Lexer(std::string_view src) : src_(src), pos_(text::bom_length(src)), line_start_(pos_) {}

  // Lexes the next token into `t`, reusing its storage.
  void next(Token& t) {
    t.kind = Tok::End;
    t.text = {};
    t.punct = 0;
    t.number = 0;
    t.str.clear();
    t.bad_line = 0;
    t.bad_column = 0;
    if (!skip_space(t)) return;
    t.line = line_;
    t.column = column();
    const std::size_t start = pos_;
    if (pos_ >= src_.size()) return;
    const char c = src_[pos_];
    if (is_digit(c) || (c == '.' && pos_ + 1 < src_.size() && is_digit(src_[pos_ + 1]))) {
      lex_number(t);
    } else if (is_ident_start(c) || c == '$') {
      ++pos_;
      while (pos_ < src_.size() && is_ident_char(src_[pos_])) ++pos_;
      if (pos_ - start == 1 && c == '$') {
        bad(t, "unexpected character '$'");
        return;
      }
      t.kind = Tok::Ident;
    } else if (c == '"') {
      lex_string(t);
    } else if (std::string_view("(){}[],;=%#!*-+:<>?&|^/~.").find(c) != std::string_view::npos) {
      ++pos_;
      t.kind = Tok::Punct;
      t.punct = c;
    } else {
      unsigned char u = static_cast<unsigned char>(c);
      if (u >= 0x21 && u < 0x7f) {
        bad(t, fmt::format("unexpected character '{}'", c));
      } else {
        bad(t, fmt::format("unexpected byte 0x{:02x}", u));
      }
      return;
    }
    if (t.kind != Tok::Bad) t.text = src_.substr(start, pos_ - start);
  }

 private:
  std::int64_t column() const { return static_cast<std::int64_t>(pos_ - line_start_) + 1; }

  void bad(Token& t, std::string message) {
    t.kind = Tok::Bad;
    t.str = std::move(message);
    pos_ = src_.size();  // nothing after an error is lexed
  }

  void newline_at(std::size_t i) {
    ++line_;
    line_start_ = i + 1;
  }

  // Skips whitespace and comments; false (with `t` Bad) on an unterminated
  // block comment.
  bool skip_space(Token& t) {
    while (pos_ < src_.size()) {
      const char c = src_[pos_];
      if (c == '\n') {
        newline_at(pos_);
        ++pos_;
      } else if (c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v') {
        ++pos_;
      } else if (c == '/' && pos_ + 1 < src_.size() && src_[pos_ + 1] == '/') {
        std::size_t end = src_.find('\n', pos_);
        pos_ = end == std::string_view::npos ? src_.size() : end;
      } else if (c == '/' && pos_ + 1 < src_.size() && src_[pos_ + 1] == '*') {
        t.line = line_;
        t.column = column();
        std::size_t end = src_.find("*/", pos_ + 2);
        if (end == std::string_view::npos) {
          bad(t, "unterminated block comment");
          return false;
        }
        for (std::size_t i = pos_ + 2; i < end; ++i) {
          if (src_[i] == '\n') newline_at(i);
        }
        pos_ = end + 2;
      } else {
        break;
      }
    }
    return true;
  }

  void lex_number(Token& t) {
    const std::size_t start = pos_;
    auto digits = [&] {
      while (pos_ < src_.size() && is_digit(src_[pos_])) ++pos_;
    };
    digits();
    const std::size_t int_end = pos_;
    if (pos_ < src_.size() && src_[pos_] == '.') {
      ++pos_;
      digits();
    }
    const std::size_t mantissa_end = pos_;
    bool malformed = false;
    if (pos_ < src_.size() && (src_[pos_] == 'e' || src_[pos_] == 'E')) {
      ++pos_;
      if (pos_ < src_.size() && (src_[pos_] == '+' || src_[pos_] == '-')) ++pos_;
      if (pos_ < src_.size() && is_digit(src_[pos_])) {
        digits();
      } else {
        malformed = true;
      }
    }
    // `1x`, `0x10`, `1.2.3` and `1e` are typos, not a number followed by more.
    if (malformed || (pos_ < src_.size() && (is_ident_char(src_[pos_]) || src_[pos_] == '.'))) {
      while (pos_ < src_.size() && (is_ident_char(src_[pos_]) || src_[pos_] == '.')) ++pos_;
      std::string text = quote_raw(src_.substr(start, pos_ - start));
      bad(t, fmt::format("malformed number '{}'", text));
      return;
    }
    const char* first = src_.data() + start;
    const char* last = src_.data() + pos_;
    double value = 0;
    auto [ptr, ec] = std::from_chars(first, last, value);
    if (ec == std::errc::result_out_of_range) {
      // Either overflow or underflow: tell them apart by the decimal exponent
      // of the leading significant digit.
      std::int64_t magnitude = 0;
      std::size_t i = start;
      while (i < int_end && src_[i] == '0') ++i;
      if (i < int_end) {
        magnitude = static_cast<std::int64_t>(int_end - i) - 1;
      } else {
        std::size_t j = std::min(int_end + 1, mantissa_end);
        while (j < mantissa_end && src_[j] == '0') ++j;
        magnitude = -static_cast<std::int64_t>(j - int_end);
      }
      if (mantissa_end < pos_) {
        std::size_t k = mantissa_end + 1;
        bool negative = false;
        if (src_[k] == '+' || src_[k] == '-') negative = src_[k++] == '-';
        std::int64_t exponent = 0;
        for (; k < pos_; ++k)
          exponent = std::min<std::int64_t>(exponent * 10 + (src_[k] - '0'), 1'000'000'000);
        magnitude += negative ? -exponent : exponent;
      }
      if (magnitude >= 0) {
        bad(t, "number out of range");
        return;
      }
      value = 0;  // underflow: as close to zero as a double gets
    } else if (ec != std::errc() || ptr != last || !std::isfinite(value)) {
      bad(t, fmt::format("malformed number '{}'", quote_raw(src_.substr(start, pos_ - start))));
      return;
    }
    t.kind = Tok::Number;
    t.number = value;
  }

  // Sets `t` Bad pointing at the escape at `at` (line/column computed there).
  void bad_escape(Token& t, std::size_t at, std::int64_t at_line, std::string message) {
    t.bad_line = at_line;
    t.bad_column = static_cast<std::int64_t>(at - line_start_) + 1;
    bad(t, std::move(message));
  }

  void lex_string(Token& t) {
    ++pos_;  // opening quote
    std::string out;
    std::size_t run = pos_;  // start of the pending run of plain bytes
    while (true) {
      if (pos_ >= src_.size()) {
        bad(t, "unterminated string");
        return;
      }
      const char c = src_[pos_];
      if (c == '"') {
        out.append(src_.data() + run, pos_ - run);
        ++pos_;
        break;
      }
      if (c == '\n') {
        newline_at(pos_);
        ++pos_;
        continue;
      }
      if (c != '\\') {
        ++pos_;
        continue;
      }
      out.append(src_.data() + run, pos_ - run);
      const std::size_t esc = pos_;
      if (pos_ + 1 >= src_.size()) {
        bad(t, "unterminated string");
        return;
      }
      const char e = src_[pos_ + 1];
      pos_ += 2;
      switch (e) {
        case '"':
          out += '"';
          break;
        case '\\':
          out += '\\';
          break;
        case 'n':
          out += '\n';
          break;
        case 't':
          out += '\t';
          break;
        case 'r':
          out += '\r';
          break;
        case 'x':
        case 'u':
        case 'U': {
          const int len = e == 'x' ? 2 : e == 'u' ? 4 : 6;
          std::uint32_t cp = 0;
          for (int k = 0; k < len; ++k) {
            const int h = pos_ < src_.size() ? hex_value(src_[pos_]) : -1;
            if (h < 0) {
              bad_escape(t, esc, line_,
                         fmt::format("invalid escape '\\{}' in string: expected {} hex digits", e, len));
              return;
            }
            cp = cp * 16 + static_cast<std::uint32_t>(h);
            ++pos_;
          }
          if (e == 'x' && (cp == 0 || cp > 0x7f)) {
            bad_escape(t, esc, line_, "invalid escape in string: '\\x' must be in 01..7f");
            return;
          }
          if (cp == 0 || cp > 0x10ffff || (cp >= 0xd800 && cp <= 0xdfff)) {
            bad_escape(t, esc, line_,
                       fmt::format("invalid escape in string: U+{:04X} is not a character", cp));
            return;
          }
          append_utf8(out, cp);
          break;
        }
        default: {
          std::string shown = quote_raw(std::string_view(&e, 1));
          bad_escape(t, esc, line_, fmt::format("unknown escape sequence '\\{}' in string", shown));
          return;
        }
      }
      run = pos_;
    }
    t.kind = Tok::String;
    t.str = std::move(out);
  }

  std::string_view src_;
  std::size_t pos_;
  std::size_t line_start_;
  std::int64_t line_ = 1;
};

class Parser {
 public:
  Parser(std::string_view text, const std::string& file)
      : lexer_(text), file_(file), scratch_(kMaxValueDepth) {
    ast_.file = std::make_shared<const std::string>(file);
  }

  Ast run() {
    while (true) {
      const Token& t = cur();
      if (t.kind == Tok::End) {
        if (!stack_.empty()) {
          // Single-child frames are never on top at a statement boundary, so
          // the top is an open '{'.
          const Frame& f = stack_.back();
          fail(t, fmt::format("unexpected end of file: '{{' opened at {}:{} is not closed", clamp(f.line),
                              clamp(f.column)));
        }
        break;
      }
      if (is_punct(t, ';')) {
        take();
        continue;
      }
      if (is_punct(t, '}')) {
        if (stack_.empty()) fail(t, "unexpected '}'");
        take();
        stack_.pop_back();
        complete();
        continue;
      }
      statement();
    }
    return std::move(ast_);
  }

 private:
  struct Frame {
    int node;
    bool braced;  // `{ ... }` block; otherwise waiting for one brace-less child
    std::int64_t line;
    std::int64_t column;
  };

  static bool is_punct(const Token& t, char c) { return t.kind == Tok::Punct && t.punct == c; }
  static bool is_modifier(const Token& t) {
    return t.kind == Tok::Punct && (t.punct == '%' || t.punct == '#' || t.punct == '!' || t.punct == '*');
  }
  static int clamp(std::int64_t v) { return static_cast<int>(std::min<std::int64_t>(v, INT_MAX)); }

  SourceLoc loc(const Token& t) const { return SourceLoc{ast_.file.get(), clamp(t.line), clamp(t.column)}; }

  [[noreturn]] void fail(const Token& t, const std::string& message) const { throw Error(loc(t), message); }

  // Tokens live in a two-slot ring so advancing never moves them.
  Token& slot(int k) { return buf_[(head_ + k) & 1]; }

  void fill(int k) {
    while (buffered_ <= k) lexer_.next(slot(buffered_++));
  }

  // The current token; a lexing error surfaces here, once the parser reaches it.
  const Token& cur() {
    fill(0);
    const Token& t = slot(0);
    if (t.kind == Tok::Bad) {
      if (t.bad_line > 0) throw Error(FileLoc{file_, clamp(t.bad_line), clamp(t.bad_column)}, t.str);
      fail(t, t.str);
    }
    return t;
  }

  // The token after the current one (may be Bad; never throws).
  const Token& peek2() {
    fill(1);
    return slot(1);
  }

  // Advances past the current token (which the caller has looked at).
  void take() {
    fill(0);
    head_ ^= 1;
    --buffered_;
  }

  static std::string describe(const Token& t) {
    switch (t.kind) {
      case Tok::End:
        return "end of file";
      case Tok::Ident:
        if (is_keyword(t)) return fmt::format("'{}'", t.text);
        return fmt::format("identifier '{}'", quote_raw(t.text));
      case Tok::Number:
        return fmt::format("number '{}'", quote_raw(t.text));
      case Tok::String:
        return fmt::format("string {}", quote_raw(t.text));
      case Tok::Punct:
        return fmt::format("'{}'", t.punct);
      case Tok::Bad:
        break;
    }
    return "invalid input";
  }

  static bool is_operator(const Token& t) {
    return t.kind == Tok::Punct && std::string_view("=+-*/%<>!?:&|^").find(t.punct) != std::string_view::npos;
  }

  // One `modifier* IDENT ( args )` and what follows it.
  void statement() {
    std::string modifiers;
    while (is_modifier(cur())) {
      modifiers += cur().punct;
      take();
    }
    const Token& t = cur();
    if (t.kind != Tok::Ident || is_keyword(t)) {
      if (!modifiers.empty()) {
        fail(t, fmt::format("expected a module name after '{}', found {}", modifiers.back(), describe(t)));
      }
      if (t.kind == Tok::Number || t.kind == Tok::String || is_keyword(t) || is_punct(t, '(') ||
          is_punct(t, '[') || is_punct(t, '-') || is_punct(t, '+')) {
        fail(t, fmt::format("expected a statement, found {}: {}", describe(t), kNotCsgTree));
      }
      fail(t, fmt::format("expected a statement, found {}", describe(t)));
    }
    const Token& after = peek2();
    if (!is_punct(after, '(')) {
      if (t.text == "module" || t.text == "function" || t.text == "include" || t.text == "use") {
        fail(t,
             fmt::format("'{}' is not part of the CSG-tree language (convert the .scad with openscad first)",
                         t.text));
      }
      // `x = 3;` or `x + 1;`: a .scad file rather than its CSG tree.
      if (modifiers.empty() && is_operator(after)) fail(t, std::string(kNotCsgTree));
      const std::string_view name = t.text;  // points into the source, not the token
      take();
      const Token& bad = cur();  // surfaces a lexing error in the next token
      fail(bad, fmt::format("expected '(' after '{}', found {}", quote_raw(name), describe(bad)));
    }

    if (ast_.nodes.size() >= static_cast<std::size_t>(INT_MAX)) fail(t, "too many nodes");
    const int index = static_cast<int>(ast_.nodes.size());
    const int parent = stack_.empty() ? -1 : stack_.back().node;
    {
      Node node;
      node.name = std::string(t.text);
      node.modifiers = std::move(modifiers);
      node.loc = loc(t);
      node.parent = parent;
      ast_.nodes.push_back(std::move(node));
    }
    if (parent < 0) {
      ast_.roots.push_back(index);
    } else {
      ast_.nodes[parent].children.push_back(index);
    }
    take();  // name
    take();  // '('
    ast_.nodes[index].args = arguments();

    const Token& next = cur();
    if (is_punct(next, ';')) {
      take();
      complete();
    } else if (is_punct(next, '{')) {
      stack_.push_back(Frame{index, true, next.line, next.column});
      take();
    } else if (next.kind == Tok::Ident || is_modifier(next)) {
      stack_.push_back(Frame{index, false, next.line, next.column});
    } else {
      fail(next, fmt::format("expected ';', '{{' or a child statement after ')', found {}", describe(next)));
    }
  }

  // The statement on top of the stack finished: so did every brace-less parent
  // that was waiting for it as its single child.
  void complete() {
    while (!stack_.empty() && !stack_.back().braced) stack_.pop_back();
  }

  // After '(' up to and including ')'.
  std::vector<Argument> arguments() {
    std::vector<Argument> args;
    if (is_punct(cur(), ')')) {
      take();
      return args;
    }
    arg_scratch_.clear();  // exact-size result, as for vectors
    while (true) {
      Argument arg;
      const Token& t = cur();
      arg.loc = loc(t);
      if (t.kind == Tok::Ident && !is_keyword(t) && is_punct(peek2(), '=')) {
        arg.name = std::string(t.text);
        take();
        take();
      }
      arg.value = value(0);
      arg_scratch_.push_back(std::move(arg));
      const Token& sep = cur();
      if (is_punct(sep, ')')) break;
      if (!is_punct(sep, ','))
        fail(sep, fmt::format("expected ')' or ',' after argument, found {}", describe(sep)));
      take();
      if (is_punct(cur(), ')')) break;  // trailing comma
    }
    take();  // ')'
    args.reserve(arg_scratch_.size());
    std::move(arg_scratch_.begin(), arg_scratch_.end(), std::back_inserter(args));
    arg_scratch_.clear();
    return args;
  }

  // `inf` and `nan`, as OpenSCAD's CSG output writes an infinite or
  // undefined number; the scene builder decides what they mean.
  static bool is_non_finite(const Token& t) {
    return t.kind == Tok::Ident && (t.text == "inf" || t.text == "nan");
  }
  static double non_finite(const Token& t) {
    return t.text == "inf" ? std::numeric_limits<double>::infinity() : std::numeric_limits<double>::quiet_NaN();
  }

  Value value(int depth) {
    const Token& t = cur();
    Value v;
    v.loc = loc(t);
    switch (t.kind) {
      case Tok::Number:
        v.kind = Value::Kind::Number;
        v.number = t.number;
        take();
        return v;
      case Tok::String:
        v.kind = Value::Kind::String;
        v.string = std::move(slot(0).str);
        take();
        return v;
      case Tok::Ident:
        if (t.text == "true" || t.text == "false") {
          v.kind = Value::Kind::Bool;
          v.boolean = t.text == "true";
          take();
          return v;
        }
        if (t.text == "undef") {
          take();
          return v;
        }
        if (is_non_finite(t)) {  // OpenSCAD writes them (a scale of 1/0, a rotation by 0/0)
          v.kind = Value::Kind::Number;
          v.number = non_finite(t);
          take();
          return v;
        }
        break;
      case Tok::Punct:
        if (t.punct == '-' || t.punct == '+') {
          const char sign = t.punct;
          take();
          const Token& n = cur();
          if (n.kind != Tok::Number && !is_non_finite(n))
            fail(n, fmt::format("expected a number after '{}', found {}", sign, describe(n)));
          v.kind = Value::Kind::Number;
          const double magnitude = n.kind == Tok::Number ? n.number : non_finite(n);
          v.number = sign == '-' ? -magnitude : magnitude;
          take();
          return v;
        }
        if (t.punct == '[') return vector(depth, std::move(v));
        break;
      default:
        break;
    }
    fail(t, fmt::format("expected a value, found {}", describe(t)));
  }

  // `[` ... `]`: a vector or a range. `v` carries the location of '['.
  Value vector(int depth, Value v) {
    if (depth >= kMaxValueDepth) {
      fail(cur(), fmt::format("vectors nested deeper than {} levels", kMaxValueDepth));
    }
    take();  // '['
    v.kind = Value::Kind::Vector;
    if (is_punct(cur(), ']')) {
      take();
      return v;
    }
    // Items gather in a per-depth scratch buffer and are then moved into an
    // exactly sized vector: one allocation per vector and no slack, which
    // matters for meshes with millions of points.
    std::vector<Value>& items = scratch_[depth];
    items.clear();
    items.push_back(value(depth + 1));
    if (is_punct(cur(), ':')) {
      v.items.push_back(std::move(items[0]));
      return range(depth, std::move(v));
    }
    while (true) {
      const Token& sep = cur();
      if (is_punct(sep, ']')) break;
      if (!is_punct(sep, ','))
        fail(sep, fmt::format("expected ']' or ',' in vector, found {}", describe(sep)));
      take();
      if (is_punct(cur(), ']')) break;  // trailing comma
      items.push_back(value(depth + 1));
    }
    take();  // ']'
    v.items.reserve(items.size());
    std::move(items.begin(), items.end(), std::back_inserter(v.items));
    items.clear();
    return v;
  }

  // `[start : end]` or `[start : step : end]`; `v.items` holds start, the
  // current token is the first ':'.
  Value range(int depth, Value v) {
    v.kind = Value::Kind::Range;
    auto check = [](const Value& part) {
      if (!part.is_number()) {
        throw Error(part.loc, fmt::format("expected a number in range, found {}", part.describe()));
      }
    };
    check(v.items[0]);
    Value one;
    one.kind = Value::Kind::Number;
    one.number = 1;
    one.loc = loc(cur());
    take();  // ':'
    v.items.push_back(value(depth + 1));
    check(v.items[1]);
    if (is_punct(cur(), ':')) {
      take();
      v.items.push_back(value(depth + 1));
      check(v.items[2]);
    } else {
      v.items.insert(v.items.begin() + 1, std::move(one));  // default step
    }
    const Token& close = cur();
    if (!is_punct(close, ']'))
      fail(close, fmt::format("expected ']' or ':' in range, found {}", describe(close)));
    take();
    return v;
  }

  Lexer lexer_;
  const std::string& file_;
  Token buf_[2];
  int head_ = 0;
  int buffered_ = 0;
  std::vector<Frame> stack_;
  std::vector<std::vector<Value>> scratch_;  // per vector depth; never resized
  std::vector<Argument> arg_scratch_;
  Ast ast_;
};

}  // namespace

Ast parse(std::string_view text, const std::string& file_name) { return Parser(text, file_name).run(); }

Ast parse_file(const std::string& path) {
  auto fail = [&](int err) {
    throw Error(FileLoc{path},
                "cannot open file: " + std::error_code(err, std::generic_category()).message());
  };
  struct Closer {
    void operator()(std::FILE* f) const { std::fclose(f); }
  };
  std::unique_ptr<std::FILE, Closer> file(std::fopen(path.c_str(), "rb"));
  if (!file) fail(errno);
  std::string text;
  char chunk[1 << 16];
  while (true) {
    const std::size_t n = std::fread(chunk, 1, sizeof chunk, file.get());
    text.append(chunk, n);
    if (n < sizeof chunk) break;
  }
  if (std::ferror(file.get())) fail(errno != 0 ? errno : EIO);
  return parse(text, path);
}

}  // namespace raycast::scad
