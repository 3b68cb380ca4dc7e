// Plain indexed triangle mesh data: what the mesh readers (src/io) produce
// and the faceting of round primitives (openscad_facets) makes, before it
// becomes a Mesh with its hierarchy (geometry/mesh.hpp). Here, below both,
// so that io depends on geometry and not the reverse.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "math/vec.hpp"

namespace raycast {

/// An indexed triangle mesh as read from a file. Polygons are fanned from
/// their first vertex ([p0, p1, p2], [p0, p2, p3], ...), which keeps their
/// winding; `face_of[i]` is the 0-based index, in the file, of the polygon
/// (STL: facet) that triangle i came from.
struct MeshData {
  std::vector<Vec3> vertices;
  std::vector<std::array<uint32_t, 3>> triangles;
  std::vector<uint32_t> face_of;
};

}  // namespace raycast
