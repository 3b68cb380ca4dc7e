#include "geometry/mesh.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

namespace raycast {

Mesh::Mesh(std::vector<Vec3> vertices, std::vector<std::array<uint32_t, 3>> triangles,
           std::vector<uint32_t> face_of)
    : vertices_(std::move(vertices)), triangles_(std::move(triangles)), face_of_(std::move(face_of)) {
  for (const Vec3& v : vertices_) bounds_.extend(v);
  // Each edge of a closed surface is shared by an even number of triangles
  // (two, for a manifold); an odd count is a hole in the surface.
  std::map<std::pair<uint32_t, uint32_t>, int> uses;
  for (const auto& t : triangles_)
    for (int e = 0; e < 3; ++e) ++uses[std::minmax(t[e], t[(e + 1) % 3])];
  for (const auto& [edge, count] : uses) boundary_edges_ += (count & 1) != 0;
  build();
}

Vec3 Mesh::triangle_normal(uint32_t triangle) const {
  const auto& t = triangles_[triangle];
  return normalize(cross(vertices_[t[1]] - vertices_[t[0]], vertices_[t[2]] - vertices_[t[0]]));
}

void Mesh::build() {
  // A plain median-split BVH; the SAH builder of the acceleration issue
  // replaces it. Triangles are reordered so leaves are contiguous.
  const size_t n = triangles_.size();
  if (n == 0) return;
  std::vector<Vec3> centroid(n);
  std::vector<Box> tri_box(n);
  for (size_t i = 0; i < n; ++i) {
    Box b;
    for (uint32_t v : triangles_[i]) b.extend(vertices_[v]);
    tri_box[i] = b;
    centroid[i] = b.center();
  }
  std::vector<uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  // Depth-first layout: a node's left child is the next node; nodes are
  // placed when their task is taken, and a right child patches its parent.
  struct Task {
    uint32_t begin, end;
    int64_t parent_of_right;  // -1 for the root and left children
  };
  std::vector<Task> tasks{{0, static_cast<uint32_t>(n), -1}};
  constexpr uint32_t kLeafSize = 4;
  while (!tasks.empty()) {
    const Task task = tasks.back();
    tasks.pop_back();
    const uint32_t index = static_cast<uint32_t>(nodes_.size());
    if (task.parent_of_right >= 0) nodes_[static_cast<size_t>(task.parent_of_right)].first = index;
    Box box, cbox;
    for (uint32_t i = task.begin; i < task.end; ++i) {
      box.extend(tri_box[order[i]]);
      cbox.extend(centroid[order[i]]);
    }
    const Vec3 ext = cbox.size();
    const int axis = ext.x >= ext.y && ext.x >= ext.z ? 0 : (ext.y >= ext.z ? 1 : 2);
    if (task.end - task.begin <= kLeafSize || ext[axis] <= 0) {
      nodes_.push_back({box, task.begin, task.end - task.begin});
      continue;
    }
    nodes_.push_back({box, 0, 0});
    const uint32_t mid = task.begin + (task.end - task.begin) / 2;
    std::nth_element(order.begin() + task.begin, order.begin() + mid, order.begin() + task.end,
                     [&](uint32_t a, uint32_t b) { return centroid[a][axis] < centroid[b][axis]; });
    tasks.push_back({mid, task.end, index});
    tasks.push_back({task.begin, mid, -1});
  }
  std::vector<std::array<uint32_t, 3>> tris(n);
  std::vector<uint32_t> faces(n);
  for (size_t i = 0; i < n; ++i) {
    tris[i] = triangles_[order[i]];
    faces[i] = face_of_[order[i]];
  }
  triangles_ = std::move(tris);
  face_of_ = std::move(faces);
}

namespace detail {

WatertightRay::WatertightRay(const Vec3& origin, const Vec3& d) : o(origin) {
  // The largest direction component becomes z; keep the winding by swapping
  // x and y when d[kz] < 0.
  const double ax = std::fabs(d.x), ay = std::fabs(d.y), az = std::fabs(d.z);
  kz = ax > ay ? (ax > az ? 0 : 2) : (ay > az ? 1 : 2);
  kx = (kz + 1) % 3;
  ky = (kx + 1) % 3;
  if (d[kz] < 0) std::swap(kx, ky);
  sx = d[kx] / d[kz];
  sy = d[ky] / d[kz];
  sz = 1.0 / d[kz];
}

namespace {
// Sign of the edge function P×Q, with the point perturbed by (δ, δ²) when it
// is exactly zero: sign(P.y − Q.y), then sign(Q.x − P.x).
int edge_sign(double e, double px, double py, double qx, double qy) {
  if (e > 0) return 1;
  if (e < 0) return -1;
  if (py != qy) return py > qy ? 1 : -1;
  if (qx != px) return qx > px ? 1 : -1;
  return 0;  // degenerate edge
}
}  // namespace

bool WatertightRay::intersect(const Vec3& a, const Vec3& b, const Vec3& c, double& t) const {
  const Vec3 A = a - o, B = b - o, C = c - o;
  const double Ax = A[kx] - sx * A[kz], Ay = A[ky] - sy * A[kz];
  const double Bx = B[kx] - sx * B[kz], By = B[ky] - sy * B[kz];
  const double Cx = C[kx] - sx * C[kz], Cy = C[ky] - sy * C[kz];
  // Edge functions: U for edge B→C, V for C→A, W for A→B (point at origin).
  const double U = Bx * Cy - By * Cx;
  const double V = Cx * Ay - Cy * Ax;
  const double W = Ax * By - Ay * Bx;
  const int su = edge_sign(U, Bx, By, Cx, Cy);
  const int sv = edge_sign(V, Cx, Cy, Ax, Ay);
  const int sw = edge_sign(W, Ax, Ay, Bx, By);
  if (su == 0 || sv == 0 || sw == 0) return false;
  if (su != sv || sv != sw) return false;
  const double det = U + V + W;
  if (det == 0) return false;
  const double T = U * (sz * A[kz]) + V * (sz * B[kz]) + W * (sz * C[kz]);
  t = T / det;
  return std::isfinite(t);
}

}  // namespace detail

}  // namespace raycast
