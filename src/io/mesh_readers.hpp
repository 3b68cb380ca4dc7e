// What the mesh readers (mesh_stl.cpp, mesh_obj.cpp, mesh_off.cpp,
// mesh_ply.cpp) share: the limits' arithmetic, the polygon fan, and one
// entry point per format, which read_mesh (mesh_io.cpp) dispatches to.
// Internal to src/io (not a public header).
#pragma once

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <string_view>

#include "io/mesh_io.hpp"
#include "io/text_cursor.hpp"
#include "raycast/error.hpp"

namespace raycast::mesh_readers {

using text::TextCursor;
using text::Token;

inline constexpr uint64_t kMaxIndexable = std::numeric_limits<uint32_t>::max() - 1;  // uint32 indices

/// An error that has no place in the text: binary data, or the whole file.
[[noreturn]] inline void fail_file(const std::string& file, const std::string& message) {
  throw Error(FileLoc{file, 0, 0}, message);
}

// Fans polygons into MeshData, enforcing the triangle limit.
class MeshBuilder {
 public:
  MeshBuilder(MeshData& out, const MeshLimits& limits) : out_(out), max_triangles_(limits.max_triangles) {}

  // False (nothing added) when the fan would pass the triangle limit.
  [[nodiscard]] bool add_polygon(std::span<const uint32_t> idx, uint32_t face) {
    if (idx.size() < 3) return true;
    if (out_.triangles.size() + (idx.size() - 2) > max_triangles_) return false;
    for (size_t k = 1; k + 1 < idx.size(); ++k) {
      const std::array<uint32_t, 3> t{idx[0], idx[k], idx[k + 1]};
      // A corner used twice: no area, and its doubled edge would read as a hole.
      if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) continue;
      out_.triangles.push_back(t);
      out_.face_of.push_back(face);
    }
    return true;
  }
  uint64_t max_triangles() const { return max_triangles_; }

 private:
  MeshData& out_;
  uint64_t max_triangles_;
};

inline uint64_t max_vertices(const MeshLimits& limits) {
  return std::min(limits.max_vertices, kMaxIndexable);
}

// Checks a header's count against the limit and against the bytes left:
// each entry takes at least `min_bytes`, so no lying count reserves memory.
inline void check_count(const TextCursor& c, const Token& at, uint64_t count, uint64_t limit,
                        uint64_t min_bytes, uint64_t bytes_left, std::string_view what) {
  if (count > limit) c.fail(at, fmt::format("{} {} is more than the limit of {}", what, count, limit));
  if (min_bytes > 0 && count > (bytes_left + 1) / min_bytes)
    c.fail(at, fmt::format("{} {} cannot be right: the rest of the file ({} bytes) holds at most {}", what,
                           count, bytes_left, (bytes_left + 1) / min_bytes));
}

// One reader per format: the whole file's bytes (not empty, within
// max_file_bytes: read_mesh checks that first).
MeshData read_stl(std::string_view bytes, const std::string& file, const MeshLimits& limits);
MeshData read_obj(std::string_view bytes, const std::string& file, const MeshLimits& limits);
MeshData read_off(std::string_view bytes, const std::string& file, const MeshLimits& limits);
MeshData read_ply(std::string_view bytes, const std::string& file, const MeshLimits& limits);

}  // namespace raycast::mesh_readers
