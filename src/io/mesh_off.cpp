// OFF, after Geomview's Object File Format (Geomview manual, "OFF Files"):
// an optional `[ST][C][N]OFF` keyword, `NV NF NE`, NV vertex lines, NF face
// lines `N I0 ... I(N-1)`, each maybe followed by colour data; `#` comments.
#include <fmt/format.h>

#include <algorithm>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "io/mesh_readers.hpp"

namespace raycast::mesh_readers {

using text::parse_int;
using text::Parsed;
using text::quote;

MeshData read_off(std::string_view bytes, const std::string& file, const MeshLimits& limits) {
  TextCursor c(bytes, file, '#', false);
  if (!c.skip_blank_lines()) fail_file(file, "the file has no OFF data");
  Token t = c.next_in_line();
  int64_t probe = 0;
  if (parse_int(t.text, probe) != Parsed::kOk) {
    // [ST][C][N]OFF; the keyword is optional, the counts may follow on its line.
    std::string_view k = t.text;
    if (k.starts_with("ST")) k.remove_prefix(2);
    if (k.starts_with("C")) k.remove_prefix(1);
    if (k.starts_with("N")) k.remove_prefix(1);
    if (k.starts_with("4") || k.starts_with("n"))
      c.fail(t, fmt::format("{}: OFF files of 4 or n dimensions are not supported", quote(t.text)));
    if (k != "OFF")
      c.fail(t,
             fmt::format("expected the OFF keyword ('OFF', 'COFF', 'NOFF', ...), found {}", quote(t.text)));
    t = c.next_in_line();
    if (t.text == "BINARY") c.fail(t, "binary OFF is not supported (only ASCII OFF)");
    if (t.text.empty()) {
      if (!c.skip_blank_lines()) fail_file(file, "the OFF file ends before its counts");
      t = c.next_in_line();
    }
  }
  const Token counts_at = t;
  const uint64_t nv = c.count(t, "the vertex count");
  t = c.next_in_line();
  const uint64_t nf = c.count(t, "the face count");
  c.next_line();  // the edge count, unused
  const uint64_t left = bytes.size() - c.offset();
  // At least "0 0 0\n" a vertex and "0\n" a face (that one an error later).
  check_count(c, counts_at, nv, max_vertices(limits), 6, left, "vertex count");
  check_count(c, t, nf, limits.max_triangles, 2, left - std::min(left, nv * 6), "face count");
  MeshData out;
  out.vertices.reserve(nv);
  for (uint64_t i = 0; i < nv; ++i) {
    if (!c.skip_blank_lines())
      fail_file(file, fmt::format("the file ends after {} of its {} vertices", i, nv));
    Vec3 p;
    for (int a = 0; a < 3; ++a) {
      static constexpr const char* kAxis[] = {"vertex x", "vertex y", "vertex z"};
      p[a] = c.number(c.next_in_line(), kAxis[a]);
    }
    out.vertices.push_back(p);  // colour or normal data may follow
    c.next_line();
  }
  MeshBuilder builder(out, limits);
  const uint64_t face_bound = std::min<uint64_t>(nf, (bytes.size() - c.offset()) / 8);  // "3 0 1 2\n"
  out.triangles.reserve(face_bound);
  out.face_of.reserve(face_bound);
  std::vector<uint32_t> poly;
  for (uint64_t f = 0; f < nf; ++f) {
    if (!c.skip_blank_lines()) fail_file(file, fmt::format("the file ends after {} of its {} faces", f, nf));
    const Token n_at = c.next_in_line();
    const int64_t n = c.integer(n_at, "the face's vertex count");
    if (n < 3) c.fail(n_at, fmt::format("a face needs at least 3 vertices, found {}", n));
    poly.clear();
    for (int64_t k = 0; k < n; ++k) {
      const Token it = c.next_in_line();
      if (it.text.empty())
        c.fail(it, fmt::format("expected {} vertex indices for this face, found {}", n, k));
      poly.push_back(c.index(it, nv));
    }
    if (!builder.add_polygon(poly, static_cast<uint32_t>(f)))
      c.fail(n_at, fmt::format("more than {} triangles (the limit)", builder.max_triangles()));
    c.next_line();  // a colour may follow
  }
  return out;
}

}  // namespace raycast::mesh_readers
