#include "geometry/mesh.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>

#include "accel/wide_traversal.hpp"

namespace raycast {

Mesh::Mesh(std::vector<Vec3> vertices, std::vector<std::array<uint32_t, 3>> triangles,
           std::vector<uint32_t> face_of)
    : vertices_(std::move(vertices)), triangles_(std::move(triangles)), face_of_(std::move(face_of)) {
  for (const Vec3& v : vertices_) bounds_.extend(v);
  // Each edge of a closed surface is shared by an even number of triangles
  // (two, for a manifold); an odd count is a hole in the surface. Edges as
  // sorted 64-bit keys: runs of equal keys are the uses of one edge.
  std::vector<uint64_t> edges;
  edges.reserve(3 * triangles_.size());
  for (const auto& t : triangles_)
    for (int e = 0; e < 3; ++e) {
      const auto [a, b] = std::minmax(t[e], t[(e + 1) % 3]);
      edges.push_back(uint64_t{a} << 32 | b);
    }
  std::sort(edges.begin(), edges.end());
  for (size_t i = 0; i < edges.size();) {
    size_t j = i;
    while (j < edges.size() && edges[j] == edges[i]) ++j;
    boundary_edges_ += ((j - i) & 1) != 0;
    i = j;
  }
  const auto start = std::chrono::steady_clock::now();
  build();
  build_ms_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

Vec3 Mesh::triangle_normal(uint32_t triangle) const { return normals_[triangle]; }

void Mesh::build() {
  // A binned-SAH tree collapsed to 4-wide nodes; triangles are reordered so
  // that each leaf's triangles are contiguous.
  const size_t n = triangles_.size();
  if (n == 0) return;
  std::vector<Box> tri_box(n);
  for (size_t i = 0; i < n; ++i) {
    Box b;
    for (uint32_t v : triangles_[i]) b.extend(vertices_[v]);
    tri_box[i] = padded(b);
  }
  const Bvh bvh = build_bvh(tri_box);
  nodes_ = collapse_to_wide(bvh);
  std::vector<std::array<uint32_t, 3>> tris(n);
  std::vector<uint32_t> faces(n);
  for (size_t i = 0; i < n; ++i) {
    tris[i] = triangles_[bvh.order[i]];
    faces[i] = face_of_[bvh.order[i]];
  }
  triangles_ = std::move(tris);
  face_of_ = std::move(faces);
  // Unit normals, once (every hit that is shaded asks for one).
  normals_.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const auto& t = triangles_[i];
    normals_[i] = normalize(cross(vertices_[t[1]] - vertices_[t[0]], vertices_[t[2]] - vertices_[t[0]]));
  }
  corners_.resize(n);
  for (size_t i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) {
      const Vec3& p = vertices_[triangles_[i][k]];
      corners_[i].v[k][0] = p.x;
      corners_[i].v[k][1] = p.y;
      corners_[i].v[k][2] = p.z;
    }
}

bool Mesh::closest_crossing(const Vec3& o, const Vec3& d, double t0, double t1, double& t,
                            uint32_t& triangle) const {
  if (nodes_.empty()) return false;
  return closest_crossing(detail::WatertightRay(o, d), WideRay(o, d), t0, t1, t, triangle);
}

bool Mesh::closest_crossing(const detail::WatertightRay& wray, const WideRay& wide, double t0, double t1,
                            double& t, uint32_t& triangle) const {
  return nearest_crossing<false>(wray, wide, t0, t1, t, triangle);
}

bool Mesh::any_crossing(const detail::WatertightRay& wray, const WideRay& wide, double t0, double t1) const {
  double t;
  uint32_t triangle;
  return nearest_crossing<true>(wray, wide, t0, t1, t, triangle);
}

inline bool Mesh::crossed_before(const detail::WatertightRay& wray, uint32_t i, double t0, double t1,
                                 bool found, double t, uint32_t triangle, double& ti) const {
  const auto& c = corners_[i].v;
  return wray.intersect(c[0], c[1], c[2], ti) && ti >= t0 && ti <= t1 &&
         (!found || ti < t || (ti == t && (ties_by_face_ ? face_of_[i] < face_of_[triangle] : i < triangle)));
}

template <bool kAny>
bool Mesh::nearest_crossing(const detail::WatertightRay& wray, const WideRay& wide, double t0, double t1,
                            double& t, uint32_t& triangle) const {
  if (nodes_.empty()) return false;
  t = t1;  // (read only once found)
  triangle = 0;
  const float t0f = float_down(t0);
  float t1f = float_up(t1);  // never below t1: boxes are pruned against it
  bool found = false;
  const bool stopped = wide_nearest_first(
      nodes_.data(), wide, t0f, t1f, [&](uint32_t first, uint32_t count) __attribute__((always_inline)) {
        for (uint32_t i = first; i < first + count; ++i) {
          double ti;
          if (crossed_before(wray, i, t0, t1, found, t, triangle, ti)) {
            if constexpr (kAny) return true;
            t = ti;
            t1 = ti;
            t1f = float_above(ti);
            triangle = i;
            found = true;
          }
        }
        return false;
      });
  return stopped || found;
}

bool Mesh::small_closest_crossing(const detail::WatertightRay& wray, double t0, double t1, double& t,
                                  uint32_t& triangle) const {
  bool found = false;
  t = t1;  // (read only once found)
  triangle = 0;
  for (uint32_t i = 0; i < corners_.size(); ++i) {
    double ti;
    if (!crossed_before(wray, i, t0, t1, found, t, triangle, ti)) continue;
    t = t1 = ti;
    triangle = i;
    found = true;
  }
  return found;
}

bool Mesh::small_any_crossing(const detail::WatertightRay& wray, double t0, double t1) const {
  for (uint32_t i = 0; i < corners_.size(); ++i) {
    double ti;
    if (crossed_before(wray, i, t0, t1, false, 0, 0, ti)) return true;
  }
  return false;
}

namespace detail {

WatertightRay::WatertightRay(const Vec3& origin, const Vec3& d) : WatertightRay(origin, d, Vec3{}) {
  sz = 1.0 / d[kz];
}

WatertightRay::WatertightRay(const Vec3& origin, const Vec3& d, const Vec3& reciprocal) : o(origin) {
  // The largest direction component becomes z; keep the winding by swapping
  // x and y when d[kz] < 0.
  const double ax = std::fabs(d.x), ay = std::fabs(d.y), az = std::fabs(d.z);
  kz = ax > ay ? (ax > az ? 0 : 2) : (ay > az ? 1 : 2);
  kx = (kz + 1) % 3;
  ky = (kx + 1) % 3;
  if (d[kz] < 0) std::swap(kx, ky);
  sx = d[kx] / d[kz];
  sy = d[ky] / d[kz];
  sz = reciprocal[kz];  // 1.0 / d[kz]
  ox = o[kx];
  oy = o[ky];
  oz = o[kz];
}

}  // namespace detail

}  // namespace raycast
