#include "geometry/field/distance.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace raycast::field {

Point Emitter::affine(const Mat4& m, const Point& p) {
  Point out;
  for (size_t i = 0; i < 3; ++i) {
    Reg r = c(m.m[i][3]);
    for (size_t j = 0; j < 3; ++j)
      if (m.m[i][j] != 0) r = add(r, m.m[i][j] == 1 ? p[j] : mul(c(m.m[i][j]), p[j]));
    out[i] = r;
  }
  return out;
}

double largest_singular_value(const Mat4& m) {
  // The largest eigenvalue of the symmetric AᵀA by cyclic Jacobi rotations
  // (Golub & Van Loan, "Matrix Computations", 8.5), which converge to the
  // last bits for a 3x3.
  double s[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      s[i][j] = 0;
      for (int k = 0; k < 3; ++k) s[i][j] += m.m[k][i] * m.m[k][j];
    }
  for (int sweep = 0; sweep < 50; ++sweep) {
    double off = 0, diag = 0;
    for (int i = 0; i < 3; ++i) {
      diag += s[i][i] * s[i][i];
      for (int j = i + 1; j < 3; ++j) off += s[i][j] * s[i][j];
    }
    if (!(off > 1e-32 * diag)) break;
    for (int p = 0; p < 3; ++p)
      for (int q = p + 1; q < 3; ++q) {
        if (s[p][q] == 0) continue;
        const double theta = (s[q][q] - s[p][p]) / (2 * s[p][q]);
        const double t = (theta >= 0 ? 1 : -1) / (std::fabs(theta) + std::sqrt(theta * theta + 1));
        const double c = 1 / std::sqrt(t * t + 1), sn = t * c;
        for (int k = 0; k < 3; ++k) {  // S <- S J
          const double a = s[k][p], b = s[k][q];
          s[k][p] = c * a - sn * b;
          s[k][q] = sn * a + c * b;
        }
        for (int k = 0; k < 3; ++k) {  // S <- Jᵀ S
          const double a = s[p][k], b = s[q][k];
          s[p][k] = c * a - sn * b;
          s[q][k] = sn * a + c * b;
        }
      }
  }
  const double top = std::max({s[0][0], s[1][1], s[2][2], 0.0});
  return std::sqrt(top) * (1 + 1e-9);  // the rotations' rounding, generously
}

namespace {
// The distance to a box of half extents h about the origin, rounded by r
// (the box shrunk by r, then r subtracted): exact.
Reg centred_box(Emitter& e, const Point& p, const Vec3& h, double r) {
  Reg q[3];
  for (size_t i = 0; i < 3; ++i) q[i] = e.sub(e.abs(p[i]), e.c(h[static_cast<int>(i)] - r));
  const Reg outside = e.length(e.max(q[0], e.c(0)), e.max(q[1], e.c(0)), e.max(q[2], e.c(0)));
  const Reg inside = e.min(e.max(q[0], e.max(q[1], q[2])), e.c(0));
  return e.sub(e.add(outside, inside), e.c(r));
}
Point moved(Emitter& e, const Point& p, const Vec3& by) {
  return {e.sub(p[0], e.c(by.x)), e.sub(p[1], e.c(by.y)), e.sub(p[2], e.c(by.z))};
}
}  // namespace

Reg rounded_box(Emitter& e, const Point& p, const Vec3& size, double r, bool center) {
  const Point q = center ? p : moved(e, p, size * 0.5);
  return centred_box(e, q, size * 0.5, r);
}

Reg box(Emitter& e, const Point& p, const Vec3& lo, const Vec3& hi) {
  return centred_box(e, moved(e, p, (lo + hi) * 0.5), (hi - lo) * 0.5, 0);
}

Reg capsule(Emitter& e, const Point& p, const Vec3& a, const Vec3& b, double r) {
  const Vec3 ab = b - a;
  const double len2 = dot(ab, ab);
  const Point pa = moved(e, p, a);
  if (!(len2 > 0)) return e.sub(e.length(pa[0], pa[1], pa[2]), e.c(r));
  // h = clamp(dot(pa, ab) / |ab|², 0, 1); distance = |pa - h ab| - r.
  Reg along = e.mul(pa[0], e.c(ab.x / len2));
  along = e.add(along, e.mul(pa[1], e.c(ab.y / len2)));
  along = e.add(along, e.mul(pa[2], e.c(ab.z / len2)));
  const Reg h = e.clamp(along, 0, 1);
  Reg q[3];
  for (size_t i = 0; i < 3; ++i) q[i] = e.sub(pa[i], e.mul(h, e.c(ab[static_cast<int>(i)])));
  return e.sub(e.length(q[0], q[1], q[2]), e.c(r));
}

Reg ellipsoid(Emitter& e, const Point& p, const Vec3& radii) {
  Reg a[3], b[3];
  for (size_t i = 0; i < 3; ++i) {
    const double r = radii[static_cast<int>(i)];
    a[i] = e.mul(p[i], e.c(1 / r));
    b[i] = e.mul(p[i], e.c(1 / (r * r)));
  }
  const Reg k0 = e.length(a[0], a[1], a[2]), k1 = e.length(b[0], b[1], b[2]);
  return e.div(e.mul(k0, e.sub(k0, e.c(1))), k1);
}

Reg rounded_cylinder(Emitter& e, const Point& p, double r, double h, double rounding, bool center) {
  const Reg z = center ? p[2] : e.sub(p[2], e.c(h / 2));
  const Reg dr = e.sub(e.length(p[0], p[1]), e.c(r - rounding));
  const Reg dz = e.sub(e.abs(z), e.c(h / 2 - rounding));
  const Reg outside = e.length(e.max(dr, e.c(0)), e.max(dz, e.c(0)));
  const Reg inside = e.min(e.max(dr, dz), e.c(0));
  return e.sub(e.add(outside, inside), e.c(rounding));
}

Reg gyroid(Emitter& e, const Point& p, double period, double thickness) {
  const double k = 2 * std::numbers::pi / period;
  Reg s[3], co[3];
  for (size_t i = 0; i < 3; ++i) {
    const Reg kx = e.mul(p[i], e.c(k));
    s[i] = e.sin(kx);
    co[i] = e.cos(kx);
  }
  // g and its gradient / k, term by term.
  const Reg g = e.add(e.add(e.mul(s[0], co[1]), e.mul(s[1], co[2])), e.mul(s[2], co[0]));
  const Reg gx = e.sub(e.mul(co[0], co[1]), e.mul(s[2], s[0]));
  const Reg gy = e.sub(e.mul(co[1], co[2]), e.mul(s[0], s[1]));
  const Reg gz = e.sub(e.mul(co[2], co[0]), e.mul(s[1], s[2]));
  const Reg grad = e.mul(e.length(gx, gy, gz), e.c(k));
  return e.sub(e.div(e.abs(g), grad), e.c(thickness / 2));
}

Reg sphere(Emitter& e, const Point& p, double r) { return e.sub(e.length(p[0], p[1], p[2]), e.c(r)); }

Reg cone(Emitter& e, const Point& p, double r1, double r2, double h) {
  // The frustum z in [0, h], radius r1 at 0 to r2 at h: the larger of the
  // slanted side's and the caps' signed distances (a bound: exact inside
  // and off the side, shorter than the true distance past the rims).
  // A cylinder: the exact distance (the rounded cylinder's, rounding 0),
  // which the side-or-caps maximum is not past the rims.
  if (r1 == r2) return rounded_cylinder(e, p, r1, h, 0, false);
  const Reg rho = e.length(p[0], p[1]);
  const double slope = (r2 - r1) / h, norm = std::sqrt(1 + slope * slope);
  const Reg side = e.div(e.sub(rho, e.add(e.c(r1), e.mul(e.c(slope), p[2]))), e.c(norm));
  const Reg caps = e.sub(e.abs(e.sub(p[2], e.c(h / 2))), e.c(h / 2));
  return e.max(side, caps);
}

Reg torus(Emitter& e, const Point& p, double major, double minor) {
  return e.sub(e.length(e.sub(e.length(p[0], p[1]), e.c(major)), p[2]), e.c(minor));
}

Reg smooth_union(Emitter& e, Reg a, Reg b, double r) {
  if (!(r > 0)) return e.min(a, b);
  const Reg h = e.div(e.max(e.sub(e.c(r), e.abs(e.sub(a, b))), e.c(0)), e.c(r));
  return e.sub(e.min(a, b), e.mul(e.sq(h), e.c(r / 4)));
}
Reg smooth_intersection(Emitter& e, Reg a, Reg b, double r) {
  return e.neg(smooth_union(e, e.neg(a), e.neg(b), r));
}
Reg smooth_difference(Emitter& e, Reg a, Reg b, double r) { return smooth_intersection(e, a, e.neg(b), r); }

Point twist(Emitter& e, const Point& p, double degrees_per_unit) {
  const Reg angle = e.mul(p[2], e.c(-degrees_per_unit * std::numbers::pi / 180));
  const Reg c = e.cos(angle), s = e.sin(angle);
  return {e.sub(e.mul(c, p[0]), e.mul(s, p[1])), e.add(e.mul(s, p[0]), e.mul(c, p[1])), p[2]};
}

Point bend(Emitter& e, const Point& p, double radius) {
  const Reg in = e.sub(e.c(radius), p[2]);  // towards the centre line
  const Reg theta = e.atan2(p[0], radius > 0 ? in : e.neg(in));
  const Reg rho = e.length(p[0], in);
  const Reg x = e.mul(theta, e.c(std::fabs(radius)));
  const Reg z = radius > 0 ? e.sub(e.c(radius), rho) : e.add(e.c(radius), rho);
  return {x, p[1], z};
}

}  // namespace raycast::field
