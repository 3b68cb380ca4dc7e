// Polyhedron faces split as OpenSCAD 2021.01 splits them (libtess2's
// monotone rule, then its Delaunay flips): which diagonal a non-planar
// quad gets decides the volume.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <vector>

#include "geometry/openscad_facets.hpp"
#include "geometry/polygon.hpp"

namespace raycast {
namespace {

using Tris = std::vector<std::array<uint32_t, 3>>;

bool has_edge(const Tris& tris, uint32_t a, uint32_t b) {
  for (const auto& t : tris)
    for (int k = 0; k < 3; ++k) {
      const uint32_t p = t[static_cast<size_t>(k)], q = t[static_cast<size_t>((k + 1) % 3)];
      if ((p == a && q == b) || (p == b && q == a)) return true;
    }
  return false;
}

TEST(OpenscadFace, WarpedQuadTakesOpenscadsDiagonal) {
  // The top of tests/data/openscad-compat/polyhedron_nonplanar_top.scad:
  // corner 2 lifted. openscad 2021.01's STL splits it along 1–3 (the
  // (0,10)–(10,0) diagonal), which gives the box 550, not 600.
  const std::vector<Vec3> pts{{0, 0, 5}, {0, 10, 5}, {10, 10, 8}, {10, 0, 5}};
  // Listed as the model lists it (clockwise seen from above: the top of a
  // polyhedron, clockwise seen from outside), from any first point.
  for (const std::vector<uint32_t>& face : {std::vector<uint32_t>{0, 1, 2, 3}, std::vector<uint32_t>{2, 3, 0, 1}}) {
    Tris tris;
    triangulate_face_as_openscad(pts, face, tris);
    ASSERT_EQ(tris.size(), 2u);
    EXPECT_TRUE(has_edge(tris, 1, 3));
    // The winding is the face's: each triangle's normal agrees with it.
    const Vec3 face_normal = cross(pts[face[1]] - pts[face[0]], pts[face[2]] - pts[face[0]]);
    for (const auto& t : tris) EXPECT_GT(dot(cross(pts[t[1]] - pts[t[0]], pts[t[2]] - pts[t[0]]), face_normal), 0);
  }
  // Listed the other way round, libtess2's projection flips its t axis and
  // the sweep takes the other diagonal (libtess2 with the face that way).
  Tris other;
  triangulate_face_as_openscad(pts, std::vector<uint32_t>{3, 2, 1, 0}, other);
  ASSERT_EQ(other.size(), 2u);
  EXPECT_TRUE(has_edge(other, 0, 2));
}

TEST(OpenscadFace, DelaunayFlipsALongDiagonal) {
  // The sweep joins (1, −5) and (1, 5); the opposite angles sum to more
  // than π, so libtess2 flips it to (0, 0)–(2, 0).
  const std::vector<Vec3> pts{{0, 0, 0}, {1, -5, 0}, {2, 0, 0}, {1, 5, 0.5}};
  Tris tris;
  triangulate_face_as_openscad(pts, std::vector<uint32_t>{0, 1, 2, 3}, tris);
  ASSERT_EQ(tris.size(), 2u);
  EXPECT_TRUE(has_edge(tris, 0, 2));
}

TEST(OpenscadFace, CoversRandomPlanarPolygonsExactly) {
  // Planar faces, convex or star-shaped (not monotone in general): the
  // triangles cover the polygon once, so their areas sum to its area.
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> radius(0.3, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 3 + trial % 12;
    std::vector<Vec3> pts;
    for (int i = 0; i < n; ++i) {
      const double a = 2 * 3.141592653589793 * i / n, r = trial % 2 ? 1.0 : radius(rng);
      pts.push_back({r * std::cos(a), r * std::sin(a), 0});
    }
    std::vector<uint32_t> face(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) face[static_cast<size_t>(i)] = static_cast<uint32_t>(i);
    Tris tris;
    triangulate_face_as_openscad(pts, face, tris);
    ASSERT_EQ(tris.size(), static_cast<size_t>(n - 2)) << trial;
    double area = 0, covered = 0;
    for (int i = 0; i < n; ++i) {
      const Vec3 &p = pts[static_cast<size_t>(i)], &q = pts[static_cast<size_t>((i + 1) % n)];
      area += (p.x * q.y - q.x * p.y) / 2;
    }
    for (const auto& t : tris) {
      const double a = cross(pts[t[1]] - pts[t[0]], pts[t[2]] - pts[t[0]]).z / 2;
      EXPECT_GT(a, -1e-12) << trial;  // no triangle folded over
      covered += a;
    }
    EXPECT_NEAR(covered, area, 1e-12) << trial;
  }
}

}  // namespace
}  // namespace raycast
