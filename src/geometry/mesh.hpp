// Closed triangle meshes (polyhedron), classified by crossing parity.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "math/box.hpp"

namespace raycast {

/// A triangle mesh in its local frame with a bounding volume hierarchy over
/// its triangles. `face_of` maps each triangle to the polygon it came from.
class Mesh {
 public:
  Mesh(std::vector<Vec3> vertices, std::vector<std::array<uint32_t, 3>> triangles,
       std::vector<uint32_t> face_of);

  const std::vector<Vec3>& vertices() const { return vertices_; }
  const std::vector<std::array<uint32_t, 3>>& triangles() const { return triangles_; }
  uint32_t face_of(uint32_t triangle) const { return face_of_[triangle]; }
  const Box& bounds() const { return bounds_; }
  /// Edges used by an odd number of triangles: 0 for a closed mesh, whose
  /// crossing parity then tells inside from outside.
  size_t boundary_edges() const { return boundary_edges_; }
  Vec3 triangle_normal(uint32_t triangle) const;

  /// Every crossing of the line o + t·d with the surface, t in [t0, t1], as
  /// (t, triangle) pairs in `out`, unsorted. Watertight: a ray through an
  /// edge or vertex counts each sheet of the surface exactly once.
  template <class Sink>
  void for_each_crossing(const Vec3& o, const Vec3& d, double t0, double t1, Sink&& sink) const;

 private:
  struct Node {
    Box box;
    uint32_t first;  // leaf: first triangle in order_; inner: right child (left is this + 1)
    uint32_t count;  // leaf: triangle count; inner: 0
  };
  void build();

  std::vector<Vec3> vertices_;
  std::vector<std::array<uint32_t, 3>> triangles_;
  std::vector<uint32_t> face_of_;
  std::vector<Node> nodes_;
  Box bounds_;
  size_t boundary_edges_ = 0;

  friend struct MeshAccess;
};

namespace detail {
/// Watertight ray/triangle test (Woop, Benthin, Wald 2013, "Watertight
/// Ray/Triangle Intersection", JCGT 2(1)) in double precision, with
/// symbolic perturbation for edge values that come out exactly zero: the
/// ray is moved by an infinitesimal (δ, δ²) in the sheared plane, so it is
/// never on an edge and parity stays exact through edges and vertices.
struct WatertightRay {
  int kx, ky, kz;
  double sx, sy, sz;
  Vec3 o;
  explicit WatertightRay(const Vec3& origin, const Vec3& d);
  bool intersect(const Vec3& a, const Vec3& b, const Vec3& c, double& t) const;
};
}  // namespace detail

template <class Sink>
void Mesh::for_each_crossing(const Vec3& o, const Vec3& d, double t0, double t1, Sink&& sink) const {
  if (nodes_.empty()) return;
  const detail::WatertightRay wray(o, d);
  const RaySlabs slabs(o, d);
  uint32_t stack[64];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    double a = t0, b = t1;
    if (!clip_to_box(node.box, slabs, a, b)) continue;
    if (node.count == 0) {
      stack[top++] = node.first;
      stack[top++] = static_cast<uint32_t>(&node - nodes_.data()) + 1;
      continue;
    }
    for (uint32_t i = node.first; i < node.first + node.count; ++i) {
      const auto& tri = triangles_[i];
      double t;
      if (wray.intersect(vertices_[tri[0]], vertices_[tri[1]], vertices_[tri[2]], t) && t >= t0 && t <= t1)
        sink(t, i);
    }
  }
}

}  // namespace raycast
