// PLY, Greg Turk's format as described by Paul Bourke ("PLY - Polygon File
// Format"): an ASCII header (`ply`, `format ascii|binary_little_endian|
// binary_big_endian 1.0`, `element NAME COUNT`, `property TYPE NAME`,
// `property list COUNT_TYPE ITEM_TYPE NAME`, `end_header`), then the
// elements in header order, as text or binary data in either byte order.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "io/mesh_readers.hpp"

namespace raycast::mesh_readers {

using text::quote;

namespace {

enum class PlyType : uint8_t { kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };

std::optional<PlyType> ply_type(std::string_view name) {
  static constexpr std::pair<std::string_view, PlyType> kNames[] = {
      {"char", PlyType::kInt8},      {"int8", PlyType::kInt8},       {"uchar", PlyType::kUint8},
      {"uint8", PlyType::kUint8},    {"short", PlyType::kInt16},     {"int16", PlyType::kInt16},
      {"ushort", PlyType::kUint16},  {"uint16", PlyType::kUint16},   {"int", PlyType::kInt32},
      {"int32", PlyType::kInt32},    {"uint", PlyType::kUint32},     {"uint32", PlyType::kUint32},
      {"float", PlyType::kFloat32},  {"float32", PlyType::kFloat32}, {"double", PlyType::kFloat64},
      {"float64", PlyType::kFloat64}};
  for (const auto& [n, t] : kNames)
    if (n == name) return t;
  return std::nullopt;
}

size_t ply_size(PlyType t) {
  switch (t) {
    case PlyType::kInt8:
    case PlyType::kUint8:
      return 1;
    case PlyType::kInt16:
    case PlyType::kUint16:
      return 2;
    case PlyType::kInt32:
    case PlyType::kUint32:
    case PlyType::kFloat32:
      return 4;
    case PlyType::kFloat64:
      return 8;
  }
  return 1;
}

bool ply_integer(PlyType t) { return t != PlyType::kFloat32 && t != PlyType::kFloat64; }

struct PlyProperty {
  std::string name;
  bool list = false;
  PlyType count_type = PlyType::kUint8;
  PlyType type = PlyType::kFloat32;
};

struct PlyElement {
  std::string name;
  uint64_t count = 0;
  std::vector<PlyProperty> props;
  Token at;  // of the count, for errors
  // What each property is for, when this is the vertex or face element.
  enum class Role : uint8_t { kSkip, kX, kY, kZ, kIndices };
  std::vector<Role> roles;
};

enum class PlyFormat : uint8_t { kAscii, kLittle, kBig };

// Binary PLY data: bounds-checked reads in either byte order.
class PlyBytes {
 public:
  PlyBytes(std::string_view data, size_t pos, bool big, const std::string& file)
      : d_(data), pos_(pos), big_(big), file_(file) {}

  // Any scalar as a double (exact for every PLY type).
  double value(PlyType t, const PlyElement& e, uint64_t i) {
    const size_t n = ply_size(t);
    if (d_.size() - pos_ < n)
      fail_file(file_, fmt::format("the file ends at byte {} in {} {} of {} (truncated)", d_.size(), e.name,
                                   i, e.count));
    unsigned char b[8];
    std::memcpy(b, d_.data() + pos_, n);
    pos_ += n;
    if (big_) std::reverse(b, b + n);  // to little endian
    uint64_t u = 0;
    for (size_t k = n; k-- > 0;) u = u << 8 | b[k];
    switch (t) {
      case PlyType::kInt8:
        return static_cast<int8_t>(u);
      case PlyType::kUint8:
        return static_cast<double>(u);
      case PlyType::kInt16:
        return static_cast<int16_t>(u);
      case PlyType::kUint16:
        return static_cast<double>(u);
      case PlyType::kInt32:
        return static_cast<int32_t>(u);
      case PlyType::kUint32:
        return static_cast<double>(u);
      case PlyType::kFloat32: {
        const auto u32 = static_cast<uint32_t>(u);
        float f;
        std::memcpy(&f, &u32, sizeof f);
        return f;
      }
      case PlyType::kFloat64: {
        double v;
        std::memcpy(&v, &u, sizeof v);
        return v;
      }
    }
    return 0;
  }
  void skip(uint64_t bytes, const PlyElement& e, uint64_t i) {
    if (d_.size() - pos_ < bytes)
      fail_file(file_, fmt::format("the file ends at byte {} in {} {} of {} (truncated)", d_.size(), e.name,
                                   i, e.count));
    pos_ += static_cast<size_t>(bytes);
  }
  size_t pos() const { return pos_; }

 private:
  std::string_view d_;
  size_t pos_;
  bool big_;
  const std::string& file_;
};

}  // namespace

MeshData read_ply(std::string_view bytes, const std::string& file, const MeshLimits& limits) {
  TextCursor c(bytes, file, 0, false);
  auto found = [](const Token& t) {
    return t.text.empty() ? std::string("the end of the line") : quote(t.text);
  };
  {
    const Token magic = c.next_in_line();
    if (magic.text != "ply" || !c.at_line_end())
      c.fail(magic, fmt::format("expected 'ply' (the first line of a PLY file), found {}", found(magic)));
    c.next_line();
  }
  std::optional<PlyFormat> format;
  std::vector<PlyElement> elements;
  for (;;) {
    if (c.at_eof()) c.fail(c.here(), "the PLY header ends without 'end_header'");
    const Token kw = c.next_in_line();
    if (kw.text == "end_header") {
      c.next_line();
      break;
    }
    if (kw.text.empty() || kw.text == "comment" || kw.text == "obj_info") {
      c.next_line();
      continue;
    }
    if (kw.text == "format") {
      const Token f = c.next_in_line();
      if (f.text == "ascii")
        format = PlyFormat::kAscii;
      else if (f.text == "binary_little_endian")
        format = PlyFormat::kLittle;
      else if (f.text == "binary_big_endian")
        format = PlyFormat::kBig;
      else
        c.fail(f, fmt::format("expected 'ascii', 'binary_little_endian' or 'binary_big_endian', found {}",
                              found(f)));
      const Token v = c.next_in_line();
      if (v.text != "1.0" && v.text != "1")
        c.fail(v, fmt::format("expected the PLY version 1.0, found {}", found(v)));
    } else if (kw.text == "element") {
      PlyElement e;
      const Token name = c.next_in_line();
      if (name.text.empty()) c.fail(name, "expected an element name, found the end of the line");
      e.name = std::string(name.text);
      e.at = c.next_in_line();
      e.count = c.count(e.at, "the element count");
      elements.push_back(std::move(e));
    } else if (kw.text == "property") {
      if (elements.empty()) c.fail(kw, "a 'property' line before any 'element' line");
      PlyProperty p;
      Token t = c.next_in_line();
      if (t.text == "list") {
        p.list = true;
        t = c.next_in_line();
        const auto ct = ply_type(t.text);
        if (!ct || !ply_integer(*ct))
          c.fail(t, fmt::format("expected an integer type for the list's count (uchar, int, ...), found {}",
                                found(t)));
        p.count_type = *ct;
        t = c.next_in_line();
      }
      const auto type = ply_type(t.text);
      if (!type)
        c.fail(t, fmt::format("expected a PLY type (char, uchar, short, ushort, int, uint, float, double), "
                              "found {}",
                              found(t)));
      p.type = *type;
      const Token name = c.next_in_line();
      if (name.text.empty()) c.fail(name, "expected a property name, found the end of the line");
      p.name = std::string(name.text);
      elements.back().props.push_back(std::move(p));
    } else {
      c.fail(kw, fmt::format("expected a PLY header line (format, element, property, comment, end_header), "
                             "found {}",
                             quote(kw.text)));
    }
    if (!c.at_line_end()) {
      const Token extra = c.next_in_line();
      c.fail(extra, fmt::format("unexpected {} at the end of the header line", quote(extra.text)));
    }
    c.next_line();
  }
  if (!format) fail_file(file, "the PLY header has no 'format' line");

  // Roles, and checks on counts against the bytes after the header.
  PlyElement* vertex = nullptr;
  PlyElement* faces = nullptr;
  const bool ascii = *format == PlyFormat::kAscii;
  uint64_t left = bytes.size() - c.offset();
  for (PlyElement& e : elements) {
    // Entries of nothing would make a huge count cost time but no bytes.
    if (e.count > 0 && e.props.empty())
      c.fail(e.at, fmt::format("element '{}' has entries but no properties", e.name));
    e.roles.assign(e.props.size(), PlyElement::Role::kSkip);
    if (e.name == "vertex" && !vertex) {
      vertex = &e;
      for (const auto& [axis, role] :
           {std::pair{"x", PlyElement::Role::kX}, std::pair{"y", PlyElement::Role::kY},
            std::pair{"z", PlyElement::Role::kZ}}) {
        const auto it = std::find_if(e.props.begin(), e.props.end(),
                                     [&, a = axis](const PlyProperty& p) { return p.name == a; });
        if (it == e.props.end() || it->list)
          c.fail(e.at, fmt::format("element 'vertex' has no scalar property '{}'", axis));
        e.roles[static_cast<size_t>(it - e.props.begin())] = role;
      }
      check_count(c, e.at, e.count, max_vertices(limits), 0, 0, "the vertex count");
    } else if (e.name == "face" && !faces) {
      faces = &e;
      const auto it = std::find_if(e.props.begin(), e.props.end(), [](const PlyProperty& p) {
        return p.name == "vertex_indices" || p.name == "vertex_index";
      });
      if (it == e.props.end() || !it->list)
        c.fail(e.at, "element 'face' has no list property 'vertex_indices' (or 'vertex_index')");
      if (!ply_integer(it->type)) c.fail(e.at, "the face's vertex indices must have an integer type");
      e.roles[static_cast<size_t>(it - e.props.begin())] = PlyElement::Role::kIndices;
      check_count(c, e.at, e.count, limits.max_triangles, 0, 0, "the face count");
    }
  }
  if (!vertex) fail_file(file, "the PLY header has no 'vertex' element");
  if (!faces) fail_file(file, "the PLY header has no 'face' element (raycast needs a surface, not points)");
  for (const PlyElement& e : elements) {
    // The least room an entry takes: ASCII, a byte and a separator a number
    // (a list, its length).
    uint64_t min_bytes = 0;
    for (const PlyProperty& p : e.props) min_bytes += ascii ? 2 : ply_size(p.list ? p.count_type : p.type);
    check_count(c, e.at, e.count, std::numeric_limits<uint64_t>::max(), min_bytes, left,
                fmt::format("the count of element '{}'", e.name));
    left -= std::min(left, e.count * min_bytes);
  }
  const uint64_t nv = vertex->count;

  MeshData out;
  out.vertices.resize(nv);
  // A valid face takes 8 bytes or more ("3 0 1 2\n"; binary: at least 4).
  const uint64_t face_bound = std::min<uint64_t>(faces->count, (bytes.size() - c.offset()) / 4);
  out.triangles.reserve(face_bound);
  out.face_of.reserve(face_bound);
  MeshBuilder builder(out, limits);
  std::vector<uint32_t> poly;
  if (ascii) {
    for (const PlyElement& e : elements) {
      const bool is_vertex = &e == vertex, is_face = &e == faces;
      for (uint64_t i = 0; i < e.count; ++i) {
        for (size_t k = 0; k < e.props.size(); ++k) {
          const PlyProperty& p = e.props[k];
          const PlyElement::Role role = e.roles[k];
          Token t = c.next_token();
          if (t.text.empty())
            fail_file(file, fmt::format("the file ends in {} {} of {} (truncated)", e.name, i, e.count));
          if (!p.list) {
            const double v = c.number(t, p.name, role != PlyElement::Role::kSkip);
            if (is_vertex && role != PlyElement::Role::kSkip)
              out.vertices[i][static_cast<int>(role) - static_cast<int>(PlyElement::Role::kX)] = v;
            continue;
          }
          const int64_t n = c.integer(t, fmt::format("the length of list '{}'", p.name));
          if (role == PlyElement::Role::kIndices && n < 3)
            c.fail(t, fmt::format("a face needs at least 3 vertices, found {}", n));
          if (n < 0) c.fail(t, fmt::format("a list's length must not be negative, found {}", n));
          const Token count_at = t;
          poly.clear();
          for (int64_t j = 0; j < n; ++j) {
            t = c.next_token();
            if (t.text.empty())
              fail_file(file, fmt::format("the file ends in {} {} of {} (truncated)", e.name, i, e.count));
            if (role == PlyElement::Role::kIndices)
              poly.push_back(c.index(t, nv));
            else
              c.number(t, p.name, false);
          }
          if (is_face && role == PlyElement::Role::kIndices &&
              !builder.add_polygon(poly, static_cast<uint32_t>(i)))
            c.fail(count_at, fmt::format("more than {} triangles (the limit)", builder.max_triangles()));
        }
      }
    }
  } else {
    PlyBytes r(bytes, c.offset(), *format == PlyFormat::kBig, file);
    for (const PlyElement& e : elements) {
      const bool is_vertex = &e == vertex;
      for (uint64_t i = 0; i < e.count; ++i) {
        for (size_t k = 0; k < e.props.size(); ++k) {
          const PlyProperty& p = e.props[k];
          const PlyElement::Role role = e.roles[k];
          const size_t at = r.pos();
          if (!p.list) {
            if (role == PlyElement::Role::kSkip) {
              r.skip(ply_size(p.type), e, i);
              continue;
            }
            const double v = r.value(p.type, e, i);
            if (!std::isfinite(v))
              fail_file(file,
                        fmt::format("vertex {} has a coordinate that is not finite, at byte {}", i, at));
            if (is_vertex)
              out.vertices[i][static_cast<int>(role) - static_cast<int>(PlyElement::Role::kX)] = v;
            continue;
          }
          const double n = r.value(p.count_type, e, i);  // an integer type: exact
          if (n < 0)
            fail_file(file, fmt::format("{} {}: list '{}' has a negative length ({}), at byte {}", e.name, i,
                                        p.name, n, at));
          if (role != PlyElement::Role::kIndices) {
            // Checked against the bytes left before multiplying: no overflow.
            const auto count = static_cast<uint64_t>(n);
            r.skip(count > bytes.size() ? bytes.size() : count * ply_size(p.type), e, i);
            continue;
          }
          if (n < 3)
            fail_file(file,
                      fmt::format("face {} has {} vertices, at byte {}; a face needs at least 3", i, n, at));
          poly.clear();
          for (double j = 0; j < n; ++j) {
            const size_t iat = r.pos();
            const double v = r.value(p.type, e, i);
            if (v < 0 || v >= static_cast<double>(nv))
              fail_file(file, fmt::format("face {}: vertex index {} is out of range (the file has {} "
                                          "vertices), at byte {}",
                                          i, v, nv, iat));
            poly.push_back(static_cast<uint32_t>(v));
          }
          if (!builder.add_polygon(poly, static_cast<uint32_t>(i)))
            fail_file(file, fmt::format("more than {} triangles (the limit), at byte {}",
                                        builder.max_triangles(), at));
        }
      }
    }
  }
  return out;
}

}  // namespace raycast::mesh_readers
