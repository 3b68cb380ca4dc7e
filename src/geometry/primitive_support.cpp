#include "geometry/primitive_support.hpp"

#include "math/polynomial.hpp"

namespace raycast::primitive_support {

bool classification_range(const Box& box, const Vec3& o, const Vec3& d, double& t0, double& t1, double& mid) {
  // The whole line's range in the box, not [t0, t1]'s: the midpoint that
  // roots are computed about then does not depend on the query's range, so
  // a first-hit query with a shrinking t1 gets the very same crossings.
  double a = -kInf, b = kInf;
  if (!clip_to_box(box, o, d, a, b)) return false;
  mid = 0.5 * (a + b);
  const double margin =
      kClassificationMargin * (std::fabs(a) + std::fabs(b) + (b - a)) + tolerance::kMarginFloor;
  t0 = std::max(t0, a - margin);
  t1 = std::min(t1, b + margin);
  return t0 <= t1;
}

int add_quadratic_roots(double a, double b, double c, uint32_t face, double shift, Breakpoint* bp) {
  double roots[2];
  const int n = solve_quadratic(a, b, c, roots);
  for (int i = 0; i < n; ++i) bp[i] = {roots[i] + shift, face};
  return n;
}

double wrap01(double x) {
  const double f = x - std::floor(x);
  return f < 1 ? f : 0;
}

double turn(double y, double x) {
  // Dividing by 2π (exactly twice π) keeps ±π at exactly ±0.5. On the axis
  // atan2(±0, ±0) is 0 or ±π depending on the zeros' signs; pin it to 0.5.
  if (x == 0 && y == 0) return 0.5;
  return wrap01(std::atan2(y, x) / (2 * std::numbers::pi) + 0.5);
}

double unit(double x, double lo, double hi) {
  const double extent = hi - lo;
  if (!(extent > 0) || !std::isfinite(extent)) return 0;
  return std::clamp((x - lo) / extent, 0.0, 1.0);
}

// Each face's (t_u, t_v) satisfies t_u × t_v = -(outward normal): with v
// growing down the image (row 0 at v = 0), image right × image down points
// into the surface, so the picture reads unmirrored from outside.
Uv box_face_uv(const Box& b, uint32_t face, const Vec3& p) {
  const double ux = unit(p.x, b.lo.x, b.hi.x), uy = unit(p.y, b.lo.y, b.hi.y), uz = unit(p.z, b.lo.z, b.hi.z);
  switch (face) {
    case 0:
      return {1 - uy, 1 - uz};  // -x: (-y, -z)
    case 1:
      return {uy, 1 - uz};  // +x: (+y, -z)
    case 2:
      return {ux, 1 - uz};  // -y: (+x, -z)
    case 3:
      return {1 - ux, 1 - uz};  // +y: (-x, -z)
    case 4:
      return {ux, uy};  // -z: (+x, +y)
    case 5:
      return {ux, 1 - uy};  // +z: (+x, -y)
    default:
      return {};
  }
}

}  // namespace raycast::primitive_support
