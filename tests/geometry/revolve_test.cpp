// The solid of revolution (PrimitiveType::kRevolve) against analytic truths,
// against the cylinder/cone primitive and CSG of cylinders span for span,
// and against brute-force point classification along random rays.
#include "geometry/primitives/revolve_profile.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>

#include "csg/csg_tree.hpp"
#include "geometry/primitive.hpp"
#include "render/texture.hpp"
#include "support/point_classifier.hpp"

namespace raycast {
namespace {

using Loops = std::vector<std::vector<ProfilePoint>>;

// Primitives in one tree, with their transforms, nudges and boxes set as
// the scene builder sets them.
struct Rig {
  CsgTree tree;

  uint32_t add(Primitive prim, const Mat4& world_from_local = Mat4::identity()) {
    prim.xf.world_from_local = world_from_local;
    prim.xf.local_from_world = *world_from_local.inverse();
    prim.nudge = prim.xf.local_from_world.direction(kWorldNudge);
    prim.world_box = transform_box(world_from_local, prim.local_box);
    tree.primitives.push_back(prim);
    return static_cast<uint32_t>(tree.primitives.size() - 1);
  }
  uint32_t revolve(const Loops& loops, const Mat4& m = Mat4::identity()) {
    return add(make_revolve_primitive(tree, RevolveProfile::from_loops(loops)), m);
  }
  // kCylinder: z in [0, h], radii r1 (bottom) and r2 (top).
  uint32_t cylinder(double h, double r1, double r2, const Mat4& m = Mat4::identity()) {
    Primitive p;
    p.type = PrimitiveType::kCylinder;
    p.params.cylinder = {h, r1, r2};
    const double r = std::max(r1, r2);
    p.local_box = {{-r, -r, 0}, {r, r, h}};
    return add(p, m);
  }
  SpanList spans(uint32_t id, const Vec3& o, const Vec3& d, double t0 = 0, double t1 = kInf) const {
    SpanList out;
    intersect_primitive(tree.primitives[id], id, tree.shapes(), o, d, t0, t1, tolerance_for_ray(o, d), out);
    return out;
  }
  bool contains(uint32_t id, const Vec3& world) const {
    const Primitive& p = tree.primitives[id];
    return primitive_contains_local(p, tree.shapes(), p.xf.local_from_world.point(world));
  }
  Vec3 normal(const SurfaceRef& ref, const Vec3& world) const {
    return primitive_normal(tree.primitives[ref.primitive], tree.shapes(), ref.face, world);
  }
};

Loops rectangle(double r0, double r1, double z0, double z1) {
  return {{{r0, z0}, {r1, z0}, {r1, z1}, {r0, z1}}};
}

// A random star-shaped polygon around (cr, cz), radii in [0.3, 1] of `size`.
std::vector<ProfilePoint> star(std::mt19937_64& rng, double cr, double cz, double size, int n) {
  std::uniform_real_distribution<double> u(0.3, 1.0);
  std::vector<ProfilePoint> pts;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * std::numbers::pi * i / n, s = size * u(rng);
    pts.push_back({cr + s * std::cos(a), cz + s * std::sin(a)});
  }
  return pts;
}

struct RandomRay {
  Vec3 o, d;
};

RandomRay random_ray(std::mt19937_64& rng, double reach = 6, double target = 3) {
  std::uniform_real_distribution<double> u(-1, 1);
  const Vec3 o{reach * u(rng), reach * u(rng), reach * u(rng)};
  const Vec3 t{target * u(rng), target * u(rng), target * u(rng)};
  return {o, t - o};
}

// The same spans (ends within a relative tol, the same ends surfaces or not).
void expect_same_spans(const SpanList& a, const SpanList& b, double tol, const RandomRay& ray) {
  ASSERT_EQ(a.size(), b.size()) << "ray o=(" << ray.o.x << ", " << ray.o.y << ", " << ray.o.z << ") d=("
                                << ray.d.x << ", " << ray.d.y << ", " << ray.d.z << ")";
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_NEAR(a[i].t_in, b[i].t_in, tol * (1 + std::fabs(b[i].t_in)));
    EXPECT_NEAR(a[i].t_out, b[i].t_out, tol * (1 + std::fabs(b[i].t_out)));
    EXPECT_EQ(a[i].in.is_surface(), b[i].in.is_surface());
    EXPECT_EQ(a[i].out.is_surface(), b[i].out.is_surface());
  }
}

// Every sample along the ray away from the span ends agrees with the
// primitive's inside test.
void expect_spans_match_points(const Rig& rig, uint32_t id, const RandomRay& ray, const SpanList& spans,
                               double t_hi) {
  constexpr int kSamples = 301;
  for (int i = 0; i < kSamples; ++i) {
    const double t = t_hi * (i + 0.5) / kSamples;
    bool near = false, in = false;
    for (const Span& s : spans) {
      near |= std::fabs(t - s.t_in) < 1e-7 * t_hi || std::fabs(t - s.t_out) < 1e-7 * t_hi;
      in |= t > s.t_in && t < s.t_out;
    }
    if (near) continue;
    ASSERT_EQ(in, rig.contains(id, ray.o + t * ray.d))
        << "t = " << t << " o=(" << ray.o.x << ", " << ray.o.y << ", " << ray.o.z << ") d=(" << ray.d.x
        << ", " << ray.d.y << ", " << ray.d.z << ")";
  }
}

// Volume by casting parallel rays along `axis` over a grid covering the box.
double cast_volume(const Rig& rig, uint32_t id, int axis, int n) {
  const Box b = rig.tree.primitives[id].world_box;
  const int u = (axis + 1) % 3, v = (axis + 2) % 3;
  const double du = (b.hi[u] - b.lo[u]) / n, dv = (b.hi[v] - b.lo[v]) / n;
  double total = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      Vec3 o, d;
      o[axis] = b.lo[axis] - 1;
      o[u] = b.lo[u] + (i + 0.5) * du;
      o[v] = b.lo[v] + (j + 0.5) * dv;
      d[axis] = 1;
      for (const Span& s : rig.spans(id, o, d)) total += s.t_out - s.t_in;
    }
  return total * du * dv;
}

TEST(Revolve, NamesAndFaces) {
  EXPECT_EQ(primitive_type_name(PrimitiveType::kRevolve), "revolve");
  EXPECT_EQ(face_name(PrimitiveType::kRevolve, 3), "edge 3");
}

TEST(Revolve, ProfileValidation) {
  EXPECT_EQ(RevolveProfile::check(rectangle(1, 2, 0, 3)), "");
  EXPECT_NE(RevolveProfile::check({}), "");
  EXPECT_NE(RevolveProfile::check({{{1, 0}, {2, 0}}}).find("at least 3"), std::string::npos);
  EXPECT_NE(RevolveProfile::check({{{1, 0}, {-2, 0}, {1, 1}}}).find("< 0"), std::string::npos);
  EXPECT_NE(RevolveProfile::check({{{1, 0}, {NAN, 0}, {1, 1}}}).find("finite"), std::string::npos);
  EXPECT_NE(RevolveProfile::check({{{1, 0}, {2, INFINITY}, {1, 1}}}).find("finite"), std::string::npos);
  // No area: collinear points, points on the axis, a loop doubled (even-odd cancels it).
  EXPECT_NE(RevolveProfile::check({{{1, 0}, {2, 1}, {3, 2}}}).find("no area"), std::string::npos);
  EXPECT_NE(RevolveProfile::check({{{0, 0}, {0, 1}, {0, 2}}}).find("no area"), std::string::npos);
  EXPECT_NE(RevolveProfile::check({rectangle(1, 2, 0, 1)[0], rectangle(1, 2, 0, 1)[0]}).find("no area"),
            std::string::npos);
  EXPECT_NE(RevolveProfile::check({{{1, 0}, {1, 0}, {1, 0}}}).find("no area"), std::string::npos);
  std::vector<ProfilePoint> many;
  for (size_t i = 0; i <= kMaxRevolveEdges; ++i) {
    const double a = 2 * std::numbers::pi * static_cast<double>(i) / (kMaxRevolveEdges + 1);
    many.push_back({2 + std::cos(a), std::sin(a)});
  }
  EXPECT_NE(RevolveProfile::check({many}).find("at most"), std::string::npos);
  many.pop_back();
  EXPECT_EQ(RevolveProfile::check({many}), "");
  EXPECT_THROW(RevolveProfile::from_loops({{{1, 0}, {2, 0}}}), std::invalid_argument);
  // Repeated points are dropped; -0 is r = 0.
  const RevolveProfile p = RevolveProfile::from_loops({{{-0.0, 0}, {1, 0}, {1, 0}, {1, 1}, {-0.0, 0}}});
  EXPECT_EQ(p.edges.size(), 3u);
  EXPECT_NEAR(p.area, 0.5, 1e-15);
  EXPECT_NEAR(p.volume, 2 * std::numbers::pi * 0.5 * (2.0 / 3), 1e-14);  // Pappus, centroid r = 2/3
}

TEST(Revolve, SlabIndexGivesTheSameAnswersAsScanningEveryEdge) {
  std::mt19937_64 rng(37);
  std::uniform_real_distribution<double> u(0, 1);
  for (int k = 0; k < 6; ++k) {
    const RevolveProfile with =
        RevolveProfile::from_loops({star(rng, 1.5, 0, 1.2, 9 + 5 * k), star(rng, 1.6, 0.1, 0.9, 7)});
    RevolveProfile without = with;
    without.slab_z.clear();
    without.slab_first.clear();
    without.slab_edges.clear();
    for (int i = 0; i < 20000; ++i) {
      // Vertex heights and radii often, to exercise the half-open ties.
      const RevolveEdge& e = with.edges[static_cast<size_t>(i) % with.edges.size()];
      const double r = i % 3 == 0 ? e.r0 : 3 * u(rng), z = i % 2 == 0 ? e.z0 : 3 * u(rng) - 1.5;
      for (const int sr : {1, -1})
        for (const int sz : {1, -1}) ASSERT_EQ(with.contains(r, z, sr, sz), without.contains(r, z, sr, sz));
    }
  }
}

TEST(Revolve, TubeThroughTheAxis) {
  Rig rig;
  // Edges: 0 bottom (annulus), 1 outer cylinder, 2 top, 3 inner cylinder.
  const uint32_t id = rig.revolve(rectangle(1, 2, 0, 3));
  const SpanList s = rig.spans(id, {-10, 0, 1.5}, {1, 0, 0});
  ASSERT_EQ(s.size(), 2u);
  EXPECT_DOUBLE_EQ(s[0].t_in, 8);
  EXPECT_DOUBLE_EQ(s[0].t_out, 9);
  EXPECT_DOUBLE_EQ(s[1].t_in, 11);
  EXPECT_DOUBLE_EQ(s[1].t_out, 12);
  EXPECT_EQ(s[0].in.face, 1u);
  EXPECT_EQ(s[0].out.face, 3u);
  EXPECT_EQ(s[1].in.face, 3u);
  EXPECT_EQ(s[1].out.face, 1u);
  // Outward normals: away from the axis on the outer wall, towards it on the inner.
  const Vec3 n0 = rig.normal(s[0].in, {-2, 0, 1.5}), n1 = rig.normal(s[0].out, {-1, 0, 1.5});
  EXPECT_NEAR(n0.x, -1, 1e-15);
  EXPECT_NEAR(n1.x, 1, 1e-15);
  // Down through the wall: the top and bottom annuli.
  const SpanList w = rig.spans(id, {1.5, 0, 10}, {0, 0, -1});
  ASSERT_EQ(w.size(), 1u);
  EXPECT_DOUBLE_EQ(w[0].t_in, 7);
  EXPECT_DOUBLE_EQ(w[0].t_out, 10);
  EXPECT_EQ(w[0].in.face, 2u);
  EXPECT_EQ(w[0].out.face, 0u);
  EXPECT_NEAR(rig.normal(w[0].in, {1.5, 0, 3}).z, 1, 0);
  EXPECT_NEAR(rig.normal(w[0].out, {1.5, 0, 0}).z, -1, 0);
  // Along the axis: in the hole all the way.
  EXPECT_TRUE(rig.spans(id, {0, 0, -10}, {0, 0, 1}).empty());
  // Started inside the wall: no surface at the start.
  const SpanList in = rig.spans(id, {1.5, 0, 1}, {1, 0, 0});
  ASSERT_EQ(in.size(), 1u);
  EXPECT_FALSE(in[0].in.is_surface());
  EXPECT_DOUBLE_EQ(in[0].t_out, 0.5);
}

TEST(Revolve, TubeVolumeByParallelRays) {
  Rig rig;
  const uint32_t id = rig.revolve(rectangle(1, 2, 0, 3));
  const double truth = std::numbers::pi * (4 - 1) * 3;
  EXPECT_NEAR(rig.tree.profiles[0].volume, truth, 1e-12);
  EXPECT_NEAR(cast_volume(rig, id, 2, 300), truth, 2e-3 * truth);  // along the axis
  EXPECT_NEAR(cast_volume(rig, id, 0, 300), truth, 2e-3 * truth);  // across it
}

TEST(Revolve, TriangleIsTheConePrimitive) {
  Rig rig;
  const Mat4 m = Mat4::translate({0.3, -0.2, 0.1}) * Mat4::rotate_xyz({20, 35, -10});
  const uint32_t rev = rig.revolve({{{0, 0}, {2, 0}, {0, 3}}}, m);
  const uint32_t cone = rig.cylinder(3, 2, 0, m);
  const uint32_t rev2 = rig.revolve({{{0, 0}, {1.5, 3}, {0, 3}}}, m);  // inverted cone
  const uint32_t cone2 = rig.cylinder(3, 0, 1.5, m);
  const uint32_t rev3 = rig.revolve({{{0, 0}, {1, 0}, {2, 3}, {0, 3}}}, m);  // frustum
  const uint32_t cone3 = rig.cylinder(3, 1, 2, m);
  std::mt19937_64 rng(7);
  for (int i = 0; i < 3000; ++i) {
    const RandomRay r = random_ray(rng);
    expect_same_spans(rig.spans(rev, r.o, r.d), rig.spans(cone, r.o, r.d), 1e-9, r);
    expect_same_spans(rig.spans(rev2, r.o, r.d), rig.spans(cone2, r.o, r.d), 1e-9, r);
    expect_same_spans(rig.spans(rev3, r.o, r.d), rig.spans(cone3, r.o, r.d), 1e-9, r);
    if (::testing::Test::HasFailure()) return;
  }
}

TEST(Revolve, OffsetSquareIsADifferenceOfCylinders) {
  Rig rig;
  const Mat4 m = Mat4::rotate_xyz({-30, 10, 50}) * Mat4::scale({1, 1, 2});
  const uint32_t rev = rig.revolve(rectangle(1, 2, 0, 1), m);
  const uint32_t outer = rig.cylinder(1, 2, 2, m), inner = rig.cylinder(1, 1, 1, m);
  std::mt19937_64 rng(11);
  SpanList diff;
  for (int i = 0; i < 3000; ++i) {
    const RandomRay r = random_ray(rng);
    combine(SetOp::kDifference, rig.spans(outer, r.o, r.d), rig.spans(inner, r.o, r.d),
            tolerance_for_ray(r.o, r.d), diff);
    expect_same_spans(rig.spans(rev, r.o, r.d), diff, 1e-9, r);
    if (::testing::Test::HasFailure()) return;
  }
}

TEST(Revolve, HoleByEvenOddIsACsgDifference) {
  // Outer r in [0.5, 3], z in [0, 2] with the hole r in [1, 2], z in [0.5, 1.5]:
  // (A − B) − (C − D) with A, B, C, D cylinders.
  Rig rig;
  const uint32_t rev = rig.revolve({rectangle(0.5, 3, 0, 2)[0], rectangle(1, 2, 0.5, 1.5)[0]});
  const Mat4 up = Mat4::translate({0, 0, 0.5});
  const uint32_t a = rig.cylinder(2, 3, 3), b = rig.cylinder(2, 0.5, 0.5), c = rig.cylinder(1, 2, 2, up),
                 d = rig.cylinder(1, 1, 1, up);
  std::mt19937_64 rng(13);
  SpanList ab, cd, want;
  for (int i = 0; i < 3000; ++i) {
    const RandomRay r = random_ray(rng);
    const SpanTolerance tol = tolerance_for_ray(r.o, r.d);
    combine(SetOp::kDifference, rig.spans(a, r.o, r.d), rig.spans(b, r.o, r.d), tol, ab);
    combine(SetOp::kDifference, rig.spans(c, r.o, r.d), rig.spans(d, r.o, r.d), tol, cd);
    combine(SetOp::kDifference, ab, cd, tol, want);
    expect_same_spans(rig.spans(rev, r.o, r.d), want, 1e-9, r);
    if (::testing::Test::HasFailure()) return;
  }
  // The hole's walls face into the hole.
  const SpanList s = rig.spans(rev, {-10, 0, 1}, {1, 0, 0});
  ASSERT_EQ(s.size(), 4u);  // [-3, -2], [-1, -0.5], [0.5, 1], [2, 3]
  EXPECT_DOUBLE_EQ(s[0].t_out, 8);
  EXPECT_NEAR(rig.normal(s[0].out, {-2, 0, 1}).x, 1, 1e-15);
  EXPECT_NEAR(rig.normal(s[1].in, {-1, 0, 1}).x, -1, 1e-15);
}

TEST(Revolve, RandomProfilesAgainstPointClassification) {
  std::mt19937_64 rng(17);
  for (int k = 0; k < 12; ++k) {
    Rig rig;
    // A star with a star-shaped hole (even-odd), one touching the axis, a
    // big one (more breakpoints than the stack buffer), overlapping loops.
    Loops loops;
    if (k % 4 == 0) {
      loops = {star(rng, 1.5, 0, 1.2, 9), star(rng, 1.5, 0, 0.25, 5)};
    } else if (k % 4 == 1) {
      auto s = star(rng, 1.0, 0, 1.0, 11);
      for (auto& p : s) p.r = std::max(p.r, 0.0);
      loops = {s};
    } else if (k % 4 == 2) {
      loops = {star(rng, 1.6, 0.2, 1.3, 200)};
    } else {
      loops = {star(rng, 1.2, 0, 1, 7), star(rng, 1.8, 0.5, 1, 6)};
    }
    const Mat4 m = Mat4::rotate_xyz({17.0 * k, 40, -5.0 * k});
    const uint32_t id = rig.revolve(loops, m);
    for (int i = 0; i < 400; ++i) {
      const RandomRay r = random_ray(rng);
      const SpanList s = rig.spans(id, r.o, r.d);
      expect_spans_match_points(rig, id, r, s, 3);
      if (::testing::Test::HasFailure()) return;
    }
  }
}

TEST(Revolve, CrossingsDoNotDependOnTheRange) {
  Rig rig;
  std::mt19937_64 rng(19);
  const uint32_t id =
      rig.revolve({star(rng, 1.5, 0, 1.2, 9), star(rng, 1.5, 0, 0.3, 5)}, Mat4::rotate_xyz({10, 20, 30}));
  SpanList scratch;
  for (int i = 0; i < 2000; ++i) {
    const RandomRay r = random_ray(rng);
    const SpanList all = rig.spans(id, r.o, r.d);
    if (all.empty()) continue;
    const Span& f = all.front();
    // A range ending just past the first entry, or starting just before an exit.
    const SpanList head = rig.spans(id, r.o, r.d, 0, f.t_in + 1e-6);
    if (f.in.is_surface()) {
      ASSERT_FALSE(head.empty());
      EXPECT_EQ(head.front().t_in, f.t_in);
    }
    const SpanList tail = rig.spans(id, r.o, r.d, f.t_out - 1e-6, kInf);
    ASSERT_FALSE(tail.empty());
    EXPECT_EQ(tail.front().t_out, f.t_out);
    Span first;
    ASSERT_TRUE(first_span(rig.tree.primitives[id], id, rig.tree.shapes(), r.o, r.d, 0, kInf,
                           tolerance_for_ray(r.o, r.d), scratch, first));
    EXPECT_EQ(first.t_in, f.t_in);
    EXPECT_EQ(first.t_out, f.t_out);
  }
}

TEST(Revolve, RayThroughVertexCircles) {
  Rig rig;
  const uint32_t id = rig.revolve(rectangle(1, 2, 0, 3));
  // Through the outer top corner (2, 3) at t = 1, the inner wall at t = 2,
  // the axis, and the inner bottom corner (1, 0) at t = 4.
  const SpanList s = rig.spans(id, {3, 0, 4}, {-1, 0, -1});
  ASSERT_EQ(s.size(), 1u);
  EXPECT_DOUBLE_EQ(s[0].t_in, 1);
  EXPECT_DOUBLE_EQ(s[0].t_out, 2);
  EXPECT_TRUE(s[0].in.is_surface());
  EXPECT_TRUE(s[0].out.is_surface());
  // Through a diamond's vertex circles (2, 1), (1, 2): the vertex heights.
  const uint32_t dia = rig.revolve({{{1, 0}, {2, 1}, {1, 2}, {0.5, 1}}});
  const SpanList v = rig.spans(dia, {0, 2, 1}, {0, -1, 0});  // at the height of two vertices
  ASSERT_EQ(v.size(), 2u);
  EXPECT_DOUBLE_EQ(v[0].t_in, 0);
  EXPECT_DOUBLE_EQ(v[0].t_out, 1.5);
  EXPECT_DOUBLE_EQ(v[1].t_in, 2.5);
  EXPECT_DOUBLE_EQ(v[1].t_out, 4);
  // Grazing the outer vertex circle r = 2 at z = 1: touches, no span.
  EXPECT_TRUE(rig.spans(dia, {-5, 2, 1}, {1, 0, 0}).empty());
  // Through the top vertex (1, 2) vertically: only the point.
  EXPECT_TRUE(rig.spans(dia, {1, 0, 5}, {0, 0, -1}).size() <= 1);
}

TEST(Revolve, TangentToAFrustum) {
  Rig rig;
  const uint32_t id = rig.revolve({{{0, 0}, {2, 0}, {0, 2}}});  // 45° cone: r = 2 − z
  // Horizontal at z = 1 touching the circle r = 1.
  EXPECT_TRUE(rig.spans(id, {-5, 1, 1}, {1, 0, 0}).empty());
  const double y = 1 - 1e-8;
  const SpanList s = rig.spans(id, {-5, y, 1}, {1, 0, 0});
  ASSERT_EQ(s.size(), 1u);
  EXPECT_NEAR(s[0].t_out - s[0].t_in, 2 * std::sqrt(1 - y * y), 1e-10);
  EXPECT_TRUE(rig.spans(id, {-5, 1 + 1e-12, 1}, {1, 0, 0}).empty());
  // A line in the cone's surface (a generator) from the rim to the tip:
  // either answer, but no more than that segment.
  const SpanList g = rig.spans(id, {2, 0, 0}, {-1, 0, 1});
  ASSERT_LE(g.size(), 1u);
  if (!g.empty()) {
    EXPECT_GE(g[0].t_in, 0);
    EXPECT_LE(g[0].t_out, 2 + 1e-12);
  }
}

TEST(Revolve, RayInAnAnnulusPlaneFollowsTheNudge) {
  // A solid cylinder as a revolve and as kCylinder: a ray in a cap plane is
  // decided by the nudge, the same way for both, and for either sign.
  for (const double sign : {1.0, -1.0}) {
    Rig rig;
    const Mat4 m = Mat4::scale({1, 1, sign});  // flips the local nudge's z
    const uint32_t rev = rig.revolve(rectangle(0, 2, 0, 3), m);
    const uint32_t cyl = rig.cylinder(3, 2, 2, m);
    const uint32_t tube = rig.revolve(rectangle(1, 2, 0, 3), m);
    for (const double z : {0.0, 3.0}) {
      const Vec3 o{-5, 0.5, sign * z}, d{1, 0, 0};
      const SpanList a = rig.spans(rev, o, d), b = rig.spans(cyl, o, d);
      ASSERT_EQ(a.size(), b.size()) << "z " << z << " sign " << sign;
      for (size_t i = 0; i < a.size(); ++i) {
        EXPECT_NEAR(a[i].t_in, b[i].t_in, 1e-12);
        EXPECT_NEAR(a[i].t_out, b[i].t_out, 1e-12);
      }
      // Inside just above z = 0 and just below z = 3: the nudge's z decides.
      const double nz = rig.tree.primitives[rev].nudge.z;
      const bool inside = z == 0 ? nz > 0 : nz < 0;
      EXPECT_EQ(!a.empty(), inside);
      EXPECT_EQ(rig.spans(tube, o, d).size(), inside ? 2u : 0u);
    }
  }
  // Two tubes stacked on z = 1: a ray in the shared plane is in exactly one.
  Rig rig;
  const uint32_t lower = rig.revolve(rectangle(1, 2, 0, 1)), upper = rig.revolve(rectangle(1, 2, 1, 2));
  const Vec3 o{-5, 0.3, 1}, d{1, 0, 0};
  EXPECT_NE(rig.spans(lower, o, d).empty(), rig.spans(upper, o, d).empty());
}

TEST(Revolve, RayOnACylinderWallFollowsTheNudge) {
  // Two tubes meeting at r = 1: a vertical ray on the shared wall is in
  // exactly one of them.
  Rig rig;
  const uint32_t in = rig.revolve(rectangle(0.5, 1, 0, 1)), out = rig.revolve(rectangle(1, 2, 0, 1));
  for (const Vec3 o : {Vec3{1, 0, -3}, Vec3{0, 1, -3}, Vec3{-1, 0, -3}, Vec3{0, -1, -3}}) {
    const bool a = !rig.spans(in, o, {0, 0, 1}).empty(), b = !rig.spans(out, o, {0, 0, 1}).empty();
    EXPECT_NE(a, b) << o.x << " " << o.y;
  }
}

// Found by fuzz_revolve: rays within an ulp of lying in a face, as the
// transform to the local frame leaves them.
Mat4 rows(const std::array<std::array<double, 4>, 3>& m) {
  Mat4 r;
  r.m = m;
  return r;
}

TEST(Revolve, RayLeavingAFacePlaneByAnUlp) {
  // Locally in the bottom plane z = -2 but for d.z = -1.4e-17: every
  // computed point of the stretch beyond the box has z = -2 exactly, and
  // the nudge alone would call it inside; the true side decides.
  Rig rig;
  const Mat4 m = rows({{{0.49999999999999978, 0.85355339059327384, 0.14644660940672655, 0},
                        {-0.5, 0.14644660940672577, 0.85355339059327384, 0},
                        {0.70710678118654768, -0.5, 0.49999999999999978, 0}}});
  const uint32_t id =
      rig.revolve({{{0, 0.75}, {2.75, -2}, {0, -2}},
                   {{2.25, 0.75}, {0.5, 0.75}, {3.25, 1.5}, {0, 0}, {0, -2}, {2, -2}, {0, -2}, {3.75, 1.75}}},
                  m);
  const Vec3 o{-1.2234611748463289, -1.4640388251536716, -1.1423859120657511},
      d{0.68972086912079611, -0.064720869120796387, -0.091529130879203835};
  for (const Span& s : rig.spans(id, o, d)) {
    EXPECT_TRUE(s.in.is_surface() || s.t_in == 0);
    EXPECT_TRUE(s.out.is_surface());
  }
}

TEST(Revolve, RayGrazingAWallAlongItsLength) {
  // Nearly vertical on the wall r = 1.25 (an ulp of drift per unit): the
  // wall's crossing is ill-conditioned and the pieces' points round onto
  // the wall. The spans must not move with the range asked.
  Rig rig;
  const Mat4 m = rows({{{0.88639029475361331, 0.37993103010750429, 0.2645083320579017, 0},
                        {0, 0.57136793428592014, -0.8206940256087164, 0},
                        {-0.46293870584193164, 0.72745521926183965, 0.50645499168445995, 0}}});
  const uint32_t id = rig.revolve({{{1.25, -0.75}, {1.25, -2}, {0, -2}}}, m);
  const Vec3 o{-0.3633397286300617, 4.5651105174484847, -3.3958292735472231},
      d{0.2645083320579017, -0.8206940256087164, 0.50645499168445995};
  const SpanList all = rig.spans(id, o, d);
  ASSERT_FALSE(all.empty());
  for (const double cut : {3.9, 4.1875, 4.5}) {
    const SpanList head = rig.spans(id, o, d, 0, cut), tail = rig.spans(id, o, d, cut, kInf);
    for (const Span& s : all) {
      if (s.t_in < cut) {
        ASSERT_FALSE(head.empty()) << cut;
        EXPECT_EQ(head.front().t_in, s.t_in) << cut;
      }
      if (s.t_out > cut) {
        ASSERT_FALSE(tail.empty()) << cut;
        EXPECT_EQ(tail.back().t_out, s.t_out) << cut;
      }
    }
  }
  // Drifting out through the side of the box (r = 2.5) while on the wall:
  // the exit is a surface, not the box's end.
  Rig rig2;
  const Mat4 m2 = rows({{{0.38792583151432886, 0.65908201406825506, -0.64430151945781478, 0},
                         {0, -0.69904317603307076, -0.71507946274634204, 0},
                         {-0.9216905930104291, 0.27739779518469426, -0.27117690532704636, 0}}});
  const uint32_t id2 = rig2.revolve({{{0, 0.5}, {2.5, 0.5}, {2.5, -1.75}, {0, -2}, {2.5, 0.5}}}, m2);
  const SpanList s = rig2.spans(id2, {6.1242267344483405, 5.7206357019707363, -0.1348112399097019},
                                {-0.64430151945781478, -0.71507946274634204, -0.27117690532704636});
  ASSERT_FALSE(s.empty());
  for (const Span& sp : s) EXPECT_TRUE(sp.in.is_surface() && sp.out.is_surface());
}

TEST(Revolve, AlongTheAxis) {
  Rig rig;
  const uint32_t cyl = rig.revolve(rectangle(0, 2, 0, 3));
  const uint32_t cone = rig.revolve({{{0, 0}, {2, 0}, {0, 2}}});
  const uint32_t tip_down = rig.revolve({{{0, 0}, {2, 2}, {0, 2}}});
  std::vector<ProfilePoint> half;  // a polygonal ball of radius 1, both ends on the axis
  for (int i = 0; i <= 64; ++i) {
    const double a = std::numbers::pi * (i / 64.0 - 0.5);
    half.push_back({i == 0 || i == 64 ? 0.0 : std::cos(a), std::sin(a)});
  }
  const uint32_t ball = rig.revolve({half});
  for (const double dir : {1.0, -1.0}) {
    const Vec3 o{0, 0, -5 * dir}, d{0, 0, dir};
    auto expect_one = [&](uint32_t id, double lo, double hi) {
      const SpanList s = rig.spans(id, o, d);
      ASSERT_EQ(s.size(), 1u) << id << " dir " << dir;
      const double a = dir > 0 ? lo + 5 : 5 - hi, b = dir > 0 ? hi + 5 : 5 - lo;
      EXPECT_NEAR(s[0].t_in, a, 1e-12);
      EXPECT_NEAR(s[0].t_out, b, 1e-12);
      EXPECT_TRUE(s[0].in.is_surface());
      EXPECT_TRUE(s[0].out.is_surface());
    };
    expect_one(cyl, 0, 3);
    expect_one(cone, 0, 2);
    expect_one(tip_down, 0, 2);
    expect_one(ball, -1, 1);
  }
  // Through the tip at a slant steeper than the cone: in at the base, out at the tip.
  const SpanList s = rig.spans(cone, {-0.3, 0, -1}, {0.1, 0, 1});
  ASSERT_EQ(s.size(), 1u);
  EXPECT_NEAR(s[0].t_in, 1, 1e-12);
  EXPECT_NEAR(s[0].t_out, 3, 1e-12);
  // A line through the axis across the tip's height (shallower than the cone): no span.
  EXPECT_TRUE(rig.spans(cone, {-5, 0, 2}, {1, 0, 0}).size() <= 1);
}

TEST(Revolve, ThroughTheTipOfRandomCones) {
  // Lines through a cone's tip, steeper than its wall, under transforms: in
  // at the base, out at the tip, where the line meets the double cone in a
  // double root.
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<double> u(0, 1);
  int hits = 0;
  for (int k = 0; k < 200; ++k) {
    Rig rig;
    const double r = 0.5 + 2 * u(rng), h = 0.5 + 3 * u(rng), z0 = u(rng) - 0.5;
    const bool up = k % 2 == 0;  // tip at the top or at the bottom
    const Loops loops =
        up ? Loops{{{0, z0}, {r, z0}, {0, z0 + h}}} : Loops{{{0, z0}, {r, z0 + h}, {0, z0 + h}}};
    const Mat4 m =
        Mat4::translate({u(rng), u(rng), u(rng)}) * Mat4::rotate_xyz({360 * u(rng), 360 * u(rng), 0});
    const uint32_t id = rig.revolve(loops, m);
    const Vec3 tip_local{0, 0, up ? z0 + h : z0};
    // Within the cone of directions: slope (radial / axial) below r / h.
    const double slope = (r / h) * u(rng) * 0.9, phi = 2 * std::numbers::pi * u(rng);
    Vec3 dl{slope * std::cos(phi), slope * std::sin(phi), up ? 1.0 : -1.0};
    const Vec3 tip = m.point(tip_local), d = m.direction(dl);
    const Vec3 o = tip - 5 * d;  // the tip at t = 5, the base before it
    const SpanList s = rig.spans(id, o, d);
    ASSERT_EQ(s.size(), 1u) << k;
    EXPECT_NEAR(s[0].t_out, 5, 1e-9) << k;
    EXPECT_NEAR(s[0].t_in, 5 - h, 1e-9) << k;
    hits += s.size() == 1;
  }
  EXPECT_EQ(hits, 200);
}

TEST(Revolve, NormalsAreUnitAndOutward) {
  std::mt19937_64 rng(23);
  Rig rig;
  const uint32_t id = rig.revolve({star(rng, 1.5, 0, 1.2, 9), star(rng, 1.5, 0, 0.3, 5)},
                                  Mat4::translate({0.2, 0, 0}) * Mat4::rotate_xyz({30, 0, 60}));
  int checked = 0;
  for (int i = 0; i < 2000; ++i) {
    const RandomRay r = random_ray(rng);
    for (const Span& s : rig.spans(id, r.o, r.d)) {
      for (const auto& [t, ref] : {std::pair{s.t_in, s.in}, std::pair{s.t_out, s.out}}) {
        if (!ref.is_surface()) continue;
        const Vec3 p = r.o + t * r.d;
        const Vec3 n = rig.normal(ref, p);
        EXPECT_NEAR(length(n), 1, 1e-12);
        EXPECT_FALSE(rig.contains(id, p + 1e-6 * n));
        EXPECT_TRUE(rig.contains(id, p - 1e-6 * n));
        ++checked;
      }
    }
    if (::testing::Test::HasFailure()) return;
  }
  EXPECT_GT(checked, 1000);
}

TEST(Revolve, VolumeByPappus) {
  std::mt19937_64 rng(29);
  Rig rig;
  const std::vector<ProfilePoint> poly = star(rng, 1.6, 0.3, 1.2, 13);
  // Shoelace area and centroid radius.
  double a2 = 0, cr = 0;
  for (size_t i = 0; i < poly.size(); ++i) {
    const ProfilePoint p = poly[i], q = poly[(i + 1) % poly.size()];
    const double c = p.r * q.z - q.r * p.z;
    a2 += c;
    cr += (p.r + q.r) * c;
  }
  const double area = std::fabs(a2 / 2), rbar = cr / (3 * a2);
  const double pappus = 2 * std::numbers::pi * area * rbar;
  const uint32_t id = rig.revolve({poly}, Mat4::rotate_xyz({25, -15, 0}));
  EXPECT_NEAR(rig.tree.profiles[0].area, area, 1e-12 * area);
  EXPECT_NEAR(rig.tree.profiles[0].volume, pappus, 1e-12 * pappus);
  EXPECT_NEAR(cast_volume(rig, id, 1, 300), pappus, 3e-3 * pappus);
}

TEST(Revolve, InACsgTreeThroughTheEvaluator) {
  // union(revolve star, difference(revolve tube, cylinder), revolve cone):
  // the spans against the tree's point test, and first hits (through the
  // root union's wide BVH, whose children are asked over shrinking ranges)
  // the same to the bit as the first span.
  std::mt19937_64 rng(41);
  Rig rig;
  const uint32_t a =
      rig.revolve({star(rng, 1.5, 0, 1.2, 9), star(rng, 1.5, 0, 0.3, 5)}, Mat4::rotate_xyz({30, 10, 0}));
  const uint32_t b = rig.revolve(rectangle(1, 2, 0, 3), Mat4::translate({1, 0.5, -1}));
  const uint32_t c =
      rig.cylinder(4, 0.5, 0.5, Mat4::translate({2.5, 0.5, -1.5}) * Mat4::rotate_xyz({0, 90, 0}));
  const uint32_t e = rig.revolve({{{0, 0}, {1.5, 0}, {0, 2}}}, Mat4::translate({-2, -1, 0.5}));
  CsgTree& tree = rig.tree;
  auto prim_node = [&](uint32_t p, uint32_t end) {
    CsgNode n;
    n.kind = CsgKind::kPrimitive;
    n.primitive = p;
    n.end = end;
    n.box = tree.primitives[p].world_box;
    return n;
  };
  CsgNode u, diff;
  u.kind = CsgKind::kUnion;
  u.end = 6;
  diff.kind = CsgKind::kDifference;
  diff.end = 5;
  diff.box = tree.primitives[b].world_box;
  u.box = merge(merge(tree.primitives[a].world_box, diff.box), tree.primitives[e].world_box);
  tree.nodes = {u, prim_node(a, 2), diff, prim_node(b, 4), prim_node(c, 5), prim_node(e, 6)};
  tree.depth = 3;
  build_union_bvhs(tree, 2);
  ASSERT_FALSE(tree.root_wide.empty());
  CsgEvaluator eval;
  SpanList spans;
  int hits = 0;
  for (int i = 0; i < 1500; ++i) {
    const RandomRay r = random_ray(rng, 7, 3);
    const RayD ray{r.o, r.d, 0, kInf};
    eval.all_spans(tree, ray, spans);
    Span hit;
    const bool got = eval.first_hit(tree, ray, hit);
    ASSERT_EQ(got, !spans.empty());
    if (got) {
      EXPECT_EQ(hit.t_in, spans.front().t_in);
      ++hits;
    }
    for (int k = 0; k < 200; ++k) {
      const double t = 3 * (k + 0.5) / 200;
      bool near = false, in = false;
      for (const Span& s : spans) {
        near |= std::fabs(t - s.t_in) < 1e-7 || std::fabs(t - s.t_out) < 1e-7;
        in |= t > s.t_in && t < s.t_out;
      }
      if (near) continue;
      if (in != testing::classify_point(tree, r.o + t * r.d)) {
        std::string what;
        for (uint32_t p = 0; p < 4; ++p) {
          what += "\nprim " + std::to_string(p) + " contains " +
                  std::to_string(rig.contains(p, r.o + t * r.d)) + ":";
          for (const Span& s : rig.spans(p, r.o, r.d))
            what += " [" + std::to_string(s.t_in) + ", " + std::to_string(s.t_out) + "]";
        }
        what += "\ntree:";
        for (const Span& s : spans)
          what += " [" + std::to_string(s.t_in) + ", " + std::to_string(s.t_out) + "]";
        FAIL() << i << " t " << t << what;
      }
    }
  }
  EXPECT_GT(hits, 300);
}

TEST(Revolve, UvIsAngleAndHeight) {
  const RevolveProfile prof = RevolveProfile::from_loops(rectangle(1, 2, 0, 4));
  std::vector<RevolveProfile> profiles{prof};
  std::vector<Mesh> meshes;
  Primitive p;
  p.type = PrimitiveType::kRevolve;
  const PrimitiveShapes shapes{meshes, profiles};
  const Uv side = primitive_uv(p, shapes, 1, {2, 0, 1});
  EXPECT_DOUBLE_EQ(side.u, 0.5);
  EXPECT_DOUBLE_EQ(side.v, 0.25);
  const Uv top = primitive_uv(p, shapes, 2, {0, -1.5, 4});
  EXPECT_DOUBLE_EQ(top.u, 0.25);
  EXPECT_DOUBLE_EQ(top.v, 0.75);
  EXPECT_EQ(primitive_uv(p, shapes, 9, {0, 0, 0}).u, 0);
}

}  // namespace
}  // namespace raycast
