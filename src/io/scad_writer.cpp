#include "io/scad_writer.hpp"

#include <fmt/format.h>

#include <cmath>
#include <utility>
#include <vector>

namespace raycast::scad {

namespace {

void append_value(const Value& v, std::string& out) {
  switch (v.kind) {
    case Value::Kind::Undef:
      out += "undef";
      return;
    case Value::Kind::Bool:
      out += v.boolean ? "true" : "false";
      return;
    case Value::Kind::Number:
      // %.17g reads back to the same double; OpenSCAD's parser takes it.
      if (std::isinf(v.number))
        out += v.number > 0 ? "1e1000" : "-1e1000";
      else
        out += fmt::format("{:.17g}", v.number);
      return;
    case Value::Kind::String:
      out += '"';
      for (char c : v.string) {
        if (c == '"' || c == '\\') out += '\\';
        if (c == '\n') {
          out += "\\n";
          continue;
        }
        out += c;
      }
      out += '"';
      return;
    case Value::Kind::Vector:
      out += '[';
      for (size_t i = 0; i < v.items.size(); ++i) {
        if (i) out += ", ";
        append_value(v.items[i], out);  // depth bounded by kMaxValueDepth
      }
      out += ']';
      return;
    case Value::Kind::Range:
      out += '[';
      for (size_t i = 0; i < v.items.size(); ++i) {
        if (i) out += " : ";
        append_value(v.items[i], out);
      }
      out += ']';
      return;
  }
}

}  // namespace

std::string write_value(const Value& value) {
  std::string out;
  append_value(value, out);
  return out;
}

std::string write_subtree(const Ast& ast, int root,
                          const std::function<std::string(const std::string&)>& file_argument) {
  std::string out;
  // An explicit stack (the tree may be deep): open a node, then its
  // children, then close it.
  struct Item {
    int node;
    int depth;
    bool close;
  };
  std::vector<Item> stack{{root, 0, false}};
  while (!stack.empty()) {
    const Item it = stack.back();
    stack.pop_back();
    const Node& n = ast.nodes[static_cast<size_t>(it.node)];
    const std::string indent(static_cast<size_t>(std::min(it.depth, 64)), '\t');
    if (it.close) {
      out += indent + "}\n";
      continue;
    }
    out += indent + n.modifiers + n.name + "(";
    for (size_t i = 0; i < n.args.size(); ++i) {
      const Argument& a = n.args[i];
      if (i) out += ", ";
      if (!a.name.empty()) out += a.name + " = ";
      if (a.name == "file" && a.value.kind == Value::Kind::String) {
        Value v = a.value;
        v.string = file_argument(v.string);
        append_value(v, out);
      } else {
        append_value(a.value, out);
      }
    }
    if (n.children.empty()) {
      out += ");\n";
      continue;
    }
    out += ") {\n";
    stack.push_back({it.node, it.depth, true});
    for (size_t i = n.children.size(); i-- > 0;) stack.push_back({n.children[i], it.depth + 1, false});
  }
  return out;
}

}  // namespace raycast::scad
