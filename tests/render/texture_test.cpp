// Texture coordinates of every primitive at analytic points, their
// orientation seen from outside, and the checker / grid / image patterns.
#include "render/texture.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

namespace raycast {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kEps = 1e-12;

const PrimitiveShapes kNoMeshes{};

Primitive sphere(double r) {
  Primitive prim;
  prim.type = PrimitiveType::kSphere;
  prim.params.sphere.radius = r;
  prim.local_box = {{-r, -r, -r}, {r, r, r}};
  return prim;
}

Primitive cylinder(double h, double r1, double r2) {
  Primitive prim;
  prim.type = PrimitiveType::kCylinder;
  prim.params.cylinder = {h, r1, r2};
  const double rmax = std::max(r1, r2);
  prim.local_box = {{-rmax, -rmax, 0}, {rmax, rmax, h}};
  return prim;
}

Primitive torus(double major, double minor) {
  Primitive prim;
  prim.type = PrimitiveType::kTorus;
  prim.params.torus = {major, minor};
  const double e = major + minor;
  prim.local_box = {{-e, -e, -minor}, {e, e, minor}};
  return prim;
}

Primitive block(const Vec3& lo, const Vec3& hi) {
  Primitive prim;
  prim.type = PrimitiveType::kBlock;
  prim.local_box = {lo, hi};
  return prim;
}

Primitive halfspace(const Vec3& n, double offset) {
  Primitive prim;
  prim.type = PrimitiveType::kHalfspace;
  prim.params.halfspace = {{n.x, n.y, n.z}, offset};
  prim.local_box = Box::everything();
  return prim;
}

// The ellipsoid x² + y²/4 + z² < 1 clipped to a box that cuts it in x.
Primitive quadric() {
  Primitive prim;
  prim.type = PrimitiveType::kQuadric;
  const double c[10] = {1, 0.25, 1, 0, 0, 0, 0, 0, 0, -1};
  for (int i = 0; i < 10; ++i) prim.params.quadric.c[i] = c[i];
  prim.local_box = {{-0.5, -2, -1}, {1, 2, 1}};
  return prim;
}

Primitive mesh_prim(const Mesh& mesh, uint32_t index) {
  Primitive prim;
  prim.type = PrimitiveType::kMesh;
  prim.mesh = index;
  prim.local_box = mesh.bounds();
  return prim;
}

// The box [0, s] as 12 outward-wound triangles, two per block face.
Mesh box_mesh(const Vec3& s) {
  std::vector<Vec3> v;
  for (int i = 0; i < 8; ++i) v.push_back({(i & 1) ? s.x : 0, (i & 2) ? s.y : 0, (i & 4) ? s.z : 0});
  const std::array<std::array<uint32_t, 4>, 6> quads{
      {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}}};
  std::vector<std::array<uint32_t, 3>> tris;
  std::vector<uint32_t> face_of;
  for (uint32_t f = 0; f < 6; ++f) {
    const auto& q = quads[f];
    tris.push_back({q[0], q[1], q[2]});
    tris.push_back({q[0], q[2], q[3]});
    face_of.push_back(f);
    face_of.push_back(f);
  }
  return Mesh(std::move(v), std::move(tris), std::move(face_of));
}

// A tetrahedron with slanted faces, each with a different dominant axis.
Mesh tetra_mesh() {
  std::vector<Vec3> v{{0, 0, 0}, {3, 0.2, 0.1}, {0.3, 2, 0.2}, {0.5, 0.4, 1.5}};
  std::vector<std::array<uint32_t, 3>> tris{{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  return Mesh(std::move(v), std::move(tris), {0, 1, 2, 3});
}

void expect_uv(const Uv& uv, double u, double v, double tol = kEps) {
  EXPECT_NEAR(uv.u, u, tol);
  EXPECT_NEAR(uv.v, v, tol);
}

// The sign of d(u,v)/d(e1,e2) at p on the face, with (e1, e2, n) a
// right-handed frame of the face: grad u × grad v = J n. J < 0 means an
// image (v down its rows) reads unmirrored seen from outside.
double handedness(const Primitive& prim, PrimitiveShapes meshes, uint32_t face, const Vec3& p, const Vec3& n,
                  double h = 1e-6) {
  const Vec3 a = std::abs(n.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
  const Vec3 e1 = normalize(cross(a, n));
  const Vec3 e2 = cross(n, e1);
  const Uv p1 = primitive_uv(prim, meshes, face, p + e1 * h),
           m1 = primitive_uv(prim, meshes, face, p - e1 * h);
  const Uv p2 = primitive_uv(prim, meshes, face, p + e2 * h),
           m2 = primitive_uv(prim, meshes, face, p - e2 * h);
  const double du1 = p1.u - m1.u, dv1 = p1.v - m1.v, du2 = p2.u - m2.u, dv2 = p2.v - m2.v;
  return du1 * dv2 - du2 * dv1;
}

bool in_unit(double x, bool half_open) { return x >= 0 && (half_open ? x < 1 : x <= 1); }

// ---------------------------------------------------------------- sphere

TEST(SphereUv, EquatorLongitudes) {
  const Primitive s = sphere(2);
  expect_uv(primitive_uv(s, kNoMeshes, 0, {-2, 0, 0}), 0, 0.5);  // the seam
  expect_uv(primitive_uv(s, kNoMeshes, 0, {0, -2, 0}), 0.25, 0.5);
  expect_uv(primitive_uv(s, kNoMeshes, 0, {2, 0, 0}), 0.5, 0.5);
  expect_uv(primitive_uv(s, kNoMeshes, 0, {0, 2, 0}), 0.75, 0.5);
}

TEST(SphereUv, Colatitude) {
  const Primitive s = sphere(2);
  const double c = 2 / std::sqrt(2.0);
  expect_uv(primitive_uv(s, kNoMeshes, 0, {c, 0, c}), 0.5, 0.25);
  expect_uv(primitive_uv(s, kNoMeshes, 0, {c, 0, -c}), 0.5, 0.75);
}

TEST(SphereUv, PolesAndCentreAreFinite) {
  const Primitive s = sphere(2);
  expect_uv(primitive_uv(s, kNoMeshes, 0, {0, 0, 2}), 0.5, 0);
  expect_uv(primitive_uv(s, kNoMeshes, 0, {0, 0, -2}), 0.5, 1);
  expect_uv(primitive_uv(s, kNoMeshes, 0, {-0.0, -0.0, 2}), 0.5, 0);
  expect_uv(primitive_uv(s, kNoMeshes, 0, {-0.0, 0.0, -2}), 0.5, 1);
  const Uv centre = primitive_uv(s, kNoMeshes, 0, {0, 0, 0});
  EXPECT_TRUE(std::isfinite(centre.u) && std::isfinite(centre.v));
  // A point a rounding error beyond the pole still has v in range.
  const Uv beyond = primitive_uv(s, kNoMeshes, 0, {1e-300, 0, 2.0000000001});
  EXPECT_GE(beyond.v, 0);
}

TEST(SphereUv, UExactlyOneWrapsToZero) {
  const Primitive s = sphere(1);
  // atan2(+0, -1) = π would give u = 1 exactly.
  EXPECT_EQ(primitive_uv(s, kNoMeshes, 0, {-1, 0.0, 0}).u, 0.0);
  EXPECT_EQ(primitive_uv(s, kNoMeshes, 0, {-1, -0.0, 0}).u, 0.0);
  for (double y : {1e-300, 1e-200, 1e-20, 1e-17, 1e-16, -1e-300, -1e-17}) {
    const double u = primitive_uv(s, kNoMeshes, 0, {-1, y, 0}).u;
    EXPECT_GE(u, 0) << y;
    EXPECT_LT(u, 1) << y;
  }
}

TEST(SphereUv, UIsContinuousAcrossTheSeam) {
  const Primitive s = sphere(1);
  constexpr int kSteps = 10000;
  double prev = primitive_uv(s, kNoMeshes, 0, {1, 0, 0}).u;
  for (int i = 1; i <= kSteps; ++i) {
    const double a = 2 * kPi * i / kSteps;
    const double u = primitive_uv(s, kNoMeshes, 0, {std::cos(a), std::sin(a), 0.3}).u;
    const double d = std::abs(u - prev);
    EXPECT_LT(std::min(d, 1 - d), 1.5 / kSteps) << i;  // circular distance
    // Counter-clockwise seen from +z, u grows (mod 1).
    EXPECT_GT(std::fmod(u - prev + 1, 1.0), 0) << i;
    prev = u;
  }
  // Just either side of the seam: u near 1 above it, near 0 below.
  EXPECT_GT(primitive_uv(s, kNoMeshes, 0, {-1, 1e-9, 0}).u, 1 - 1e-9);
  EXPECT_LT(primitive_uv(s, kNoMeshes, 0, {-1, -1e-9, 0}).u, 1e-9);
}

TEST(SphereUv, UnmirroredSeenFromOutside) {
  const Primitive s = sphere(1.5);
  for (const Vec3& d : {Vec3{1, 0, 0}, Vec3{0, 1, 0.3}, Vec3{-0.5, -1, -0.4}, Vec3{0.2, -0.3, 0.8}}) {
    const Vec3 n = normalize(d);
    EXPECT_LT(handedness(s, kNoMeshes, 0, n * 1.5, n), 0);
  }
}

// -------------------------------------------------------------- cylinder

TEST(CylinderUv, SideAngleAndHeight) {
  const Primitive c = cylinder(2, 1, 0.5);  // a cone frustum
  expect_uv(primitive_uv(c, kNoMeshes, 0, {0.75, 0, 1}), 0.5, 0.5);
  expect_uv(primitive_uv(c, kNoMeshes, 0, {0, -1, 0}), 0.25, 0);
  expect_uv(primitive_uv(c, kNoMeshes, 0, {0, 0.5, 2}), 0.75, 1);
  expect_uv(primitive_uv(c, kNoMeshes, 0, {-0.5, 0.0, 2}), 0, 1);
}

TEST(CylinderUv, ConeApexOnTheAxisIsFinite) {
  const Primitive c = cylinder(3, 1, 0);
  expect_uv(primitive_uv(c, kNoMeshes, 0, {0, 0, 3}), 0.5, 1);
  expect_uv(primitive_uv(c, kNoMeshes, 2, {0, 0, 3}), 0.5, 0.5);
}

TEST(CylinderUv, CapsAreDiskMappings) {
  const Primitive c = cylinder(2, 1, 0.5);  // rmax = 1
  for (uint32_t cap : {1u, 2u}) {
    const double z = cap == 1 ? 0 : 2;
    expect_uv(primitive_uv(c, kNoMeshes, cap, {0, 0, z}), 0.5, 0.5);
    expect_uv(primitive_uv(c, kNoMeshes, cap, {0.5, 0, z}), 0.75, 0.5);
    expect_uv(primitive_uv(c, kNoMeshes, cap, {0, -0.5, z}), 0.5, 0.25);
  }
  expect_uv(primitive_uv(c, kNoMeshes, 1, {1, 0, 0}), 1, 0.5);
  expect_uv(primitive_uv(c, kNoMeshes, 1, {0, -1, 0}), 0.5, 0);
  expect_uv(primitive_uv(c, kNoMeshes, 1, {-1, 0, 0}), 0, 0.5);
}

// ----------------------------------------------------------------- torus

TEST(TorusUv, EquatorsAndTop) {
  const Primitive t = torus(3, 1);
  expect_uv(primitive_uv(t, kNoMeshes, 0, {4, 0, 0}), 0.5, 0);     // outer equator
  expect_uv(primitive_uv(t, kNoMeshes, 0, {2, 0, 0}), 0.5, 0.5);   // inner equator
  expect_uv(primitive_uv(t, kNoMeshes, 0, {3, 0, 1}), 0.5, 0.25);  // top
  expect_uv(primitive_uv(t, kNoMeshes, 0, {3, 0, -1}), 0.5, 0.75);
  expect_uv(primitive_uv(t, kNoMeshes, 0, {0, 4, 0}), 0.75, 0);
  expect_uv(primitive_uv(t, kNoMeshes, 0, {0, -2, 0}), 0.25, 0.5);
  expect_uv(primitive_uv(t, kNoMeshes, 0, {-4, 0, 0}), 0, 0);
}

TEST(TorusUv, TubeAngleWrapsAtTheOuterEquator) {
  const Primitive t = torus(3, 1);
  // φ = 0 from below: -0.0 and tiny negative z wrap to v = 0, never to 1.
  EXPECT_EQ(primitive_uv(t, kNoMeshes, 0, {4, 0, -0.0}).v, 0.0);
  const double below = primitive_uv(t, kNoMeshes, 0, {4, 0, -1e-300}).v;
  EXPECT_GE(below, 0);
  EXPECT_LT(below, 1);
  EXPECT_GT(primitive_uv(t, kNoMeshes, 0, {4, 0, -1e-9}).v, 1 - 1e-9);
  constexpr int kSteps = 4000;
  double prev = primitive_uv(t, kNoMeshes, 0, {2, 0, 0}).v;
  for (int i = 1; i <= kSteps; ++i) {
    const double phi = kPi + 2 * kPi * i / kSteps;
    const double v = primitive_uv(t, kNoMeshes, 0, {3 + std::cos(phi), 0, std::sin(phi)}).v;
    const double d = std::abs(v - prev);
    EXPECT_LT(std::min(d, 1 - d), 1.5 / kSteps) << i;
    prev = v;
  }
}

TEST(TorusUv, TubeCentreCircleIsFinite) {
  const Primitive t = torus(3, 1);
  const Uv uv = primitive_uv(t, kNoMeshes, 0, {3, 0, 0});
  EXPECT_TRUE(std::isfinite(uv.u) && std::isfinite(uv.v));
  const Uv axis = primitive_uv(t, kNoMeshes, 0, {0, 0, 0});
  EXPECT_TRUE(std::isfinite(axis.u) && std::isfinite(axis.v));
}

// ----------------------------------------------------------------- block

struct FaceAxes {
  Vec3 n;
  Vec3 origin;  // the corner at uv (0, 0), as 0 = lo / 1 = hi per axis
  Vec3 tu, tv;  // directions in which u and v grow
};

// The header's table, t_u × t_v = -n on every face.
const FaceAxes kBoxFaces[6] = {
    {{-1, 0, 0}, {0, 1, 1}, {0, -1, 0}, {0, 0, -1}}, {{1, 0, 0}, {1, 0, 1}, {0, 1, 0}, {0, 0, -1}},
    {{0, -1, 0}, {0, 0, 1}, {1, 0, 0}, {0, 0, -1}},  {{0, 1, 0}, {1, 1, 1}, {-1, 0, 0}, {0, 0, -1}},
    {{0, 0, -1}, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}},   {{0, 0, 1}, {0, 1, 1}, {1, 0, 0}, {0, -1, 0}},
};

Vec3 corner(const Box& b, const Vec3& sel) {
  return {sel.x > 0 ? b.hi.x : b.lo.x, sel.y > 0 ? b.hi.y : b.lo.y, sel.z > 0 ? b.hi.z : b.lo.z};
}

TEST(BlockUv, TableIsUnmirroredHandedness) {
  for (const FaceAxes& f : kBoxFaces) EXPECT_EQ(cross(f.tu, f.tv), -f.n);
}

TEST(BlockUv, FaceCornersMapToTheUnitSquare) {
  const Primitive b = block({-1, 0, 2}, {3, 5, 4});
  const Vec3 size = b.local_box.size();
  for (uint32_t face = 0; face < 6; ++face) {
    const FaceAxes& f = kBoxFaces[face];
    const Vec3 o = corner(b.local_box, f.origin);
    const Vec3 du = mul(f.tu, size), dv = mul(f.tv, size);
    SCOPED_TRACE(testing::Message() << "face " << face);
    expect_uv(primitive_uv(b, kNoMeshes, face, o), 0, 0);
    expect_uv(primitive_uv(b, kNoMeshes, face, o + du), 1, 0);
    expect_uv(primitive_uv(b, kNoMeshes, face, o + dv), 0, 1);
    expect_uv(primitive_uv(b, kNoMeshes, face, o + du + dv), 1, 1);
    expect_uv(primitive_uv(b, kNoMeshes, face, o + du * 0.25 + dv * 0.5), 0.25, 0.5);
    EXPECT_LT(handedness(b, kNoMeshes, face, o + (du + dv) * 0.5, f.n), 0);
  }
}

TEST(BlockUv, PlusXAlongYAndMinusXMirrored) {
  const Primitive b = block({0, 0, 0}, {1, 2, 4});
  const Uv px0 = primitive_uv(b, kNoMeshes, 1, {1, 0.5, 1}), px1 = primitive_uv(b, kNoMeshes, 1, {1, 1.5, 1});
  EXPECT_GT(px1.u, px0.u);
  EXPECT_DOUBLE_EQ(px1.v, px0.v);
  const Uv mx0 = primitive_uv(b, kNoMeshes, 0, {0, 0.5, 1}), mx1 = primitive_uv(b, kNoMeshes, 0, {0, 1.5, 1});
  EXPECT_LT(mx1.u, mx0.u);
  EXPECT_DOUBLE_EQ(mx0.u, 1 - px0.u);
  EXPECT_DOUBLE_EQ(mx0.v, px0.v);
  // Side faces are upright: v = 0 along the top edge.
  EXPECT_DOUBLE_EQ(primitive_uv(b, kNoMeshes, 1, {1, 0.5, 4}).v, 0);
}

TEST(BlockUv, SideFacesWrapContinuously) {
  const Primitive b = block({-1, 0, 2}, {3, 5, 4});
  const Box& box = b.local_box;
  // -y, +x, +y, -x: each face's u = 1 edge is the next one's u = 0 edge.
  const uint32_t ring[4] = {2, 1, 3, 0};
  for (int i = 0; i < 4; ++i) {
    const uint32_t a = ring[i], c = ring[(i + 1) % 4];
    const FaceAxes& fa = kBoxFaces[a];
    const Vec3 edge = corner(box, fa.origin) + mul(fa.tu, box.size()) + Vec3{0, 0, -0.7};
    const Uv ua = primitive_uv(b, kNoMeshes, a, edge), uc = primitive_uv(b, kNoMeshes, c, edge);
    EXPECT_NEAR(ua.u, 1, kEps) << a;
    EXPECT_NEAR(uc.u, 0, kEps) << c;
    EXPECT_NEAR(ua.v, uc.v, kEps) << a;
  }
}

TEST(BlockUv, UnknownFaceGivesZero) {
  const Primitive b = block({0, 0, 0}, {1, 1, 1});
  expect_uv(primitive_uv(b, kNoMeshes, 6, {0.5, 0.5, 0.5}), 0, 0);
}

// ------------------------------------------------------------- halfspace

TEST(HalfspaceUv, PlusZIsWorldXAndMinusY) {
  const Primitive h = halfspace({0, 0, 1}, 2);
  expect_uv(primitive_uv(h, kNoMeshes, 0, {1.5, -2.5, 2}), 1.5, 2.5);
  expect_uv(primitive_uv(h, kNoMeshes, 0, {-30, 40, 2}), -30, -40);  // unbounded, negative
  // A normal given unnormalised gives the same frame.
  const Primitive h2 = halfspace({0, 0, 5}, 10);
  expect_uv(primitive_uv(h2, kNoMeshes, 0, {1.5, -2.5, 2}), 1.5, 2.5);
}

TEST(HalfspaceUv, IsometricDeterministicAndUnmirrored) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g;
  std::vector<Vec3> normals{{0, 0, 1}, {0, 0, -1}, {1, 0, 0}, {0, -1, 0}, {1e-12, 0, -1}, {0, 1e-9, -1}};
  for (int i = 0; i < 200; ++i) normals.push_back(normalize(Vec3{g(rng), g(rng), g(rng)}));
  for (const Vec3& n : normals) {
    const Primitive h = halfspace(n, 0.7);
    const Vec3 a = std::abs(n.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
    const Vec3 e1 = normalize(cross(a, n)), e2 = cross(n, e1);
    const Vec3 p0 = n * 0.7 + e1 * g(rng) + e2 * g(rng);
    const Vec3 p1 = n * 0.7 + e1 * g(rng) + e2 * g(rng);
    const Uv q0 = primitive_uv(h, kNoMeshes, 0, p0), q1 = primitive_uv(h, kNoMeshes, 0, p1);
    // Distances in the plane are kept (an orthonormal basis of the plane).
    EXPECT_NEAR(std::hypot(q1.u - q0.u, q1.v - q0.v), length(p1 - p0), 1e-12);
    // Moving along the normal does not move the uv.
    expect_uv(primitive_uv(h, kNoMeshes, 0, p0 + n * 3.0), q0.u, q0.v, 1e-12);
    const Uv again = primitive_uv(h, kNoMeshes, 0, p0);
    EXPECT_EQ(again.u, q0.u);
    EXPECT_EQ(again.v, q0.v);
    EXPECT_LT(handedness(h, kNoMeshes, 0, p0, n), 0);
  }
}

// --------------------------------------------------------------- quadric

TEST(QuadricUv, SurfaceIsPlanarOverTheBox) {
  const Primitive q = quadric();  // box x in [-0.5, 1], y in [-2, 2]
  const double y = 1, x = 0.25, z = std::sqrt(1 - x * x - y * y / 4);
  expect_uv(primitive_uv(q, kNoMeshes, 0, {x, y, z}), 0.5, 0.75);
  expect_uv(primitive_uv(q, kNoMeshes, 0, {-0.5, -2, 0}), 0, 0);
}

TEST(QuadricUv, BoundsFacesMatchTheBlock) {
  const Primitive q = quadric();
  const Primitive b = block(q.local_box.lo, q.local_box.hi);
  const Vec3 pts[6] = {{-0.5, 0.3, 0.2}, {1, -0.4, 0.1}, {0.2, -2, -0.3},
                       {0.6, 2, 0.7},    {0.1, 1.2, -1}, {-0.2, -1.7, 1}};
  for (uint32_t face = 0; face < 6; ++face) {
    const Uv a = primitive_uv(q, kNoMeshes, face + 1, pts[face]);
    const Uv c = primitive_uv(b, kNoMeshes, face, pts[face]);
    EXPECT_EQ(a.u, c.u) << face;
    EXPECT_EQ(a.v, c.v) << face;
  }
  expect_uv(primitive_uv(q, kNoMeshes, 7, {0, 0, 0}), 0, 0);
}

// ------------------------------------------------------------------ mesh

TEST(MeshUv, BoxMeshMatchesBlockFaces) {
  const std::vector<Mesh> meshes{tetra_mesh(), box_mesh({2, 3, 4})};
  const Primitive m = mesh_prim(meshes[1], 1);
  const Primitive b = block({0, 0, 0}, {2, 3, 4});
  for (uint32_t tri = 0; tri < 12; ++tri) {
    const auto& t = meshes[1].triangles()[tri];
    const auto& v = meshes[1].vertices();
    const Vec3 p = v[t[0]] * 0.2 + v[t[1]] * 0.3 + v[t[2]] * 0.5;
    // The mesh reorders its triangles (BVH leaves), so find the block face
    // from the normal: the axis and sign of its one non-zero component.
    const Vec3 n = meshes[1].triangle_normal(tri);
    uint32_t face = 0;
    for (uint32_t a = 0; a < 3; ++a)
      if (n[static_cast<int>(a)] != 0) face = 2 * a + (n[static_cast<int>(a)] > 0 ? 1 : 0);
    const Uv a = primitive_uv(m, PrimitiveShapes(meshes), tri, p), c = primitive_uv(b, kNoMeshes, face, p);
    EXPECT_NEAR(a.u, c.u, kEps) << tri;
    EXPECT_NEAR(a.v, c.v, kEps) << tri;
  }
}

TEST(MeshUv, SlantedFacesAreUnmirroredAndInRange) {
  const std::vector<Mesh> meshes{tetra_mesh()};
  const Primitive m = mesh_prim(meshes[0], 0);
  for (uint32_t tri = 0; tri < 4; ++tri) {
    const auto& t = meshes[0].triangles()[tri];
    const auto& v = meshes[0].vertices();
    const Vec3 p = (v[t[0]] + v[t[1]] + v[t[2]]) / 3;
    EXPECT_LT(handedness(m, PrimitiveShapes(meshes), tri, p, meshes[0].triangle_normal(tri)), 0) << tri;
    for (const auto idx : t) {
      const Uv uv = primitive_uv(m, PrimitiveShapes(meshes), tri, v[idx]);
      EXPECT_TRUE(in_unit(uv.u, false) && in_unit(uv.v, false)) << tri;
    }
  }
}

TEST(MeshUv, BadIndicesGiveZero) {
  const std::vector<Mesh> meshes{tetra_mesh()};
  expect_uv(primitive_uv(mesh_prim(meshes[0], 0), PrimitiveShapes(meshes), 4, {0, 0, 0}), 0, 0);
  expect_uv(primitive_uv(mesh_prim(meshes[0], 3), PrimitiveShapes(meshes), 0, {0, 0, 0}), 0, 0);
}

// -------------------------------------------- random points on every surface

struct RangeCheck {
  bool u_half_open, v_half_open;  // [0, 1) rather than [0, 1]
  bool bounded = true;
  bool caps_closed = false;  // faces other than 0 are [0, 1] in both
};

template <class PointGen>
void check_random_points(const char* what, const Primitive& prim, PrimitiveShapes meshes, RangeCheck range,
                         PointGen&& gen) {
  std::mt19937_64 rng(12345);
  int bad = 0;
  for (int i = 0; i < 100000; ++i) {
    uint32_t face = 0;
    const Vec3 p = gen(rng, face);
    const Uv uv = primitive_uv(prim, meshes, face, p);
    bool ok = std::isfinite(uv.u) && std::isfinite(uv.v);
    const bool cap = range.caps_closed && face != 0;
    if (range.bounded)
      ok = ok && in_unit(uv.u, range.u_half_open && !cap) && in_unit(uv.v, range.v_half_open && !cap);
    if (!ok && ++bad <= 5)
      ADD_FAILURE() << what << ": face " << face << " point (" << p.x << ", " << p.y << ", " << p.z
                    << ") -> (" << uv.u << ", " << uv.v << ")";
  }
  EXPECT_EQ(bad, 0) << what;
}

// Uniform in [0, 1), with exact 0 and 1 (edges, seams, poles) now and then.
double sample01(std::mt19937_64& rng) {
  const uint64_t k = rng() % 16;
  if (k == 0) return 0;
  if (k == 1) return 1;
  return std::uniform_real_distribution<double>(0, 1)(rng);
}

TEST(UvProperty, RandomPointsGiveFiniteUvInRange) {
  const Primitive s = sphere(1.7);
  check_random_points("sphere", s, kNoMeshes, {true, false}, [](std::mt19937_64& rng, uint32_t&) {
    const double theta = 2 * kPi * sample01(rng), z = 2 * sample01(rng) - 1;
    const double rho = std::sqrt(std::max(0.0, 1 - z * z));
    const double c = rng() % 8 == 0 ? 0 : std::cos(theta);  // exact axis-plane points
    return Vec3{rho * c, rho * std::sin(theta), z} * 1.7;
  });

  for (const Primitive& c : {cylinder(2, 1, 0.5), cylinder(3, 0, 1.2), cylinder(1, 0.8, 0.8)}) {
    check_random_points("cylinder", c, kNoMeshes, {true, false, true, true},
                        [&](std::mt19937_64& rng, uint32_t& face) {
                          face = static_cast<uint32_t>(rng() % 3);
                          const double h = c.params.cylinder.height, theta = 2 * kPi * sample01(rng);
                          if (face == 0) {
                            const double z = h * sample01(rng), rho = c.params.cylinder.r_bottom +
                                               (c.params.cylinder.r_top - c.params.cylinder.r_bottom) * z / h;
                            return Vec3{rho * std::cos(theta), rho * std::sin(theta), z};
                          }
                          const double rho = (face == 1 ? c.params.cylinder.r_bottom : c.params.cylinder.r_top) * std::sqrt(sample01(rng));
                          return Vec3{rho * std::cos(theta), rho * std::sin(theta), face == 1 ? 0 : h};
                        });
  }

  const Primitive t = torus(3, 1.25);
  check_random_points("torus", t, kNoMeshes, {true, true}, [](std::mt19937_64& rng, uint32_t&) {
    const double theta = 2 * kPi * sample01(rng), phi = 2 * kPi * sample01(rng);
    const double rho = 3 + 1.25 * std::cos(phi);
    return Vec3{rho * std::cos(theta), rho * std::sin(theta), 1.25 * std::sin(phi)};
  });

  const Primitive b = block({-1, 0, 2}, {3, 5, 4});
  auto box_point = [](const Box& box, std::mt19937_64& rng, uint32_t face) {
    const int axis = static_cast<int>(face / 2);
    Vec3 p;
    for (int a = 0; a < 3; ++a) p[a] = box.lo[a] + (box.hi[a] - box.lo[a]) * sample01(rng);
    p[axis] = (face & 1) ? box.hi[axis] : box.lo[axis];
    return p;
  };
  check_random_points("block", b, kNoMeshes, {false, false}, [&](std::mt19937_64& rng, uint32_t& face) {
    face = static_cast<uint32_t>(rng() % 6);
    return box_point(b.local_box, rng, face);
  });

  const Primitive q = quadric();
  check_random_points("quadric", q, kNoMeshes, {false, false}, [&](std::mt19937_64& rng, uint32_t& face) {
    face = static_cast<uint32_t>(rng() % 7);
    if (face > 0) return box_point(q.local_box, rng, face - 1);
    // On the ellipsoid, clipped to the box by clamping x.
    const double theta = 2 * kPi * sample01(rng), z = 2 * sample01(rng) - 1;
    const double rho = std::sqrt(std::max(0.0, 1 - z * z));
    return Vec3{std::clamp(rho * std::cos(theta), -0.5, 1.0), 2 * rho * std::sin(theta), z};
  });

  const std::vector<Mesh> meshes{tetra_mesh(), box_mesh({2, 3, 4})};
  for (uint32_t mi = 0; mi < 2; ++mi) {
    const Primitive m = mesh_prim(meshes[mi], mi);
    const Mesh& mesh = meshes[mi];
    check_random_points("mesh", m, PrimitiveShapes(meshes), {false, false},
                        [&](std::mt19937_64& rng, uint32_t& face) {
                          face = static_cast<uint32_t>(rng() % mesh.triangles().size());
                          double a = sample01(rng), c = sample01(rng);
                          if (a + c > 1) {  // fold the square onto the triangle
                            a = 1 - a;
                            c = 1 - c;
                          }
                          const auto& tri = mesh.triangles()[face];
                          const auto& v = mesh.vertices();
                          return v[tri[0]] + (v[tri[1]] - v[tri[0]]) * a + (v[tri[2]] - v[tri[0]]) * c;
                        });
  }

  const Primitive h = halfspace(normalize(Vec3{0.3, -0.8, 0.5}), 1.5);
  check_random_points("halfspace", h, kNoMeshes, {false, false, false}, [](std::mt19937_64& rng, uint32_t&) {
    std::uniform_real_distribution<double> d(-1e6, 1e6);
    return Vec3{d(rng), d(rng), d(rng)};
  });
}

// -------------------------------------------------------------- patterns

void expect_color(const Color& c, const Color& want, double tol = 1e-12) {
  EXPECT_NEAR(c.r, want.r, tol);
  EXPECT_NEAR(c.g, want.g, tol);
  EXPECT_NEAR(c.b, want.b, tol);
  EXPECT_NEAR(c.a, want.a, tol);
}

const Color kBase{0.9, 0.6, 0.3, 1};
const Color kDark{0.1, 0.2, 0.3, 0.5};
const std::vector<ImageF> kNoImages;

Texture checker(double scale) {
  Texture t;
  t.kind = Texture::Kind::kChecker;
  t.color2 = kDark;
  t.scale = scale;
  return t;
}

TEST(Checker, ParityAlternatesAcrossCellBoundaries) {
  const Texture t = checker(1);
  expect_color(sample_texture(t, kNoImages, {0.5, 0.5}, kBase), kBase);
  expect_color(sample_texture(t, kNoImages, {1.5, 0.5}, kBase), kDark);
  expect_color(sample_texture(t, kNoImages, {0.5, 1.5}, kBase), kDark);
  expect_color(sample_texture(t, kNoImages, {1.5, 1.5}, kBase), kBase);
  expect_color(sample_texture(t, kNoImages, {0.999, 0.2}, kBase), kBase);
  expect_color(sample_texture(t, kNoImages, {1.001, 0.2}, kBase), kDark);
  expect_color(sample_texture(t, kNoImages, {1.0, 0.2}, kBase), kDark);  // a cell owns its lower edge
}

TEST(Checker, NoDoubleWidthSquareAtZero) {
  const Texture t = checker(1);
  expect_color(sample_texture(t, kNoImages, {0.5, 0.5}, kBase), kBase);
  expect_color(sample_texture(t, kNoImages, {-0.5, 0.5}, kBase), kDark);
  expect_color(sample_texture(t, kNoImages, {0.5, -0.5}, kBase), kDark);
  expect_color(sample_texture(t, kNoImages, {-0.5, -0.5}, kBase), kBase);
  expect_color(sample_texture(t, kNoImages, {-1.5, 0.5}, kBase), kBase);
  expect_color(sample_texture(t, kNoImages, {-1e-9, 0.5}, kBase), kDark);
  expect_color(sample_texture(t, kNoImages, {-2.5, -3.5}, kBase), kDark);
}

TEST(Checker, ScaleSetsTheCellSize) {
  const Texture t = checker(8);
  for (int i = -20; i < 20; ++i) {
    const Color c = sample_texture(t, kNoImages, {(i + 0.5) / 8, 0.01}, kBase);
    EXPECT_DOUBLE_EQ(c.r, (i % 2 == 0) ? kBase.r : kDark.r) << i;
  }
}

TEST(Grid, LinesAtCellEdges) {
  Texture t;
  t.kind = Texture::Kind::kGrid;
  t.color2 = kDark;
  t.scale = 4;         // cells of 0.25
  t.line_width = 0.1;  // lines 0.025 wide, ±0.0125 about each edge
  expect_color(sample_texture(t, kNoImages, {0.125, 0.125}, kBase), kBase);  // cell centre
  expect_color(sample_texture(t, kNoImages, {0.25, 0.125}, kBase), kDark);   // on a u edge
  expect_color(sample_texture(t, kNoImages, {0.125, 0.5}, kBase), kDark);    // on a v edge
  expect_color(sample_texture(t, kNoImages, {0.26, 0.125}, kBase), kDark);   // 0.04 cell off
  expect_color(sample_texture(t, kNoImages, {0.24, 0.125}, kBase), kDark);
  expect_color(sample_texture(t, kNoImages, {0.27, 0.125}, kBase), kBase);  // 0.08 cell off
  expect_color(sample_texture(t, kNoImages, {-0.25, 0.125}, kBase), kDark);
  expect_color(sample_texture(t, kNoImages, {0, 0}, kBase), kDark);
  expect_color(sample_texture(t, kNoImages, {-0.125, -0.375}, kBase), kBase);
}

TEST(Pattern, NoneIsTheBaseColour) {
  expect_color(sample_texture(Texture{}, kNoImages, {0.3, 7}, kBase), kBase);
}

// A 2x2 RGB image, row 0 on top: red, green / blue, white.
std::vector<ImageF> two_by_two() {
  ImageF img;
  img.width = 2;
  img.height = 2;
  img.channels = 3;
  img.data = {1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 1, 1};
  return {img};
}

Texture image_tex(int index) {
  Texture t;
  t.kind = Texture::Kind::kImage;
  t.image = index;
  return t;
}

const Color kWhite{1, 1, 1, 1};

TEST(ImageTexture, TexelCentresGiveTexelColours) {
  const auto images = two_by_two();
  const Texture t = image_tex(0);
  expect_color(sample_texture(t, images, {0.25, 0.25}, kWhite), {1, 0, 0, 1});  // top left
  expect_color(sample_texture(t, images, {0.75, 0.25}, kWhite), {0, 1, 0, 1});  // top right
  expect_color(sample_texture(t, images, {0.25, 0.75}, kWhite), {0, 0, 1, 1});  // bottom left
  expect_color(sample_texture(t, images, {0.75, 0.75}, kWhite), {1, 1, 1, 1});
}

TEST(ImageTexture, WrapsInUAndV) {
  const auto images = two_by_two();
  const Texture t = image_tex(0);
  expect_color(sample_texture(t, images, {1.25, 0.25}, kWhite), {1, 0, 0, 1});
  expect_color(sample_texture(t, images, {-0.75, 0.25}, kWhite), {1, 0, 0, 1});
  expect_color(sample_texture(t, images, {0.75, -1.25}, kWhite), {1, 1, 1, 1});
  expect_color(sample_texture(t, images, {3.25, 5.75}, kWhite), {0, 0, 1, 1});
  // u = 0 lies halfway between the last column and the first.
  expect_color(sample_texture(t, images, {0, 0.25}, kWhite), {0.5, 0.5, 0, 1});
  expect_color(sample_texture(t, images, {1, 0.25}, kWhite), {0.5, 0.5, 0, 1});
  expect_color(sample_texture(t, images, {0.25, 0}, kWhite), {0.5, 0, 0.5, 1});
}

TEST(ImageTexture, BilinearMidpoints) {
  const auto images = two_by_two();
  const Texture t = image_tex(0);
  expect_color(sample_texture(t, images, {0.5, 0.25}, kWhite), {0.5, 0.5, 0, 1});
  expect_color(sample_texture(t, images, {0.5, 0.5}, kWhite), {0.5, 0.5, 0.5, 1});
  expect_color(sample_texture(t, images, {0.375, 0.25}, kWhite), {0.75, 0.25, 0, 1});
}

TEST(ImageTexture, ModulatesTheBaseColour) {
  const auto images = two_by_two();
  expect_color(sample_texture(image_tex(0), images, {0.75, 0.75}, kBase), kBase);
  expect_color(sample_texture(image_tex(0), images, {0.25, 0.25}, kBase), {0.9, 0, 0, 1});
}

TEST(ImageTexture, GreyAndAlphaChannels) {
  std::vector<ImageF> images(2);
  images[0].width = 1;
  images[0].height = 1;
  images[0].channels = 1;
  images[0].data = {0.5f};
  images[1].width = 1;
  images[1].height = 1;
  images[1].channels = 4;
  images[1].data = {0.25f, 0.5f, 1, 0.5f};
  expect_color(sample_texture(image_tex(0), images, {0.3, 0.9}, kWhite), {0.5, 0.5, 0.5, 1});
  expect_color(sample_texture(image_tex(1), images, {0.3, 0.9}, kBase), {0.225, 0.3, 0.3, 0.5});
}

TEST(ImageTexture, MissingOrEmptyImageGivesBase) {
  expect_color(sample_texture(image_tex(0), kNoImages, {0.5, 0.5}, kBase), kBase);
  expect_color(sample_texture(image_tex(-1), two_by_two(), {0.5, 0.5}, kBase), kBase);
  expect_color(sample_texture(image_tex(1), two_by_two(), {0.5, 0.5}, kBase), kBase);
  std::vector<ImageF> empty(1);
  expect_color(sample_texture(image_tex(0), empty, {0.5, 0.5}, kBase), kBase);
  std::vector<ImageF> short_data = two_by_two();
  short_data[0].data.resize(5);
  expect_color(sample_texture(image_tex(0), short_data, {0.5, 0.5}, kBase), kBase);
}

TEST(Pattern, ExtremeUvNeverGiveNaN) {
  const auto images = two_by_two();
  Texture grid;
  grid.kind = Texture::Kind::kGrid;
  const Texture kinds[] = {checker(8), grid, image_tex(0)};
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> exponent(-300, 300);
  const double special[] = {0, -0.0, 1, -1, 1e308, -1e308, std::nextafter(1.0, 0.0), -1e-300};
  for (const Texture& t : kinds) {
    for (int i = 0; i < 20000; ++i) {
      const double u = (rng() & 1 ? 1 : -1) * std::pow(10.0, exponent(rng));
      const double v = i < 64 ? special[i % 8] : (rng() & 1 ? 1 : -1) * std::pow(10.0, exponent(rng));
      const Color c = sample_texture(t, images, {i < 64 ? special[i / 8] : u, v}, kBase);
      ASSERT_TRUE(std::isfinite(c.r) && std::isfinite(c.g) && std::isfinite(c.b) && std::isfinite(c.a))
          << u << " " << v;
    }
  }
}

}  // namespace
}  // namespace raycast
