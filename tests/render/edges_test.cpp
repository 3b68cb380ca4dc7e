// Line drawings against projected truth: a cube's nine edges, a sphere's
// circle, a drilled hole's two rims; the coherent method against one ray per
// pixel for every primitive, operator and camera; hidden edges; threads.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <raycast/edges.hpp>
#include <raycast/render.hpp>
#include <string>
#include <vector>

namespace raycast {
namespace {

constexpr double kPi = std::numbers::pi;

Camera ortho_camera(Vec3 eye, Vec3 center, double height, Vec3 up = {0, 0, 1}) {
  Camera c;
  c.present = true;
  c.eye = eye;
  c.center = center;
  c.up = up;
  c.orthographic = true;
  c.height = height;
  return c;
}

Camera perspective_camera(Vec3 eye, Vec3 center, double fov) {
  Camera c;
  c.present = true;
  c.eye = eye;
  c.center = center;
  c.fov = fov;
  return c;
}

// World point to image point, written out from the camera model (the
// inverse of CameraRays::ray) so the test does not lean on the code under test.
ImagePoint project(const Camera& c, int w, int h, const Vec3& p) {
  const Vec3 f = normalize(c.center - c.eye);
  const Vec3 r = normalize(cross(f, c.up));
  const Vec3 u = cross(r, f);
  const Vec3 v = p - c.eye;
  const double half_h = c.orthographic ? c.height / 2 : std::tan(c.fov * kPi / 360);
  const double half_w = half_h * w / h;
  double sx = dot(v, r), sy = dot(v, u);
  if (!c.orthographic) {
    sx /= dot(v, f);
    sy /= dot(v, f);
  }
  return {(sx / half_w + 1) * w / 2, (1 - sy / half_h) * h / 2};
}

double dist(ImagePoint a, ImagePoint b) { return std::hypot(a.x - b.x, a.y - b.y); }

// Distance from p to the segment ab.
double segment_distance(ImagePoint p, ImagePoint a, ImagePoint b) {
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double len2 = dx * dx + dy * dy;
  const double t = len2 > 0 ? std::clamp(((p.x - a.x) * dx + (p.y - a.y) * dy) / len2, 0.0, 1.0) : 0;
  return dist(p, {a.x + t * dx, a.y + t * dy});
}

// Distance from p to a closed polygon (a densely sampled curve).
double polygon_distance(ImagePoint p, const std::vector<ImagePoint>& poly) {
  double d = 1e300;
  for (size_t i = 0; i < poly.size(); ++i)
    d = std::min(d, segment_distance(p, poly[i], poly[(i + 1) % poly.size()]));
  return d;
}

// A circle of the world (centre, radius, in the plane z = const) seen in the view.
std::vector<ImagePoint> projected_circle(const Camera& c, int w, int h, Vec3 center, double r) {
  std::vector<ImagePoint> out;
  for (int i = 0; i < 2000; ++i) {
    const double a = 2 * kPi * i / 2000;
    out.push_back(project(c, w, h, center + Vec3{r * std::cos(a), r * std::sin(a), 0}));
  }
  return out;
}

// The largest distance from points along an element to a curve.
double element_distance(const EdgeElement& e, const std::vector<ImagePoint>& curve) {
  double worst = 0;
  for (int i = 0; i <= 64; ++i) {
    const double s = i / 64.0;
    const ImagePoint p = e.kind == EdgeElement::Kind::kLine
                             ? ImagePoint{e.a.x + s * (e.b.x - e.a.x), e.a.y + s * (e.b.y - e.a.y)}
                             : e.at(e.theta0 + s * e.sweep);
    worst = std::max(worst, polygon_distance(p, curve));
  }
  return worst;
}

int count(const EdgeDrawing& d, EdgeElement::Kind kind, bool hidden = false) {
  int n = 0;
  for (const EdgeElement& e : d.elements) n += e.kind == kind && e.hidden == hidden;
  return n;
}

struct CubeEdge {
  ImagePoint a, b;
};

// The projected edges of the cube [-1, 1]³ seen from direction `from`,
// split into those with a visible face on either side and the hidden rest.
void cube_edges(const Camera& c, int w, int h, std::vector<CubeEdge>& visible,
                std::vector<CubeEdge>& hidden) {
  const Vec3 to_eye = c.eye;  // the cube is centred at the origin
  for (int axis = 0; axis < 3; ++axis)
    for (int s1 = -1; s1 <= 1; s1 += 2)
      for (int s2 = -1; s2 <= 1; s2 += 2) {
        // The edge along `axis` at the other two coordinates s1, s2.
        Vec3 a, b, n1, n2;
        const int i1 = (axis + 1) % 3, i2 = (axis + 2) % 3;
        a[axis] = -1;
        b[axis] = 1;
        a[i1] = b[i1] = s1;
        a[i2] = b[i2] = s2;
        n1[i1] = s1;
        n2[i2] = s2;
        // Visible when one of its two faces faces the eye (the face's
        // plane is at distance 1 from the centre).
        const bool seen = dot(n1, to_eye) > 1 || dot(n2, to_eye) > 1;
        (seen ? visible : hidden).push_back({project(c, w, h, a), project(c, w, h, b)});
      }
}

// Every drawn line matches a distinct true edge, both ends within `tol`.
void expect_lines_match(const EdgeDrawing& d, const std::vector<CubeEdge>& truth, bool hidden, double tol) {
  std::vector<bool> used(truth.size(), false);
  for (const EdgeElement& e : d.elements) {
    if (e.hidden != hidden || e.kind != EdgeElement::Kind::kLine) continue;
    double best = 1e300;
    size_t best_i = 0;
    for (size_t i = 0; i < truth.size(); ++i) {
      const double err = std::min(std::max(dist(e.a, truth[i].a), dist(e.b, truth[i].b)),
                                  std::max(dist(e.a, truth[i].b), dist(e.b, truth[i].a)));
      if (err < best) {
        best = err;
        best_i = i;
      }
    }
    EXPECT_LT(best, tol) << "line (" << e.a.x << ", " << e.a.y << ") - (" << e.b.x << ", " << e.b.y << ")";
    EXPECT_FALSE(used[best_i]) << "two lines for one edge";
    used[best_i] = true;
  }
}

TEST(Edges, OrthographicCubeFromTheDiagonalIsNineSegments) {
  const Scene scene = Scene::from_string("cube(2, center = true);");
  EdgeOptions o;
  o.width = o.height = 300;
  o.camera = ortho_camera({10, -10, 10}, {0, 0, 0}, 4);  // direction (1, -1, 1)
  const EdgeDrawing d = draw_edges(scene, o);
  std::vector<CubeEdge> visible, hidden;
  cube_edges(*o.camera, o.width, o.height, visible, hidden);
  ASSERT_EQ(visible.size(), 9u);
  EXPECT_EQ(count(d, EdgeElement::Kind::kLine), 9);
  EXPECT_EQ(count(d, EdgeElement::Kind::kArc), 0);
  EXPECT_EQ(d.elements.size(), 9u);
  expect_lines_match(d, visible, false, 0.5);
  // The followed points themselves are on the edges to a small fraction of
  // a pixel (the binary search's 1/128 plus rounding).
  for (const EdgePolyline& pl : d.polylines)
    for (const ImagePoint& p : pl.points) {
      double best = 1e300;
      for (const CubeEdge& e : visible) best = std::min(best, segment_distance(p, e.a, e.b));
      EXPECT_LT(best, 0.02);
    }
}

TEST(Edges, PerspectiveCubeInGeneralPositionIsNineSegments) {
  const Scene scene = Scene::from_string("cube(2, center = true);");
  EdgeOptions o;
  o.width = 320;
  o.height = 240;
  o.camera = perspective_camera({7, -5, 4}, {0.1, 0.2, -0.1}, 35);
  const EdgeDrawing d = draw_edges(scene, o);
  std::vector<CubeEdge> visible, hidden;
  cube_edges(*o.camera, o.width, o.height, visible, hidden);
  EXPECT_EQ(d.elements.size(), 9u);
  EXPECT_EQ(count(d, EdgeElement::Kind::kLine), 9);
  expect_lines_match(d, visible, false, 0.5);
}

TEST(Edges, HiddenEdgesOfACubeAreTheThreeAtTheFarCorner) {
  const Scene scene = Scene::from_string("cube(2, center = true);");
  EdgeOptions o;
  o.width = o.height = 240;
  o.camera = perspective_camera({7, -5, 4}, {0, 0, 0}, 35);
  o.hidden = true;
  const EdgeDrawing d = draw_edges(scene, o);
  std::vector<CubeEdge> visible, hidden;
  cube_edges(*o.camera, o.width, o.height, visible, hidden);
  ASSERT_EQ(hidden.size(), 3u);
  EXPECT_EQ(count(d, EdgeElement::Kind::kLine, false), 9);
  EXPECT_EQ(count(d, EdgeElement::Kind::kLine, true), 3);
  EXPECT_EQ(count(d, EdgeElement::Kind::kArc, true) + count(d, EdgeElement::Kind::kArc, false), 0);
  expect_lines_match(d, visible, false, 0.5);
  expect_lines_match(d, hidden, true, 0.5);
}

TEST(Edges, SphereSilhouetteIsACircle) {
  const Scene scene = Scene::from_string("sphere(1);");
  EdgeOptions o;
  o.width = o.height = 201;
  o.camera = ortho_camera({0, 0, 10}, {0, 0, 0}, 2.5, {0, 1, 0});
  const EdgeDrawing d = draw_edges(scene, o);
  ASSERT_EQ(d.elements.size(), 1u);
  const EdgeElement& e = d.elements[0];
  ASSERT_EQ(e.kind, EdgeElement::Kind::kArc);
  EXPECT_TRUE(e.closed());
  const double r = 201 / 2.5;  // pixels per unit, times the radius
  EXPECT_NEAR(e.center.x, 100.5, 0.5);
  EXPECT_NEAR(e.center.y, 100.5, 0.5);
  EXPECT_NEAR(e.rx, r, 0.5);
  EXPECT_NEAR(e.ry, r, 0.5);
  for (int i = 0; i < 360; ++i) EXPECT_NEAR(dist(e.at(2 * kPi * i / 360), {100.5, 100.5}), r, 0.5);
  ASSERT_EQ(d.polylines.size(), 1u);
  EXPECT_TRUE(d.polylines[0].closed);
  for (const ImagePoint& p : d.polylines[0].points) EXPECT_NEAR(dist(p, {100.5, 100.5}), r, 0.02);
}

TEST(Edges, OffCentreSphereInPerspectiveIsAnEllipse) {
  // A sphere's outline in a pinhole view is a conic: an ellipse off the axis.
  const Scene scene = Scene::from_string("translate([3, 0, 1]) sphere(1);");
  EdgeOptions o;
  o.width = 320;
  o.height = 240;
  o.camera = perspective_camera({0, -12, 0}, {0, 0, 0}, 40);
  const EdgeDrawing d = draw_edges(scene, o);
  ASSERT_EQ(d.elements.size(), 1u);
  const EdgeElement& e = d.elements[0];
  ASSERT_EQ(e.kind, EdgeElement::Kind::kArc);
  EXPECT_TRUE(e.closed());
  EXPECT_GT(std::max(e.rx, e.ry) / std::min(e.rx, e.ry), 1.01);
  for (const ImagePoint& p : d.polylines[0].points) {
    // On the ellipse: the distance to points of the element is small.
    double best = 1e300;
    for (int i = 0; i < 2000; ++i) best = std::min(best, dist(p, e.at(2 * kPi * i / 2000)));
    EXPECT_LT(best, 0.1);
  }
}

TEST(Edges, VerticalCylinderFromTheSideAboveIsTwoLinesAndTwoArcs) {
  const Scene scene = Scene::from_string("cylinder(r = 2, h = 4);");
  EdgeOptions o;
  o.width = o.height = 300;
  o.camera = perspective_camera({20, -20, 12}, {0, 0, 2}, 30);
  const EdgeDrawing d = draw_edges(scene, o);
  EXPECT_EQ(count(d, EdgeElement::Kind::kLine), 2);
  ASSERT_EQ(count(d, EdgeElement::Kind::kArc), 2);
  const std::vector<ImagePoint> top = projected_circle(*o.camera, 300, 300, {0, 0, 4}, 2);
  const std::vector<ImagePoint> bottom = projected_circle(*o.camera, 300, 300, {0, 0, 0}, 2);
  int closed = 0;
  for (const EdgeElement& e : d.elements) {
    if (e.kind != EdgeElement::Kind::kArc) continue;
    if (e.closed()) {
      ++closed;
      EXPECT_LT(element_distance(e, top), 0.5);  // the whole top rim
    } else {
      EXPECT_LT(element_distance(e, bottom), 0.5);  // the front half of the bottom rim
      EXPECT_NEAR(std::fabs(e.sweep), kPi, 0.3);
    }
  }
  EXPECT_EQ(closed, 1);
}

const char* kDrilledCube =
    "difference() { cube(10, center = true); cylinder(r = 3, h = 20, center = true); }";

// An element lying on the curve (within tol), of a good part of its length.
bool has_element_on(const EdgeDrawing& d, const std::vector<ImagePoint>& curve, bool hidden, double min_sweep,
                    double tol) {
  for (const EdgeElement& e : d.elements)
    if (e.kind == EdgeElement::Kind::kArc && e.hidden == hidden && std::fabs(e.sweep) >= min_sweep &&
        element_distance(e, curve) < tol)
      return true;
  return false;
}

TEST(Edges, DrilledCubeShowsTheHolesTwoEllipses) {
  const Scene scene = Scene::from_string(kDrilledCube);
  EdgeOptions o;
  o.width = o.height = 300;
  // Nearly from above: the top rim whole, the bottom rim seen through the hole.
  o.camera = ortho_camera({0, -4, 40}, {0, 0, 0}, 16);
  EdgeDrawing d = draw_edges(scene, o);
  EXPECT_TRUE(has_element_on(d, projected_circle(*o.camera, 300, 300, {0, 0, 5}, 3), false, 2 * kPi, 0.5));
  EXPECT_TRUE(has_element_on(d, projected_circle(*o.camera, 300, 300, {0, 0, -5}, 3), false, 1.0, 0.5));
  // From the automatic view the bottom rim is behind the wall of the hole:
  // it is there, whole, among the hidden edges.
  o.camera.reset();
  o.hidden = true;
  d = draw_edges(scene, o);
  const Camera& c = d.camera;
  EXPECT_TRUE(has_element_on(d, projected_circle(c, 300, 300, {0, 0, 5}, 3), false, 2 * kPi, 0.5));
  EXPECT_TRUE(has_element_on(d, projected_circle(c, 300, 300, {0, 0, -5}, 3), true, 2 * kPi, 0.5));
}

TEST(Edges, FlushBlocksOfAUnionDrawNoSeam) {
  // Two blocks side by side make one box: coplanar faces of different
  // primitives are one face of the solid.
  const Scene scene = Scene::from_string(
      "union() { translate([-1, -1, -1]) cube([1, 2, 2]); translate([0, -1, -1]) cube([1, 2, 2]); }");
  EdgeOptions o;
  o.width = o.height = 240;
  o.camera = perspective_camera({7, -5, 4}, {0, 0, 0}, 35);
  const EdgeDrawing d = draw_edges(scene, o);
  std::vector<CubeEdge> visible, hidden;
  cube_edges(*o.camera, o.width, o.height, visible, hidden);
  EXPECT_EQ(d.elements.size(), 9u);
  expect_lines_match(d, visible, false, 0.5);
}

struct Case {
  const char* name;
  const char* scene;
};

// Every primitive and operator, in both camera models: the coherent raster
// is the per-pixel one, for far fewer rays.
TEST(Edges, CoherentRasterEqualsPerPixelForEveryPrimitiveOperatorAndCamera) {
  const Case cases[] = {
      {"cube", "rotate([10, 20, 30]) cube([2, 1.5, 1], center = true);"},
      {"sphere", "sphere(1);"},
      {"cylinder", "cylinder(r = 1, h = 2, center = true);"},
      {"cone", "cylinder(r1 = 1, r2 = 0, h = 2, center = true);"},
      {"torus", "rotate([60, 0, 0]) torus(1.5, 0.5);"},
      {"halfspace", "intersection() { halfspace([0.3, 0.2, 1], 0.2); sphere(1.5); }"},
      {"quadric", "quadric([1, 1, 0, 0, 0, 0, 0, 0, -1, 0], [[-1.5, -1.5, 0], [1.5, 1.5, 2]]);"},
      {"polyhedron",
       "rotate([0, 0, 20]) polyhedron(points = [[-1, -1, -1], [1, -1, -1], [1, 1, -1], [-1, 1, -1], [0, 0, "
       "1]], "
       "faces = [[0, 1, 2, 3], [0, 4, 1], [1, 4, 2], [2, 4, 3], [3, 4, 0]]);"},
      {"union", "union() { cube(1.5, center = true); sphere(1); }"},
      {"intersection", "intersection() { cube(1.6, center = true); sphere(1); }"},
      {"difference",
       "difference() { cube(2, center = true); sphere(1.3); cylinder(r = 0.4, h = 3, center = true); }"},
  };
  for (const Case& c : cases) {
    const Scene scene = Scene::from_string(c.scene, c.name);
    for (const bool ortho : {false, true}) {
      EdgeOptions o;
      o.width = 160;
      o.height = 120;
      o.camera = automatic_camera(scene, 160.0 / 120, ortho);
      o.vector = false;
      const EdgeDrawing coherent = draw_edges(scene, o);
      o.method = EdgeMethod::kPerPixel;
      const EdgeDrawing brute = draw_edges(scene, o);
      SCOPED_TRACE(std::string(c.name) + (ortho ? " ortho" : " perspective"));
      EXPECT_EQ(brute.stats.rays, 160u * 120u);
      EXPECT_GT(brute.stats.edge_pixels, 50u);
      EXPECT_EQ(coherent.raster, brute.raster);
      EXPECT_LT(coherent.stats.rays, brute.stats.rays / 2);
    }
  }
}

TEST(Edges, VectorDrawingForEveryPrimitive) {
  // Each gives fitted elements close to its followed points.
  for (const char* text : {"sphere(1);", "rotate([60, 0, 0]) torus(1.5, 0.5);",
                           "quadric([1, 1, 0, 0, 0, 0, 0, 0, -1, 0], [[-1.5, -1.5, 0], [1.5, 1.5, 2]]);",
                           "intersection() { halfspace([0.3, 0.2, 1], 0.2); sphere(1.5); }",
                           "cylinder(r1 = 1, r2 = 0, h = 2, center = true);"}) {
    const Scene scene = Scene::from_string(text);
    EdgeOptions o;
    o.width = 200;
    o.height = 150;
    const EdgeDrawing d = draw_edges(scene, o);
    SCOPED_TRACE(text);
    EXPECT_FALSE(d.elements.empty());
    std::vector<ImagePoint> curve;
    for (const EdgeElement& e : d.elements)
      for (int i = 0; i <= 200; ++i) {
        const double s = i / 200.0;
        curve.push_back(e.kind == EdgeElement::Kind::kLine
                            ? ImagePoint{e.a.x + s * (e.b.x - e.a.x), e.a.y + s * (e.b.y - e.a.y)}
                            : e.at(e.theta0 + s * e.sweep));
      }
    // Every followed point lies near some fitted element.
    for (const EdgePolyline& pl : d.polylines)
      for (const ImagePoint& p : pl.points) {
        double best = 1e300;
        for (const ImagePoint& q : curve) best = std::min(best, dist(p, q));
        EXPECT_LT(best, 1.0);
      }
  }
}

TEST(Edges, RaysGrowWithEdgeLengthNotImageArea) {
  const Scene scene = Scene::from_string("sphere(1);");
  EdgeOptions o;
  o.vector = false;
  o.camera = ortho_camera({0, 0, 10}, {0, 0, 0}, 2.5, {0, 1, 0});
  o.width = o.height = 512;
  const EdgeStats small = draw_edges(scene, o).stats;
  o.width = o.height = 2048;
  const EdgeStats large = draw_edges(scene, o).stats;
  EXPECT_EQ(small.step, 8);
  EXPECT_EQ(large.step, 16);  // the grid has a bounded number of rays
  // 16 times the area, 4 times the outline.
  EXPECT_LT(static_cast<double>(large.rays) / small.rays, 4.5);
  EXPECT_LT(static_cast<double>(large.follow_rays) / small.follow_rays, 4.5);
  EXPECT_LT(large.rays, large.pixels / 100);
}

TEST(Edges, SameDrawingWhateverTheThreadCount) {
  const Scene scene = Scene::load_file(std::string(RAYCAST_SOURCE_DIR) + "/examples/ujoint.csg");
  EdgeOptions o;
  o.width = 320;
  o.height = 240;
  o.hidden = true;
  o.threads = 1;
  const EdgeDrawing a = draw_edges(scene, o);
  o.threads = 2;
  const EdgeDrawing b = draw_edges(scene, o);
  EXPECT_EQ(a.raster, b.raster);
  EXPECT_EQ(a.stats.rays, b.stats.rays);
  ASSERT_EQ(a.elements.size(), b.elements.size());
  for (size_t i = 0; i < a.elements.size(); ++i) {
    EXPECT_EQ(a.elements[i].a.x, b.elements[i].a.x);
    EXPECT_EQ(a.elements[i].b.y, b.elements[i].b.y);
    EXPECT_EQ(a.elements[i].kind, b.elements[i].kind);
  }
}

TEST(Edges, ImpossibleOptionsAreErrors) {
  const Scene scene = Scene::from_string("sphere(1);");
  EdgeOptions o;
  o.width = 0;
  EXPECT_THROW(draw_edges(scene, o), Error);
  o.width = 100;
  o.step = -1;
  EXPECT_THROW(draw_edges(scene, o), Error);
  o.step = 8;
  o.tolerance = -1;
  EXPECT_THROW(draw_edges(scene, o), Error);
}

TEST(Edges, EmptyViewAndTinyImages) {
  const Scene scene = Scene::from_string("sphere(1);");
  EdgeOptions o;
  o.width = o.height = 50;
  o.camera = perspective_camera({0, -10, 0}, {0, 10, 30}, 20);  // looking away
  EdgeDrawing d = draw_edges(scene, o);
  EXPECT_TRUE(d.elements.empty());
  EXPECT_EQ(d.stats.edge_pixels, 0u);
  o.camera.reset();
  o.width = 1;
  o.height = 40;
  d = draw_edges(scene, o);
  EXPECT_EQ(d.raster.size(), 40u);
  o.width = 40;
  o.height = 1;
  d = draw_edges(scene, o);
  EXPECT_EQ(d.raster.size(), 40u);
}

}  // namespace
}  // namespace raycast
