// linear_extrude and rotate_extrude at their limits (issue 23): scale 0 in
// one or both axes (an apex, a ridge), several slices, tiny heights, a
// partial sweep, a profile on the axis. Every mesh must be closed the strict
// way (each edge in exactly two triangles, once each way round) and hold the
// analytic volume.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>
#include <utility>

#include "geometry/openscad_facets.hpp"

namespace raycast {
namespace {

using Loops = std::vector<std::vector<Vec2>>;

// Each directed edge once, and its reverse once: an oriented 2-manifold
// with no open edge (Mesh::boundary_edges only asks for an even count).
void expect_watertight(const MeshData& m) {
  ASSERT_FALSE(m.triangles.empty());
  std::map<std::pair<uint32_t, uint32_t>, int> directed;
  for (const auto& t : m.triangles) {
    EXPECT_TRUE(t[0] != t[1] && t[1] != t[2] && t[2] != t[0]) << "a collapsed triangle";
    for (int k = 0; k < 3; ++k) ++directed[{t[static_cast<size_t>(k)], t[static_cast<size_t>((k + 1) % 3)]}];
  }
  int open = 0, repeated = 0;
  for (const auto& [edge, count] : directed) {
    if (count != 1) ++repeated;
    const auto back = directed.find({edge.second, edge.first});
    if (back == directed.end() || back->second != 1) ++open;
  }
  EXPECT_EQ(open, 0) << "edges without exactly one opposite twin";
  EXPECT_EQ(repeated, 0) << "directed edges used twice (inconsistent winding)";
}

std::vector<Vec2> centred_square(double side) {
  const double h = side / 2;
  return {{-h, -h}, {h, -h}, {h, h}, {-h, h}};
}

double area(const std::vector<Vec2>& loop) {
  double a = 0;
  for (size_t i = 0; i < loop.size(); ++i) {
    const Vec2 &p = loop[i], &q = loop[(i + 1) % loop.size()];
    a += p.x * q.y - q.x * p.y;
  }
  return a / 2;
}

TEST(ExtrusionLimits, ScaleZeroEndsInAnApex) {
  // A pyramid: area · h / 3, whatever the outline, off centre or not.
  for (const auto& loop : {centred_square(4), openscad_circle(3, 16),
                           std::vector<Vec2>{{2, 1}, {5, 1}, {5, 4}, {2, 4}},
                           std::vector<Vec2>{{0, 0}, {5, 0}, {4, 3}, {1, 4}}}) {
    for (const bool center : {false, true}) {
      const MeshData m = openscad_linear_extrude_mesh({loop}, 6, center, {0, 0}, 1);
      expect_watertight(m);
      EXPECT_NEAR(mesh_volume(m), area(loop) * 6 / 3, 1e-12 * area(loop) * 6);
    }
  }
}

TEST(ExtrusionLimits, ScaleZeroInOneAxisEndsInARidge) {
  // The cross-section shrinks linearly in one axis: area · h / 2 — where
  // the side faces stay planar (a rectangle: edges along the axes). A
  // general quadrilateral's sides twist, and OpenSCAD's mesh of one slice
  // cuts each side into two triangles, whose volume is not the ruled one
  // (the corpus compares that case with openscad's own STL).
  for (const Vec2 scale : {Vec2{0, 1}, Vec2{1, 0}}) {
    for (const auto& loop : {centred_square(4), std::vector<Vec2>{{2, 1}, {5, 1}, {5, 4}, {2, 4}}}) {
      const MeshData m = openscad_linear_extrude_mesh({loop}, 4, false, scale, 1);
      expect_watertight(m);
      EXPECT_NEAR(mesh_volume(m), area(loop) * 4 / 2, 1e-12 * area(loop) * 4);
    }
  }
}

TEST(ExtrusionLimits, SlicesToAnApexOrARidge) {
  // With slices the solid is the same ruled surface sampled: for a scale
  // (sx, sy) the section at t is area · (1 − (1 − sx)t)(1 − (1 − sy)t),
  // whose integral the slices' frusta reproduce only where the scale is
  // uniform in x and y; a non-uniform one bends the sides and its volume
  // approaches ∫ from below as slices grow. Closed either way.
  const std::vector<Vec2> sq = centred_square(3);
  for (const int slices : {1, 2, 7, 50}) {
    const MeshData apex = openscad_linear_extrude_mesh({sq}, 5, false, {0, 0}, slices);
    expect_watertight(apex);
    EXPECT_NEAR(mesh_volume(apex), 9 * 5 / 3.0, 1e-11);
    const MeshData ridge = openscad_linear_extrude_mesh({sq}, 5, false, {0, 1.5}, slices);
    expect_watertight(ridge);
    // ∫0^1 (1 − t)(1 + 0.5t) dt = 1/2 + 0.5/2 − 0.5/3
    const double smooth = 9 * 5 * (0.5 + 0.25 - 0.5 / 3);
    EXPECT_NEAR(mesh_volume(ridge), smooth, smooth * 0.2 / slices) << slices;
  }
}

TEST(ExtrusionLimits, AHoleToAnApexStaysClosed) {
  // An outline with a hole tapered to one point: both shells closed, the
  // hole's inward; the volume is (outline − hole) · h / 3.
  const Loops loops{centred_square(10), centred_square(4)};
  const MeshData m = openscad_linear_extrude_mesh(loops, 3, false, {0, 0}, 1);
  expect_watertight(m);
  EXPECT_NEAR(mesh_volume(m), (100 - 16) * 3 / 3.0, 1e-10);
}

TEST(ExtrusionLimits, TinyHeights) {
  for (const double h : {1e-3, 1e-6, 1e-9}) {
    const MeshData m = openscad_linear_extrude_mesh({centred_square(10)}, h, false, {1, 1}, 1);
    expect_watertight(m);
    EXPECT_NEAR(mesh_volume(m), 100 * h, 1e-12 * 100 * h);
    const MeshData apex = openscad_linear_extrude_mesh({centred_square(10)}, h, true, {0, 0}, 1);
    expect_watertight(apex);
    EXPECT_NEAR(mesh_volume(apex), 100 * h / 3, 1e-9 * 100 * h);
  }
}

TEST(ExtrusionLimits, RotateExtrudeSweepsAndTheAxis) {
  // Pappus on the polygon: volume = area · 2π·x̄ · angle/360 for the exact
  // solid; the faceted one with n sides is the same with 2π replaced by
  // n·sin(2π/n) per full turn (each wedge a prism over the chord), i.e.
  // angle/360 · n · sin(2π·(angle/360)/n)... checked as a ratio per side.
  const std::vector<Vec2> touching{{0, 0}, {4, 0}, {4, 6}, {0, 6}};  // on the axis
  const std::vector<Vec2> apart{{3, 0}, {5, 0}, {5, 4}, {3, 4}};
  for (const auto& loop : {touching, apart}) {
    double cx = 0;  // the centroid's x: ∫x dA / A for the rectangle
    cx = (loop[0].x + loop[1].x) / 2;
    for (const double angle : {360.0, 90.0, 270.0, -120.0, 1.0}) {
      for (const int n : {3, 16, 40}) {
        const MeshData m = openscad_rotate_extrude_mesh({loop}, angle, n);
        expect_watertight(m);
        const double wedge = std::fabs(angle) / n * std::numbers::pi / 180;
        const double expected = area(loop) * cx * n * std::sin(wedge);
        EXPECT_NEAR(mesh_volume(m), expected, 1e-10 * expected) << angle << " " << n;
      }
    }
  }
}

}  // namespace
}  // namespace raycast
