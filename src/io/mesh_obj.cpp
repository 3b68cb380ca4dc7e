// OBJ, after Wavefront's "Object Files (.obj)" (Advanced Visualizer manual,
// appendix B1): `v X Y Z [W]`, `f V[/VT[/VN]] ...` with 1-based indices,
// negative ones counting back from the last vertex read; `\` continues a
// line; `#` starts a comment.
#include <fmt/format.h>

#include <cctype>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "io/mesh_readers.hpp"

namespace raycast::mesh_readers {

using text::parse_int;
using text::Parsed;
using text::quote;

namespace {

bool is_identifier(std::string_view s) {
  if (s.empty()) return false;
  for (char ch : s)
    if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '_')) return false;
  return !std::isdigit(static_cast<unsigned char>(s[0]));
}

}  // namespace

MeshData read_obj(std::string_view bytes, const std::string& file, const MeshLimits& limits) {
  TextCursor c(bytes, file, '#', true);
  MeshData out;
  MeshBuilder builder(out, limits);
  std::vector<uint32_t> poly;
  uint32_t face = 0;
  while (!c.at_eof()) {
    if (c.at_line_end()) {
      c.next_line();
      continue;
    }
    const Token kw = c.next_in_line();
    if (kw.text == "v") {
      if (out.vertices.size() >= max_vertices(limits))
        c.fail(kw, fmt::format("more than {} vertices (the limit)", max_vertices(limits)));
      Vec3 p;
      for (int a = 0; a < 3; ++a) {
        static constexpr const char* kAxis[] = {"vertex x", "vertex y", "vertex z"};
        p[a] = c.number(c.next_in_line(), kAxis[a]);
      }
      out.vertices.push_back(p);  // a w, or colours, may follow: not used
    } else if (kw.text == "f") {
      poly.clear();
      const uint64_t n = out.vertices.size();
      for (Token t = c.next_in_line(); !t.text.empty(); t = c.next_in_line()) {
        // v, v/vt, v//vn or v/vt/vn; only v is used, the rest must be well formed.
        const std::string_view s = t.text;
        const size_t slash = s.find('/');
        int64_t i = 0;
        const Parsed parsed = parse_int(s.substr(0, slash), i);
        if (parsed == Parsed::kBad)
          c.fail(t, fmt::format("expected a face vertex (v, v/vt, v//vn or v/vt/vn), found {}", quote(s)));
        if (parsed == Parsed::kOutOfRange)
          c.fail(t, fmt::format("face index {} is out of range (the file has {} vertices so far)",
                                s.substr(0, slash), n));
        if (slash != std::string_view::npos) {
          const std::string_view rest = s.substr(slash + 1);
          const size_t slash2 = rest.find('/');
          const std::string_view vt = rest.substr(0, slash2);
          const std::string_view vn = slash2 == std::string_view::npos ? "" : rest.substr(slash2 + 1);
          int64_t ignored = 0;
          const bool ok = (vt.empty() || parse_int(vt, ignored) != Parsed::kBad) &&
                          (slash2 == std::string_view::npos || parse_int(vn, ignored) != Parsed::kBad) &&
                          !(vt.empty() && slash2 == std::string_view::npos);
          if (!ok)
            c.fail(t, fmt::format("expected a face vertex (v, v/vt, v//vn or v/vt/vn), found {}", quote(s)));
        }
        if (i == 0)
          c.fail(t,
                 "face index 0 is invalid (OBJ counts vertices from 1; negative indices count back "
                 "from the last one)");
        // Out of range (and so never overflowing) unless within 1..n or -n..-1.
        const bool in_range = i > 0 ? static_cast<uint64_t>(i) <= n : static_cast<uint64_t>(-(i + 1)) < n;
        if (!in_range)
          c.fail(t, fmt::format("face index {} is out of range (the file has {} vertices so far)", i, n));
        poly.push_back(static_cast<uint32_t>(i > 0 ? i - 1 : static_cast<int64_t>(n) + i));
      }
      if (poly.size() < 3) c.fail(kw, fmt::format("a face needs at least 3 vertices, found {}", poly.size()));
      if (!builder.add_polygon(poly, face))
        c.fail(kw, fmt::format("more than {} triangles (the limit)", builder.max_triangles()));
      if (face == std::numeric_limits<uint32_t>::max()) c.fail(kw, "too many faces");
      ++face;
    } else if (!is_identifier(kw.text)) {
      // vt, vn, usemtl, mtllib, o, g, s, l, ... are not needed: skipped.
      c.fail(kw, fmt::format("expected an OBJ statement (v, f, vt, vn, o, g, usemtl, ...), found {}",
                             quote(kw.text)));
    }
    c.next_line();
  }
  return out;
}

}  // namespace raycast::mesh_readers
