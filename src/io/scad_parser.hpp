// raycast — lexer and parser for OpenSCAD's CSG-tree language (the output of
// `openscad -o model.csg`), producing a flat AST.
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "raycast/error.hpp"

namespace raycast::scad {

/// Deepest vector nesting accepted in a value (`[[[...]]]`); values are parsed
/// recursively, so this bounds the machine stack.
inline constexpr int kMaxValueDepth = 64;

/// A place in the parsed text. The file name is held once, by the Ast (a
/// FileLoc per value would copy it millions of times for a large mesh);
/// converts to the FileLoc that raycast::Error takes.
struct SourceLoc {
  const std::string* file = nullptr;
  int line = 0;
  int column = 0;
  operator FileLoc() const {
    return FileLoc{file ? *file : std::string(), line, column};
  }  // NOLINT: implicit on purpose
};

/// A literal argument value.
struct Value {
  enum class Kind { Undef, Bool, Number, String, Vector, Range };
  Kind kind = Kind::Undef;
  bool boolean = false;
  double number = 0;
  std::string string;
  std::vector<Value> items;  // Vector items; Range: {start, step, end}
  SourceLoc loc;             // of the value's first token (the sign for `-1`)

  bool is_undef() const { return kind == Kind::Undef; }
  bool is_bool() const { return kind == Kind::Bool; }
  bool is_number() const { return kind == Kind::Number; }
  bool is_string() const { return kind == Kind::String; }
  bool is_vector() const { return kind == Kind::Vector; }
  bool is_range() const { return kind == Kind::Range; }
  /// A vector of exactly `n` numbers.
  bool is_number_vector(std::size_t n) const;
  /// For error messages: "undef", "a boolean", "a number", "a string",
  /// "an empty vector", "a vector of 3", "a range".
  std::string describe() const;
};

struct Argument {
  std::string name;  // empty for positional
  Value value;
  SourceLoc loc;  // of the name, or of the value when positional
};

struct Node {
  std::string name;       // "cube", "multmatrix", ...
  std::string modifiers;  // e.g. "%" or "#!" as written
  std::vector<Argument> args;
  std::vector<int> children;  // indices into Ast::nodes, in order
  int parent = -1;
  SourceLoc loc;  // of the name

  /// First argument called `name`, or nullptr. Duplicates are kept in `args`
  /// as written; callers that care can scan for them.
  const Argument* find_arg(std::string_view arg_name) const;
  /// The `index`-th positional (unnamed) argument, or nullptr.
  const Argument* positional(std::size_t index) const;
};

/// Nodes are stored flat and refer to each other by index, so neither parsing
/// nor destruction recurses on nesting depth.
struct Ast {
  std::shared_ptr<const std::string> file;  // the name every SourceLoc points to
  std::vector<Node> nodes;
  std::vector<int> roots;  // top-level statements, in order
};

/// Parses a whole CSG-tree text. Throws raycast::Error with the location of
/// the offending token on any malformed input.
Ast parse(std::string_view text, const std::string& file_name);

/// Reads and parses `path`. An unreadable file throws
/// Error(FileLoc{path}, "cannot open file: <reason>").
Ast parse_file(const std::string& path);

}  // namespace raycast::scad
