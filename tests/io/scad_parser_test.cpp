#include "io/scad_parser.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "raycast/error.hpp"

namespace raycast::scad {
namespace {

constexpr const char* kExample = R"(group() {
  multmatrix([[1, 0, 0, 10], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]) {
    difference() {
      cube(size = [10, 10, 10], center = true);
      cylinder($fn = 0, $fa = 12, $fs = 2, h = 20, r1 = 3, r2 = 3, center = true);
    }
  }
  color([1, 0, 0, 1]) sphere(r = 2);
  %render(convexity = 2) { }
  polyhedron(points = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], faces = [[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]], convexity = 1);
  import(file = "part.stl", layer = "", origin = [0, 0], scale = 1, convexity = 1, $fn = 0, $fa = 12, $fs = 2, timestamp = 1700000000);
  material(name = "steel", color = "SteelBlue", density = 7.85) cube(1);
}
)";

Ast parse_text(const std::string& text) { return parse(text, "test.csg"); }

// The first argument of the only top-level node.
Value first_value(const std::string& text) {
  Ast ast = parse_text(text);
  EXPECT_EQ(ast.roots.size(), 1u);
  EXPECT_FALSE(ast.nodes.at(ast.roots.at(0)).args.empty());
  return ast.nodes.at(ast.roots.at(0)).args.at(0).value;
}

void expect_error(const std::string& text, int line, int column, const std::string& message) {
  SCOPED_TRACE(text);
  try {
    parse_text(text);
    ADD_FAILURE() << "no error; expected " << line << ":" << column << ": " << message;
  } catch (const Error& e) {
    EXPECT_EQ(e.loc().file, "test.csg");
    EXPECT_EQ(e.loc().line, line) << e.what();
    EXPECT_EQ(e.loc().column, column) << e.what();
    EXPECT_NE(e.message().find(message), std::string::npos) << e.what();
  }
}

// Structural invariants every successful parse must satisfy.
void check_ast(const Ast& ast) {
  const int n = static_cast<int>(ast.nodes.size());
  std::vector<int> seen(ast.nodes.size(), 0);
  for (int r : ast.roots) {
    ASSERT_GE(r, 0);
    ASSERT_LT(r, n);
    EXPECT_EQ(ast.nodes[r].parent, -1);
    ++seen[r];
  }
  for (int i = 0; i < n; ++i) {
    for (int c : ast.nodes[i].children) {
      ASSERT_GT(c, i);  // children come after their parent
      ASSERT_LT(c, n);
      EXPECT_EQ(ast.nodes[c].parent, i);
      ++seen[c];
    }
  }
  for (int s : seen) EXPECT_EQ(s, 1);
}

TEST(ScadParser, Example) {
  Ast ast = parse_text(kExample);
  check_ast(ast);
  ASSERT_EQ(ast.roots.size(), 1u);
  const Node& group = ast.nodes[ast.roots[0]];
  EXPECT_EQ(group.name, "group");
  EXPECT_TRUE(group.args.empty());
  EXPECT_EQ(group.loc.line, 1);
  EXPECT_EQ(group.loc.column, 1);
  ASSERT_EQ(group.children.size(), 6u);

  const Node& mm = ast.nodes[group.children[0]];
  EXPECT_EQ(mm.name, "multmatrix");
  ASSERT_EQ(mm.args.size(), 1u);
  EXPECT_TRUE(mm.args[0].name.empty());
  const Value& m = mm.args[0].value;
  ASSERT_TRUE(m.is_vector());
  ASSERT_EQ(m.items.size(), 4u);
  for (const Value& row : m.items) EXPECT_TRUE(row.is_number_vector(4));
  EXPECT_EQ(m.items[0].items[3].number, 10);
  ASSERT_EQ(mm.children.size(), 1u);
  const Node& diff = ast.nodes[mm.children[0]];
  EXPECT_EQ(diff.name, "difference");
  ASSERT_EQ(diff.children.size(), 2u);
  const Node& cube = ast.nodes[diff.children[0]];
  EXPECT_EQ(cube.name, "cube");
  EXPECT_EQ(cube.loc.line, 4);
  EXPECT_EQ(cube.loc.column, 7);
  ASSERT_NE(cube.find_arg("size"), nullptr);
  EXPECT_TRUE(cube.find_arg("size")->value.is_number_vector(3));
  EXPECT_EQ(cube.find_arg("size")->loc.column, 12);
  ASSERT_NE(cube.find_arg("center"), nullptr);
  EXPECT_TRUE(cube.find_arg("center")->value.is_bool());
  EXPECT_TRUE(cube.find_arg("center")->value.boolean);
  const Node& cyl = ast.nodes[diff.children[1]];
  EXPECT_EQ(cyl.name, "cylinder");
  ASSERT_EQ(cyl.args.size(), 7u);
  EXPECT_EQ(cyl.args[0].name, "$fn");
  EXPECT_EQ(cyl.find_arg("$fa")->value.number, 12);
  EXPECT_EQ(cyl.find_arg("h")->value.number, 20);

  const Node& color = ast.nodes[group.children[1]];
  EXPECT_EQ(color.name, "color");
  EXPECT_TRUE(color.positional(0)->value.is_number_vector(4));
  ASSERT_EQ(color.children.size(), 1u);
  EXPECT_EQ(ast.nodes[color.children[0]].name, "sphere");
  EXPECT_EQ(ast.nodes[color.children[0]].find_arg("r")->value.number, 2);

  const Node& render = ast.nodes[group.children[2]];
  EXPECT_EQ(render.name, "render");
  EXPECT_EQ(render.modifiers, "%");
  EXPECT_TRUE(render.children.empty());
  EXPECT_EQ(render.loc.column, 4);  // the name, not the modifier

  const Node& poly = ast.nodes[group.children[3]];
  EXPECT_EQ(poly.name, "polyhedron");
  EXPECT_EQ(poly.find_arg("points")->value.items.size(), 4u);
  EXPECT_EQ(poly.find_arg("faces")->value.items.size(), 4u);
  EXPECT_TRUE(poly.find_arg("faces")->value.items[3].is_number_vector(3));

  const Node& imp = ast.nodes[group.children[4]];
  EXPECT_EQ(imp.name, "import");
  EXPECT_EQ(imp.find_arg("file")->value.string, "part.stl");
  EXPECT_TRUE(imp.find_arg("layer")->value.is_string());
  EXPECT_EQ(imp.find_arg("layer")->value.string, "");
  EXPECT_EQ(imp.find_arg("timestamp")->value.number, 1700000000);

  const Node& mat = ast.nodes[group.children[5]];
  EXPECT_EQ(mat.name, "material");
  EXPECT_EQ(mat.find_arg("color")->value.string, "SteelBlue");
  EXPECT_DOUBLE_EQ(mat.find_arg("density")->value.number, 7.85);
  EXPECT_EQ(mat.find_arg("missing"), nullptr);
  EXPECT_EQ(mat.positional(0), nullptr);
  ASSERT_EQ(mat.children.size(), 1u);
  const Node& cube1 = ast.nodes[mat.children[0]];
  EXPECT_EQ(cube1.positional(0)->value.number, 1);
  EXPECT_EQ(cube1.positional(1), nullptr);
}

TEST(ScadParser, FloatSyntax) {
  Ast ast = parse_text(
      "f(1, -3, 1., .5, 1e-05, 2.5E+10, +4, - 2, 0, -0, 1e-400, 007, 1E5, 3.25e2, 1.7976931348623157e308);");
  const auto& a = ast.nodes[0].args;
  ASSERT_EQ(a.size(), 15u);
  for (const Argument& arg : a) EXPECT_TRUE(arg.value.is_number());
  EXPECT_EQ(a[0].value.number, 1);
  EXPECT_EQ(a[1].value.number, -3);
  EXPECT_EQ(a[1].value.loc.column, 6);  // at the sign
  EXPECT_EQ(a[2].value.number, 1);
  EXPECT_EQ(a[3].value.number, 0.5);
  EXPECT_EQ(a[4].value.number, 1e-05);
  EXPECT_EQ(a[5].value.number, 2.5e10);
  EXPECT_EQ(a[6].value.number, 4);
  EXPECT_EQ(a[7].value.number, -2);
  EXPECT_EQ(a[8].value.number, 0);
  EXPECT_EQ(a[9].value.number, 0);
  EXPECT_TRUE(std::signbit(a[9].value.number));
  EXPECT_EQ(a[10].value.number, 0);  // underflow is zero, not an error
  EXPECT_EQ(a[11].value.number, 7);
  EXPECT_EQ(a[12].value.number, 1e5);
  EXPECT_EQ(a[13].value.number, 325);
  EXPECT_EQ(a[14].value.number, 1.7976931348623157e308);
}

TEST(ScadParser, ValueForms) {
  Ast ast = parse_text(
      "f(true, false, undef, \"s\", [], [1, [2, [3]]], [1, 2, ], [0:10], [0 : 2 : 10], [-1:0.5:+1], [[]]);");
  const auto& a = ast.nodes[0].args;
  ASSERT_EQ(a.size(), 11u);
  EXPECT_TRUE(a[0].value.is_bool());
  EXPECT_TRUE(a[0].value.boolean);
  EXPECT_TRUE(a[1].value.is_bool());
  EXPECT_FALSE(a[1].value.boolean);
  EXPECT_TRUE(a[2].value.is_undef());
  EXPECT_EQ(a[3].value.string, "s");
  EXPECT_TRUE(a[4].value.is_vector());
  EXPECT_TRUE(a[4].value.items.empty());
  EXPECT_EQ(a[4].value.describe(), "an empty vector");
  ASSERT_EQ(a[5].value.items.size(), 2u);
  EXPECT_EQ(a[5].value.items[1].items[1].items[0].number, 3);
  EXPECT_EQ(a[5].value.describe(), "a vector of 2");
  EXPECT_TRUE(a[6].value.is_number_vector(2));

  const Value& r1 = a[7].value;
  ASSERT_TRUE(r1.is_range());
  ASSERT_EQ(r1.items.size(), 3u);
  EXPECT_EQ(r1.items[0].number, 0);
  EXPECT_EQ(r1.items[1].number, 1);  // default step
  EXPECT_EQ(r1.items[2].number, 10);
  const Value& r2 = a[8].value;
  ASSERT_TRUE(r2.is_range());
  EXPECT_EQ(r2.items[1].number, 2);
  EXPECT_EQ(r2.items[2].number, 10);
  const Value& r3 = a[9].value;
  EXPECT_EQ(r3.items[0].number, -1);
  EXPECT_EQ(r3.items[1].number, 0.5);
  EXPECT_EQ(r3.items[2].number, 1);
  EXPECT_EQ(r3.describe(), "a range");
  EXPECT_EQ(a[10].value.items.size(), 1u);
  EXPECT_TRUE(a[10].value.items[0].is_vector());

  EXPECT_EQ(a[0].value.describe(), "a boolean");
  EXPECT_EQ(a[2].value.describe(), "undef");
  EXPECT_EQ(a[3].value.describe(), "a string");
  EXPECT_EQ(a[7].value.items[0].describe(), "a number");
}

TEST(ScadParser, ArgumentListForms) {
  Ast ast = parse_text("a(); b(1,); c(x = 1, 2, y = [3],); d($fn=1,$fa=2);");
  ASSERT_EQ(ast.roots.size(), 4u);
  EXPECT_TRUE(ast.nodes[0].args.empty());
  EXPECT_EQ(ast.nodes[1].args.size(), 1u);
  const Node& c = ast.nodes[2];
  ASSERT_EQ(c.args.size(), 3u);
  EXPECT_EQ(c.args[0].name, "x");
  EXPECT_EQ(c.args[1].name, "");
  EXPECT_EQ(c.args[1].loc.column, 22);
  EXPECT_EQ(c.args[2].name, "y");
  EXPECT_EQ(c.positional(0)->value.number, 2);
  EXPECT_EQ(ast.nodes[3].find_arg("$fa")->value.number, 2);
}

TEST(ScadParser, Strings) {
  Value v = first_value(R"(f("a\"b\\c\nd\te\rf");)");
  EXPECT_EQ(v.string, "a\"b\\c\nd\te\rf");
  EXPECT_EQ(first_value(R"(f("\x41\u00e9\u20AC\U01F600");)").string, "A\xc3\xa9\xe2\x82\xac\xf0\x9f\x98\x80");
  EXPECT_EQ(first_value("f(\"h\xc3\xa9llo\");").string, "h\xc3\xa9llo");
  // Raw bytes, even invalid UTF-8 and NUL, pass through unchanged.
  EXPECT_EQ(first_value(std::string("f(\"\xff\0z\");", 9)).string, std::string("\xff\0z", 3));
  // A raw newline inside a string counts toward line numbers.
  Ast ast = parse_text("f(\"a\nb\"); g();");
  EXPECT_EQ(ast.nodes[0].args[0].value.string, "a\nb");
  EXPECT_EQ(ast.nodes[1].loc.line, 2);
  EXPECT_EQ(ast.nodes[1].loc.column, 6);
}

TEST(ScadParser, Modifiers) {
  Ast ast = parse_text("%cube(); #!sphere(); * % # ! cylinder(); !translate() #cube();");
  check_ast(ast);
  ASSERT_EQ(ast.roots.size(), 4u);
  EXPECT_EQ(ast.nodes[ast.roots[0]].modifiers, "%");
  EXPECT_EQ(ast.nodes[ast.roots[1]].modifiers, "#!");
  EXPECT_EQ(ast.nodes[ast.roots[2]].modifiers, "*%#!");
  EXPECT_EQ(ast.nodes[ast.roots[2]].name, "cylinder");
  const Node& t = ast.nodes[ast.roots[3]];
  EXPECT_EQ(t.modifiers, "!");
  ASSERT_EQ(t.children.size(), 1u);
  EXPECT_EQ(ast.nodes[t.children[0]].modifiers, "#");
  EXPECT_EQ(ast.nodes[0].modifiers, "%");
  EXPECT_TRUE(ast.nodes[ast.roots[0]].children.empty());
}

TEST(ScadParser, BracelessChildren) {
  Ast ast =
      parse_text("translate([1,0,0]) rotate([0,0,90]) cube(1); a() ; b() { c() d(); e(); } f() g() { h(); }");
  check_ast(ast);
  ASSERT_EQ(ast.roots.size(), 4u);
  const Node& tr = ast.nodes[ast.roots[0]];
  ASSERT_EQ(tr.children.size(), 1u);
  const Node& rot = ast.nodes[tr.children[0]];
  EXPECT_EQ(rot.name, "rotate");
  ASSERT_EQ(rot.children.size(), 1u);
  EXPECT_EQ(ast.nodes[rot.children[0]].name, "cube");
  EXPECT_TRUE(ast.nodes[ast.roots[1]].children.empty());
  const Node& b = ast.nodes[ast.roots[2]];
  ASSERT_EQ(b.children.size(), 2u);
  EXPECT_EQ(ast.nodes[b.children[0]].name, "c");
  EXPECT_EQ(ast.nodes[ast.nodes[b.children[0]].children.at(0)].name, "d");
  EXPECT_EQ(ast.nodes[b.children[1]].name, "e");
  const Node& f = ast.nodes[ast.roots[3]];
  ASSERT_EQ(f.children.size(), 1u);
  const Node& g = ast.nodes[f.children[0]];
  ASSERT_EQ(g.children.size(), 1u);
  EXPECT_EQ(ast.nodes[g.children[0]].name, "h");
}

TEST(ScadParser, EmptyStatementsAndEmptyFiles) {
  EXPECT_TRUE(parse_text("").nodes.empty());
  EXPECT_TRUE(parse_text("  \n\t\r\n").nodes.empty());
  EXPECT_TRUE(parse_text(";;;").nodes.empty());
  EXPECT_TRUE(parse_text("// only a comment").nodes.empty());
  Ast ast = parse_text("; group() { ; ; cube(); ; } ;");
  ASSERT_EQ(ast.nodes.size(), 2u);
  EXPECT_EQ(ast.nodes[0].children.size(), 1u);
}

TEST(ScadParser, Comments) {
  Ast ast = parse_text(
      "// header\n"
      "group() { /* block\n"
      " spanning lines */ cube(/*inline*/1); // trailing\n"
      "/**/sphere(2);/***/\n"
      "}// eof without newline");
  check_ast(ast);
  ASSERT_EQ(ast.nodes.size(), 3u);
  EXPECT_EQ(ast.nodes[1].name, "cube");
  EXPECT_EQ(ast.nodes[1].loc.line, 3);
  EXPECT_EQ(ast.nodes[1].loc.column, 20);
  EXPECT_EQ(ast.nodes[1].args[0].value.number, 1);
  EXPECT_EQ(ast.nodes[2].loc.line, 4);
  EXPECT_EQ(ast.nodes[2].loc.column, 5);
  // Comment markers inside strings are text.
  EXPECT_EQ(first_value("f(\"// not /* a comment\");").string, "// not /* a comment");
}

TEST(ScadParser, LineAndColumnCounting) {
  // Tabs are one byte; CRLF ends a line once.
  expect_error("\tcube(@);", 1, 7, "unexpected character '@'");
  expect_error("group() {\r\n  cube(@);\r\n}", 2, 8, "unexpected character '@'");
  expect_error("f(\"\xc3\xa9\xc3\xa9\", @);", 1, 11, "unexpected character '@'");
}

constexpr int kDeep = 100000;

TEST(ScadParser, DeepBraceNesting) {
  std::string text;
  for (int i = 0; i < kDeep; ++i) text += "union() {\n";
  text += "cube();\n";
  for (int i = 0; i < kDeep; ++i) text += "}\n";
  Ast ast = parse_text(text);
  ASSERT_EQ(ast.nodes.size(), static_cast<size_t>(kDeep + 1));
  ASSERT_EQ(ast.roots.size(), 1u);
  for (int i = 0; i < kDeep; ++i) {
    ASSERT_EQ(ast.nodes[i].children.size(), 1u);
    ASSERT_EQ(ast.nodes[i].children[0], i + 1);
    ASSERT_EQ(ast.nodes[i + 1].parent, i);
  }
  EXPECT_EQ(ast.nodes[kDeep].name, "cube");
  EXPECT_EQ(ast.nodes[kDeep].loc.line, kDeep + 1);
}

TEST(ScadParser, DeepBracelessNesting) {
  std::string text;
  for (int i = 0; i < kDeep; ++i) text += "translate([1, 0, 0]) ";
  text += "cube(1);";
  Ast ast = parse_text(text);
  ASSERT_EQ(ast.nodes.size(), static_cast<size_t>(kDeep + 1));
  ASSERT_EQ(ast.roots.size(), 1u);
  for (int i = 0; i < kDeep; ++i) {
    ASSERT_EQ(ast.nodes[i].children.size(), 1u);
    ASSERT_EQ(ast.nodes[i + 1].parent, i);
  }
  EXPECT_EQ(ast.nodes[kDeep].name, "cube");
}

TEST(ScadParser, DeepMixedNestingAndUnclosed) {
  std::string text;
  for (int i = 0; i < kDeep; ++i) text += (i % 2 == 0) ? "a() " : "b() {";
  text += "c();";
  for (int i = 0; i < kDeep / 2; ++i) text += "}";
  Ast ast = parse_text(text);
  check_ast(ast);
  EXPECT_EQ(ast.nodes.size(), static_cast<size_t>(kDeep + 1));

  std::string unclosed;
  for (int i = 0; i < kDeep; ++i) unclosed += "union() {";
  // The innermost open brace is reported, at the end of the file.
  expect_error(unclosed, 1, 9 * kDeep + 1,
               "unexpected end of file: '{' opened at 1:" + std::to_string(9 * kDeep) + " is not closed");
}

TEST(ScadParser, VectorDepthLimit) {
  auto nested = [](int depth) {
    return "f(" + std::string(depth, '[') + "1" + std::string(depth, ']') + ");";
  };
  Value v = first_value(nested(kMaxValueDepth));
  for (int i = 0; i < kMaxValueDepth; ++i) {
    ASSERT_TRUE(v.is_vector());
    Value inner = v.items.at(0);
    v = inner;
  }
  EXPECT_EQ(v.number, 1);
  expect_error(nested(kMaxValueDepth + 1), 1, 3 + kMaxValueDepth, "vectors nested deeper than 64 levels");
  expect_error(nested(kDeep), 1, 3 + kMaxValueDepth, "vectors nested deeper than 64 levels");
}

TEST(ScadParser, Errors) {
  expect_error("cube(1 {", 1, 8, "expected ')' or ',' after argument, found '{'");
  expect_error("cube(size = [1, 2] \"x\");", 1, 20, "expected ')' or ',' after argument, found string \"x\"");
  expect_error("cube(\"abc", 1, 6, "unterminated string");
  expect_error("cube(\"abc\\", 1, 6, "unterminated string");
  expect_error("group() {\n  cube();\n", 3, 1, "unexpected end of file: '{' opened at 1:9 is not closed");
  expect_error("a() {\n  b() {\n  }", 3, 4, "'{' opened at 1:5 is not closed");
  expect_error("cube();\n}", 2, 1, "unexpected '}'");
  expect_error("}", 1, 1, "unexpected '}'");
  expect_error("cube(@);", 1, 6, "unexpected character '@'");
  expect_error("cube(1e999);", 1, 6, "number out of range");
  expect_error("cube(-1e999);", 1, 7, "number out of range");
  expect_error("cube([1, 123456789e305]);", 1, 10, "number out of range");
  expect_error("cube(- \"a\");", 1, 8, "expected a number after '-', found string \"a\"");
  expect_error("cube(-[1]);", 1, 7, "expected a number after '-', found '['");
  expect_error("cube(nan @);", 1, 10, "unexpected character '@'");
  expect_error("cube(infinity);", 1, 6, "expected a value, found identifier 'infinity'");
  expect_error("cube($fn);", 1, 6, "expected a value, found identifier '$fn'");
  expect_error("cube(size = );", 1, 13, "expected a value, found ')'");
  expect_error("cube(1,,2);", 1, 8, "expected a value, found ','");
  expect_error("cube([1 2]);", 1, 9, "expected ']' or ',' in vector, found number '2'");
  expect_error("cube([1, 2;", 1, 11, "expected ']' or ',' in vector, found ';'");
  expect_error("\n\n  /* abc\n*", 3, 3, "unterminated block comment");
  expect_error("x = 3;", 1, 1, "variables and expressions are not part of the CSG-tree language");
  expect_error("group() {\n  $fn = 3;\n}", 2, 3, "convert the .scad with openscad first");
  expect_error("x + 1;", 1, 1, "variables and expressions are not part of the CSG-tree language");
  expect_error("1+2;", 1, 1, "expected a statement, found number '1': variables and expressions");
  expect_error("(1);", 1, 1, "variables and expressions are not part");
  expect_error("module foo() {}", 1, 1, "'module' is not part of the CSG-tree language");
  expect_error("function f(x) = x;", 1, 1, "'function' is not part of the CSG-tree language");
  expect_error("include <x.scad>", 1, 1, "'include' is not part of the CSG-tree language");
  expect_error("cube", 1, 5, "expected '(' after 'cube', found end of file");
  expect_error("cube;", 1, 5, "expected '(' after 'cube', found ';'");
  expect_error("cube @", 1, 6, "unexpected character '@'");
  expect_error("cube()", 1, 7, "expected ';', '{' or a child statement after ')', found end of file");
  expect_error("group() { cube() }", 1, 18, "expected ';', '{' or a child statement after ')', found '}'");
  expect_error("cube() 3;", 1, 8, "found number '3'");
  expect_error("translate() x", 1, 14, "expected '(' after 'x', found end of file");
  expect_error("%;", 1, 2, "expected a module name after '%', found ';'");
  expect_error("% #", 1, 4, "expected a module name after '#', found end of file");
  expect_error("true();", 1, 1, "expected a statement, found 'true'");
  expect_error("{ cube(); }", 1, 1, "expected a statement, found '{'");
  expect_error("cube(1e);", 1, 6, "malformed number '1e'");
  expect_error("cube(1e+);", 1, 6, "malformed number '1e+'");
  expect_error("cube(0x10);", 1, 6, "malformed number '0x10'");
  expect_error("cube(1.2.3);", 1, 6, "malformed number '1.2.3'");
  expect_error("cube(.);", 1, 6, "expected a value, found '.'");
  expect_error("cube(1 / 2);", 1, 8, "expected ')' or ',' after argument, found '/'");
  expect_error("f([0:\"a\"]);", 1, 6, "expected a number in range, found a string");
  expect_error("f([\"a\":1]);", 1, 4, "expected a number in range, found a string");
  expect_error("f([0:1:2:3]);", 1, 9, "expected ']' or ':' in range, found ':'");
  expect_error("f([0:1,2]);", 1, 7, "expected ']' or ':' in range, found ','");
  expect_error("f(\"ab\\qc\");", 1, 6, "unknown escape sequence '\\q' in string");
  expect_error("f(\"line\nab\\x8f\");", 2, 3, "'\\x' must be in 01..7f");
  expect_error("f(\"\\x00\");", 1, 4, "'\\x' must be in 01..7f");
  expect_error("f(\"\\xg0\");", 1, 4, "invalid escape '\\x' in string: expected 2 hex digits");
  expect_error("f(\"\\u12\");", 1, 4, "expected 4 hex digits");
  expect_error("f(\"\\uD800\");", 1, 4, "U+D800 is not a character");
  expect_error("f(\"\\U110000\");", 1, 4, "U+110000 is not a character");
  expect_error(std::string("cube(\0);", 8), 1, 6, "unexpected byte 0x00");
  expect_error("\xff", 1, 1, "unexpected byte 0xff");
  expect_error("cube(\xc3\xa9);", 1, 6, "unexpected byte 0xc3");
  expect_error("$;", 1, 1, "unexpected character '$'");
  expect_error("cube(x = 1, = 2);", 1, 13, "expected a value, found '='");
}

TEST(ScadParser, ErrorTextHasLocation) {
  try {
    parse("cube(1 {", "dir/model.csg");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "dir/model.csg:1:8: expected ')' or ',' after argument, found '{'");
  }
}

TEST(ScadParser, LongTokensAreTruncatedInMessages) {
  std::string name(1000, 'x');
  try {
    parse_text("f(" + name + ");");
    FAIL();
  } catch (const Error& e) {
    EXPECT_LT(e.message().size(), 100u);
    EXPECT_NE(e.message().find("xxx..."), std::string::npos);
  }
}

TEST(ScadParser, ManyNodes) {
  std::string text = "group() {\n";
  constexpr int kCount = 50000;
  for (int i = 0; i < kCount; ++i)
    text += "  multmatrix([[1, 0, 0, 1.5], [0, 1, 0, -2e-3], [0, 0, 1, 0]]) cube(size = 1);\n";
  text += "}\n";
  Ast ast = parse_text(text);
  EXPECT_EQ(ast.nodes.size(), static_cast<size_t>(2 * kCount + 1));
  EXPECT_EQ(ast.nodes[0].children.size(), static_cast<size_t>(kCount));
  EXPECT_EQ(ast.nodes.back().loc.line, kCount + 1);
}

// Every input either parses to a well-formed AST or throws raycast::Error with
// a sane location; anything else (crash, sanitizer report, other exception)
// fails the test.
void fuzz_one(const std::string& text, int* parsed, int* failed) {
  try {
    Ast ast = parse_text(text);
    check_ast(ast);
    ++*parsed;
  } catch (const Error& e) {
    EXPECT_GE(e.loc().line, 1) << e.what();
    EXPECT_GE(e.loc().column, 1) << e.what();
    EXPECT_FALSE(e.message().empty());
    ++*failed;
  }
}

TEST(ScadParser, RandomBytesNeverCrash) {
  std::mt19937 rng(12345);
  static const char kChars[] = "(){}[],;=%#!*-+:.\"\\/ \n\t\r$_e0159xaz@<>\x00\xff\xc3";
  const std::string alphabet(kChars, sizeof kChars - 1);  // keeps the NUL
  int parsed = 0, failed = 0;
  for (int iter = 0; iter < 2000; ++iter) {
    const size_t len = rng() % 64;
    std::string text;
    for (size_t i = 0; i < len; ++i) {
      if (rng() % 4 == 0) {
        text += static_cast<char>(rng() % 256);
      } else {
        text += alphabet[rng() % alphabet.size()];
      }
    }
    fuzz_one(text, &parsed, &failed);
  }
  EXPECT_GT(failed, 0);
}

TEST(ScadParser, MutatedInputsNeverCrash) {
  std::mt19937 rng(777);
  const std::string base = kExample;
  const std::string snippets[] = {
      "{",   "}",  "(",  ")", "[", "]",     ";",       ",",   "\"", "/*",
      "*/",  "//", "\\", "=", "-", "1e999", "[0:1:2]", "x =", "%",  std::string(1, '\0'),
      "\xff"};
  int parsed = 0, failed = 0;
  for (int iter = 0; iter < 3000; ++iter) {
    std::string text = base;
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int e = 0; e < edits && !text.empty(); ++e) {
      const size_t at = rng() % text.size();
      switch (rng() % 6) {
        case 0:
          text[at] = static_cast<char>(rng() % 256);
          break;
        case 1:
          text.erase(at, 1 + rng() % 8);
          break;
        case 2:
          text.insert(at, snippets[rng() % std::size(snippets)]);
          break;
        case 3:
          text.resize(at);
          break;
        case 4: {
          const size_t len = std::min<size_t>(1 + rng() % 40, text.size() - at);
          text.insert(rng() % text.size(), text.substr(at, len));
          break;
        }
        default:
          std::swap(text[at], text[rng() % text.size()]);
          break;
      }
    }
    fuzz_one(text, &parsed, &failed);
  }
  EXPECT_GT(parsed, 0);
  EXPECT_GT(failed, 0);
}

TEST(ScadParser, ParseFile) {
  char dir_template[] = "/tmp/scad_parser_test_XXXXXX";
  ASSERT_NE(mkdtemp(dir_template), nullptr);
  const std::string dir = dir_template;
  const std::string path = dir + "/model.csg";
  {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    ASSERT_NE(f, nullptr);
    std::fputs("group() {\n  cube(@);\n}\n", f);
    std::fclose(f);
  }
  try {
    parse_file(path);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.loc().file, path);
    EXPECT_EQ(e.loc().line, 2);
    EXPECT_EQ(e.loc().column, 8);
  }
  {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    ASSERT_NE(f, nullptr);
    std::fputs(kExample, f);
    std::fclose(f);
  }
  Ast ast = parse_file(path);
  EXPECT_EQ(ast.nodes.size(), 12u);
  EXPECT_EQ(*ast.nodes[0].loc.file, path);

  const std::string missing = dir + "/missing.csg";
  try {
    parse_file(missing);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.loc().file, missing);
    EXPECT_EQ(e.loc().line, 0);
    EXPECT_EQ(e.message(), "cannot open file: No such file or directory");
  }
  try {
    parse_file(dir);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.loc().file, dir);
    EXPECT_EQ(e.message(), "cannot open file: Is a directory");
  }
  std::remove(path.c_str());
  rmdir(dir.c_str());
}

// OpenSCAD's CSG output writes an infinite or undefined number as inf or
// nan (scale([1, 1, 1 / 0]) becomes multmatrix([..., [0, 0, inf, 0], ...])).
TEST(ScadParser, InfAndNanAreNumbers) {
  const Ast ast = parse("multmatrix(m = [inf, -inf, nan, +inf]);", "t.csg");
  ASSERT_EQ(ast.nodes.size(), 1u);
  const Value& m = ast.nodes[0].args.at(0).value;
  ASSERT_TRUE(m.is_vector());
  ASSERT_EQ(m.items.size(), 4u);
  for (const Value& v : m.items) EXPECT_TRUE(v.is_number());
  EXPECT_EQ(m.items[0].number, std::numeric_limits<double>::infinity());
  EXPECT_EQ(m.items[1].number, -std::numeric_limits<double>::infinity());
  EXPECT_TRUE(std::isnan(m.items[2].number));
  EXPECT_EQ(m.items[3].number, std::numeric_limits<double>::infinity());
  EXPECT_EQ(m.items[1].loc.column, 22);  // the sign's column
}

}  // namespace
}  // namespace raycast::scad
