// A node's arguments bound to its parameter names, and a primitive kind's
// view of them (geometry/primitive_kind.hpp). Internal to scene/.
#pragma once

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>
#include <memory>
#include <numbers>
#include <optional>
#include <set>
#include <span>
#include <stdexcept>
#include <string_view>
#include <unordered_map>

#include "csg/tight_bounds.hpp"
#include "geometry/openscad_facets.hpp"
#include "geometry/polygon.hpp"
#include "geometry/primitives/revolve_profile.hpp"
#include "io/mesh_io.hpp"
#include "io/scad_parser.hpp"
#include "io/scad_writer.hpp"
#include "scene/extrusion.hpp"
#include "scene/scene_impl.hpp"

namespace raycast::scene_building {

using scad::Value;

inline std::string describe(const Value& v) {
  switch (v.kind) {
    case Value::Kind::Undef:
      return "undef";
    case Value::Kind::Bool:
      return "a boolean";
    case Value::Kind::Number:
      return "a number";
    case Value::Kind::String:
      return "a string";
    case Value::Kind::Vector:
      return v.items.empty() ? std::string("an empty vector") : fmt::format("a vector of {}", v.items.size());
    case Value::Kind::Range:
      return "a range";
  }
  return "a value";
}

// A node's arguments bound to its parameter names: positional arguments in
// the order of `params`, named ones by name. Special variables ($fn, ...)
// are accepted on every node.
class Args {
 public:
  Args(const scad::Node& node, std::initializer_list<std::string_view> params)
      : Args(node, std::span<const std::string_view>(params.begin(), params.size())) {}
  Args(const scad::Node& node, std::span<const std::string_view> names) : node_(node) {
    if (names.size() > kMaxParams) throw std::logic_error("Args: more parameters than kMaxParams");
    size_t next = 0;
    for (const scad::Argument& arg : node.args) {
      std::string_view name = arg.name;
      if (name.empty()) {
        if (next >= names.size())
          throw Error(arg.loc, names.empty()
                                   ? fmt::format("{}() takes no positional arguments", node.name)
                                   : fmt::format("{}() takes at most {} positional argument{}", node.name,
                                                 names.size(), names.size() == 1 ? "" : "s"));
        name = names[next++];
      } else if (name[0] == '$') {
        if (arg.value.kind != Value::Kind::Number && arg.value.kind != Value::Kind::Undef)
          throw Error(arg.value.loc, fmt::format("{} must be a number, found {}", name, describe(arg.value)));
        if (arg.value.kind == Value::Kind::Number) facets_[std::string(name)] = arg.value.number;
        continue;
      } else if (std::find(names.begin(), names.end(), name) == names.end()) {
        std::string known;
        for (auto n : names) known += (known.empty() ? "" : ", ") + std::string(n);
        throw Error(arg.loc, fmt::format("unknown argument '{}' for {}() (it takes: {})", name, node.name,
                                         known.empty() ? "no arguments" : known));
      }
      for (const auto& [bound, v] : bound())
        if (bound == name) throw Error(arg.loc, fmt::format("argument '{}' given twice", name));
      bound_[bound_count_++] = {name, &arg.value};  // at most one per parameter: within kMaxParams
    }
  }

  const Value* get(std::string_view name) const {
    for (const auto& [bound, v] : bound())
      if (bound == name && v->kind != Value::Kind::Undef) return v;
    return nullptr;
  }
  bool has(std::string_view name) const { return get(name) != nullptr; }
  const std::map<std::string, double>& facets() const { return facets_; }

  [[noreturn]] void fail(const Value& v, std::string_view name, std::string_view expected) const {
    throw Error(v.loc,
                fmt::format("{}(): '{}' must be {}, found {}", node_.name, name, expected, describe(v)));
  }

  double number(std::string_view name, double fallback) const {
    const Value* v = get(name);
    if (!v) return fallback;
    if (v->kind != Value::Kind::Number) fail(*v, name, "a number");
    return v->number;
  }
  bool boolean(std::string_view name, bool fallback) const {
    const Value* v = get(name);
    if (!v) return fallback;
    if (v->kind == Value::Kind::Bool) return v->boolean;
    // OpenSCAD takes numbers as truth values too (center = 1).
    if (v->kind == Value::Kind::Number) return v->number != 0;
    fail(*v, name, "true or false");
  }
  std::string string(std::string_view name, std::string fallback) const {
    const Value* v = get(name);
    if (!v) return fallback;
    if (v->kind != Value::Kind::String) fail(*v, name, "a string");
    return v->string;
  }
  /// A vector of 2 or 3 numbers (z = `z_default` when only 2 are given).
  static Vec3 vec3_of(const Args& self, const Value& v, std::string_view name, bool allow2 = true,
                      double z_default = 0) {
    const char* expected = allow2 ? "a vector of 2 or 3 numbers" : "a vector of 3 numbers";
    if (v.kind != Value::Kind::Vector || v.items.size() < (allow2 ? 2u : 3u) || v.items.size() > 3)
      self.fail(v, name, expected);
    Vec3 out{0, 0, z_default};
    for (size_t i = 0; i < v.items.size(); ++i) {
      if (v.items[i].kind != Value::Kind::Number)
        throw Error(v.items[i].loc, fmt::format("{}(): '{}' must be {}, found {} at position {}",
                                                self.node().name, name, expected, describe(v.items[i]), i));
      out[static_cast<int>(i)] = v.items[i].number;
    }
    return out;
  }
  std::optional<Vec3> vec3(std::string_view name, bool allow2 = true, double z_default = 0) const {
    const Value* v = get(name);
    if (!v) return std::nullopt;
    return vec3_of(*this, *v, name, allow2, z_default);
  }
  const scad::Node& node() const { return node_; }

 private:
  // Bound in place, not in a vector: an Args is made for nearly every node
  // (its two allocations were 3.5 % of loading SPD balls-4's 14,763 nodes).
  static constexpr size_t kMaxParams = 16;  // material() has the most, 15
  std::span<const std::pair<std::string_view, const Value*>> bound() const {
    return {bound_.data(), bound_count_};
  }

  const scad::Node& node_;
  std::array<std::pair<std::string_view, const Value*>, kMaxParams> bound_{};
  size_t bound_count_ = 0;
  std::map<std::string, double> facets_;
};

// A primitive kind's view of a node's arguments (geometry/primitive_kind.hpp).
class KindArgs final : public PrimitiveArgs {
 public:
  using Faceting = std::function<std::optional<int>(double)>;
  KindArgs(const Args& args, Faceting faceting) : args_(args), faceting_(std::move(faceting)) {}

  std::string_view node_name() const override { return args_.node().name; }
  bool has(std::string_view name) const override { return args_.has(name); }
  double number(std::string_view name, double fallback) const override {
    return args_.number(name, fallback);
  }
  bool boolean(std::string_view name, bool fallback) const override { return args_.boolean(name, fallback); }
  std::optional<Vec3> vec3(std::string_view name, bool allow2) const override {
    return args_.vec3(name, allow2);
  }
  std::optional<Vec3> size3(std::string_view name) const override {
    const Value* v = args_.get(name);
    if (!v) return std::nullopt;
    if (v->kind == Value::Kind::Number) return Vec3{v->number, v->number, v->number};
    return Args::vec3_of(args_, *v, name, false);
  }
  std::optional<std::vector<double>> numbers(std::string_view name, size_t count) const override {
    const Value* v = args_.get(name);
    if (!v) return std::nullopt;
    const std::string expected = fmt::format("a vector of {} numbers", count);
    if (v->kind != Value::Kind::Vector || v->items.size() != count) args_.fail(*v, name, expected);
    std::vector<double> out;
    for (const Value& item : v->items) {
      if (item.kind != Value::Kind::Number) args_.fail(*v, name, expected);
      out.push_back(item.number);
    }
    return out;
  }
  std::optional<std::pair<Vec3, Vec3>> corners(std::string_view name) const override {
    const Value* v = args_.get(name);
    if (!v) return std::nullopt;
    if (v->kind != Value::Kind::Vector || v->items.size() != 2) args_.fail(*v, name, "two corner points");
    return std::pair{Args::vec3_of(args_, v->items[0], name, false),
                     Args::vec3_of(args_, v->items[1], name, false)};
  }
  std::optional<std::string> string(std::string_view name) const override {
    if (!args_.has(name)) return std::nullopt;
    return args_.string(name, "");
  }
  [[noreturn]] void fail_in_string(std::string_view name, size_t offset,
                                   std::string_view message) const override {
    const Value* v = args_.get(name);
    if (!v) fail(name, message);
    // The string's opening quote, then its characters one a column (a
    // newline in it starts the next line). Exact for strings without
    // escape sequences, which the expression language has no use for.
    scad::SourceLoc loc = v->loc;
    ++loc.column;
    for (size_t i = 0; i < offset && i < v->string.size(); ++i) {
      if (v->string[i] == '\n') {
        ++loc.line;
        loc.column = 1;
      } else {
        ++loc.column;
      }
    }
    throw Error(loc, fmt::format("{}(): '{}': {}", args_.node().name, name, message));
  }
  [[noreturn]] void fail(std::string_view name, std::string_view message) const override {
    const Value* v = args_.get(name);
    throw Error(v ? v->loc : args_.node().loc, fmt::format("{}(): {}", args_.node().name, message));
  }
  std::optional<int> facet_fragments(double r) const override { return faceting_(r); }

 private:
  const Args& args_;
  Faceting faceting_;
};

}  // namespace raycast::scene_building
