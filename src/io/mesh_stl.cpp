// STL, after the 3D Systems StereoLithography Interface Specification
// (1989). Binary: an 80-byte header, a little-endian uint32 triangle count,
// then 50 bytes a triangle (normal and 3 vertices as float32, a uint16
// attribute). ASCII: `solid NAME`, then `facet normal NX NY NZ / outer loop
// / vertex X Y Z (3 times) / endloop / endfacet`, then `endsolid NAME`.
#include <fmt/format.h>

#include <array>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "io/mesh_readers.hpp"

namespace raycast::mesh_readers {

using text::iequals;
using text::is_blank;
using text::quote;

namespace {

// Merges vertices with equal positions (-0 and +0 are one position) by open
// addressing on their bits.
class VertexMerger {
 public:
  explicit VertexMerger(std::vector<Vec3>& vertices) : vertices_(vertices), slots_(1024, kEmpty) {}

  uint32_t index(Vec3 p) {
    p = p + Vec3{0, 0, 0};  // -0 + 0 = +0
    if ((vertices_.size() + 1) * 2 > slots_.size()) grow();
    const size_t mask = slots_.size() - 1;
    for (size_t h = hash(p) & mask;; h = (h + 1) & mask) {
      const uint32_t s = slots_[h];
      if (s == kEmpty) {
        slots_[h] = static_cast<uint32_t>(vertices_.size());
        vertices_.push_back(p);
        return slots_[h];
      }
      if (vertices_[s] == p) return s;
    }
  }

 private:
  static constexpr uint32_t kEmpty = std::numeric_limits<uint32_t>::max();
  static uint64_t bits(double d) {
    uint64_t b;
    std::memcpy(&b, &d, sizeof b);
    return b;
  }
  static size_t hash(const Vec3& p) {
    uint64_t h = bits(p.x) * 0x9E3779B97F4A7C15ull;
    h ^= bits(p.y) + 0x7F4A7C159E3779B9ull + (h << 6) + (h >> 2);
    h ^= bits(p.z) + 0x94D049BB133111EBull + (h << 6) + (h >> 2);
    h ^= h >> 31;  // splitmix64's finaliser
    h *= 0xBF58476D1CE4E5B9ull;
    h ^= h >> 27;
    return static_cast<size_t>(h);
  }
  void grow() {
    slots_.assign(slots_.size() * 2, kEmpty);
    const size_t mask = slots_.size() - 1;
    for (uint32_t i = 0; i < vertices_.size(); ++i) {
      size_t h = hash(vertices_[i]) & mask;
      while (slots_[h] != kEmpty) h = (h + 1) & mask;
      slots_[h] = i;
    }
  }

  std::vector<Vec3>& vertices_;
  std::vector<uint32_t> slots_;
};

uint32_t le32(const char* p) {
  const auto* u = reinterpret_cast<const unsigned char*>(p);
  return static_cast<uint32_t>(u[0]) | static_cast<uint32_t>(u[1]) << 8 | static_cast<uint32_t>(u[2]) << 16 |
         static_cast<uint32_t>(u[3]) << 24;
}

float le_float(const char* p) {
  const uint32_t u = le32(p);
  float f;
  std::memcpy(&f, &u, sizeof f);
  return f;
}

MeshData read_binary_stl(std::string_view bytes, const std::string& file, const MeshLimits& limits) {
  constexpr uint64_t kHeader = 84, kTriangle = 50;
  if (bytes.size() < kHeader)
    fail_file(file, fmt::format("not an STL file: it does not start with 'solid' (ASCII STL), and its {} "
                                "bytes are too few for a binary STL (an 84-byte header, then the triangles)",
                                bytes.size()));
  const uint64_t n = le32(bytes.data() + 80);
  const uint64_t need = kHeader + kTriangle * n;
  if (need > bytes.size())
    fail_file(file, fmt::format("binary STL is truncated: the count at byte 80 says {} triangles ({} bytes), "
                                "but the file has {} bytes (room for {})",
                                n, need, bytes.size(), (bytes.size() - kHeader) / kTriangle));
  if (need < bytes.size())
    fail_file(file, fmt::format("binary STL triangle count is wrong: the count at byte 80 says {} triangles "
                                "({} bytes), but the file has {} bytes ({} more)",
                                n, need, bytes.size(), bytes.size() - need));
  if (n > limits.max_triangles)
    fail_file(file,
              fmt::format("binary STL has {} triangles, more than the limit of {}", n, limits.max_triangles));
  MeshData out;
  out.triangles.reserve(n);
  out.face_of.reserve(n);
  VertexMerger merger(out.vertices);
  for (uint64_t i = 0; i < n; ++i) {
    const char* tri = bytes.data() + kHeader + kTriangle * i;
    std::array<uint32_t, 3> idx{};
    for (int k = 0; k < 3; ++k) {
      const char* v = tri + 12 + 12 * k;  // after the normal
      const Vec3 p{le_float(v), le_float(v + 4), le_float(v + 8)};
      if (!is_finite(p))
        fail_file(file, fmt::format("binary STL triangle {} has a vertex coordinate that is not finite, "
                                    "at byte {}",
                                    i, v - bytes.data()));
      idx[static_cast<size_t>(k)] = merger.index(p);
    }
    if (out.vertices.size() > max_vertices(limits))
      fail_file(file, fmt::format("binary STL has more than {} distinct vertices (the limit)",
                                  max_vertices(limits)));
    if (idx[0] == idx[1] || idx[1] == idx[2] || idx[0] == idx[2]) continue;
    out.triangles.push_back(idx);
    out.face_of.push_back(static_cast<uint32_t>(i));
  }
  return out;
}

MeshData read_ascii_stl(std::string_view bytes, const std::string& file, const MeshLimits& limits) {
  TextCursor c(bytes, file, 0, false);
  MeshData out;
  VertexMerger merger(out.vertices);
  auto expect = [&](std::string_view keyword) {
    const Token t = c.next_token();
    if (!iequals(t.text, keyword))
      c.fail(t, fmt::format("expected '{}', found {}", keyword,
                            t.text.empty() ? std::string("the end of the file") : quote(t.text)));
  };
  expect("solid");
  c.next_line();  // the solid's name
  uint64_t facet = 0;
  bool in_solid = true;
  for (;;) {
    const Token t = c.next_token();
    if (!in_solid) {
      if (t.text.empty()) break;
      if (!iequals(t.text, "solid"))
        c.fail(t, fmt::format("expected 'solid' or the end of the file, found {}", quote(t.text)));
      c.next_line();
      in_solid = true;
      continue;
    }
    if (iequals(t.text, "endsolid")) {
      c.next_line();
      in_solid = false;
      continue;
    }
    if (!iequals(t.text, "facet"))
      c.fail(t, fmt::format("expected 'facet' or 'endsolid', found {}",
                            t.text.empty() ? std::string("the end of the file") : quote(t.text)));
    if (facet >= limits.max_triangles)
      c.fail(t, fmt::format("more than {} facets (the limit)", limits.max_triangles));
    expect("normal");
    // The normal is redundant (the vertex order gives the orientation): it
    // must be numbers, but exporters write NaN for degenerate facets.
    for (const char* axis : {"normal x", "normal y", "normal z"}) c.number(c.next_token(), axis, false);
    expect("outer");
    expect("loop");
    std::array<uint32_t, 3> idx{};
    for (size_t k = 0; k < 3; ++k) {
      expect("vertex");
      Vec3 p;
      for (int a = 0; a < 3; ++a) {
        static constexpr const char* kAxis[] = {"vertex x", "vertex y", "vertex z"};
        p[a] = c.number(c.next_token(), kAxis[a]);
      }
      idx[k] = merger.index(p);
    }
    expect("endloop");
    expect("endfacet");
    if (out.vertices.size() > max_vertices(limits))
      fail_file(file, fmt::format("more than {} distinct vertices (the limit)", max_vertices(limits)));
    if (!(idx[0] == idx[1] || idx[1] == idx[2] || idx[0] == idx[2])) {
      out.triangles.push_back(idx);
      out.face_of.push_back(static_cast<uint32_t>(facet));
    }
    ++facet;
  }
  return out;
}

}  // namespace

// An ASCII STL starts with "solid"; a binary one may too (its header is
// free text), so the binary layout wins when the size is exactly
// 84 + 50 n for the count n at byte 80. Text cannot match by accident
// below the size limit: four text bytes as a count are at least 0x09090909,
// which needs an 7.6 GB file.
MeshData read_stl(std::string_view bytes, const std::string& file, const MeshLimits& limits) {
  if (bytes.size() >= 84 && 84 + 50 * uint64_t{le32(bytes.data() + 80)} == bytes.size())
    return read_binary_stl(bytes, file, limits);
  size_t start = text::bom_length(bytes);
  while (start < bytes.size() && (is_blank(bytes[start]) || bytes[start] == '\n')) ++start;
  const bool solid = bytes.size() - start >= 5 && iequals(bytes.substr(start, 5), "solid") &&
                     (bytes.size() - start == 5 || is_blank(bytes[start + 5]) || bytes[start + 5] == '\n');
  // A NUL byte: binary data with a wrong count, not text.
  if (solid && bytes.find('\0') == std::string_view::npos) return read_ascii_stl(bytes, file, limits);
  return read_binary_stl(bytes, file, limits);
}

}  // namespace raycast::mesh_readers
