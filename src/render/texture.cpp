#include "render/texture.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace raycast {

namespace {

constexpr double kTwoPi = 2 * std::numbers::pi;

// x mod 1 in [0, 1). x - floor(x) can round up to exactly 1 for a tiny
// negative x, and is NaN for a non-finite one: both map to 0.
double wrap01(double x) {
  const double f = x - std::floor(x);
  return f < 1 ? f : 0;
}

// Angle around the z axis as a fraction of a turn: atan2(y, x) / 2π + 0.5.
// Dividing by 2π (exactly twice π) keeps ±π at exactly ±0.5. On the axis
// atan2(±0, ±0) is 0 or ±π depending on the zeros' signs; pin it to 0.5.
double turn(double y, double x) {
  if (x == 0 && y == 0) return 0.5;
  return wrap01(std::atan2(y, x) / kTwoPi + 0.5);
}

// (x - lo) / (hi - lo) clamped to [0, 1]; 0 for an empty or infinite range.
double unit(double x, double lo, double hi) {
  const double extent = hi - lo;
  if (!(extent > 0) || !std::isfinite(extent)) return 0;
  return std::clamp((x - lo) / extent, 0.0, 1.0);
}

// Block face 0..5 = -x, +x, -y, +y, -z, +z of box b. Each face's (t_u, t_v)
// satisfies t_u × t_v = -(outward normal): with v growing down the image
// (row 0 at v = 0), image right × image down points into the surface, so
// the picture reads unmirrored from outside (see the header's table).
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

Uv sphere_uv(const Vec3& p) {
  // The colatitude of the radial projection, so a point a rounding error off
  // the surface still gets a v in range; the centre (no direction) gets 0.5.
  const double len = length(p);
  const double c = len > 0 ? std::clamp(p.z / len, -1.0, 1.0) : 0.0;
  return {turn(p.y, p.x), std::acos(c) / std::numbers::pi};
}

Uv cylinder_uv(const double* prm, uint32_t face, const Vec3& p) {
  const double h = prm[0];
  if (face == 0) return {turn(p.y, p.x), unit(p.z, 0, h)};
  const double rmax = std::max(prm[1], prm[2]);
  if (!(rmax > 0)) return {0.5, 0.5};
  // Clamped: a point a rounding error outside the rim stays in [0, 1].
  const double s = 0.5 / rmax;
  return {std::clamp(0.5 + p.x * s, 0.0, 1.0), std::clamp(0.5 + p.y * s, 0.0, 1.0)};
}

Uv torus_uv(double major, const Vec3& p) {
  // Tube angle φ = atan2(z, ρ - R) of the standard parametrisation
  // ((R + r cos φ) cos θ, (R + r cos φ) sin θ, r sin φ).
  const double rho = std::hypot(p.x, p.y);
  return {turn(p.y, p.x), wrap01(std::atan2(p.z, rho - major) / kTwoPi)};
}

Uv halfspace_uv(const double* prm, const Vec3& p) {
  Vec3 n = normalize(Vec3{prm[0], prm[1], prm[2]});
  if (!(dot(n, n) > 0) || !is_finite(n)) n = {0, 0, 1};
  // Duff, Burgess, Christensen, Hery, Kensler, Liani, Villemin 2017,
  // "Building an Orthonormal Basis, Revisited", JCGT 6(1), listing 3:
  // branch-free apart from the sign, no singularity on the sphere.
  const double sign = std::copysign(1.0, n.z);
  const double a = -1 / (sign + n.z);
  const double b = n.x * n.y * a;
  const Vec3 t1{1 + sign * n.x * n.x * a, sign * b, -sign * n.x};
  const Vec3 b2{b, sign + n.y * n.y * a, -n.y};
  // Duff's b1 × b2 = n; v runs along -b2 so that t1 × t2 = -n, the block
  // faces' unmirrored handedness (n = +z gives the block's +z face axes).
  return {dot(p, t1), -dot(p, b2)};
}

Uv mesh_uv(const Mesh& mesh, uint32_t face, const Vec3& p) {
  if (face >= mesh.triangles().size()) return {};
  const Vec3 n = mesh.triangle_normal(face);
  int axis = 2;
  if (std::abs(n.x) > std::abs(n[axis])) axis = 0;
  if (std::abs(n.y) > std::abs(n[axis])) axis = 1;
  // The block face of the dominant axis and its sign keeps the projection
  // unmirrored seen from outside, like the block's own faces.
  const uint32_t box_face = static_cast<uint32_t>(2 * axis + (n[axis] > 0 ? 1 : 0));
  return box_face_uv(mesh.bounds(), box_face, p);
}

// Sign-safe parity of an integer-valued double (fmod keeps the sign, so -1
// is odd too); no conversion to an integer type that could overflow.
bool odd(double integral) { return std::fmod(integral, 2.0) != 0; }

// Distance of x from the nearest integer, in [0, 0.5]; NaN stays NaN.
double from_integer(double x) {
  const double f = x - std::floor(x);
  return std::min(f, 1 - f);
}

Color sample_image(const ImageF& img, const Uv& uv, const Color& base) {
  const int w = img.width, h = img.height, c = img.channels;
  if (w <= 0 || h <= 0 || c <= 0 ||
      img.data.size() < static_cast<size_t>(w) * static_cast<size_t>(h) * static_cast<size_t>(c))
    return base;
  // Texel (i, j) has its centre at ((i + 0.5) / w, (j + 0.5) / h), row 0 on
  // top. Wrapping first bounds tx to [-0.5, w - 0.5], so the int conversions
  // below are safe for any uv.
  const double tx = wrap01(uv.u) * w - 0.5, ty = wrap01(uv.v) * h - 0.5;
  const double fx0 = std::floor(tx), fy0 = std::floor(ty);
  const double fx = tx - fx0, fy = ty - fy0;
  int x0 = static_cast<int>(fx0), y0 = static_cast<int>(fy0);
  if (x0 < 0) x0 += w;
  if (y0 < 0) y0 += h;
  const int x1 = x0 + 1 < w ? x0 + 1 : 0, y1 = y0 + 1 < h ? y0 + 1 : 0;
  auto texel = [&](int x, int y) {
    return img.data.data() + (static_cast<size_t>(y) * static_cast<size_t>(w) + static_cast<size_t>(x)) *
                                 static_cast<size_t>(c);
  };
  const float* t00 = texel(x0, y0);
  const float* t10 = texel(x1, y0);
  const float* t01 = texel(x0, y1);
  const float* t11 = texel(x1, y1);
  auto lerp2 = [&](int k) {
    const double top = t00[k] + fx * (t10[k] - t00[k]);
    const double bottom = t01[k] + fx * (t11[k] - t01[k]);
    return top + fy * (bottom - top);
  };
  double r, g, b, a = 1;
  if (c >= 3) {
    r = lerp2(0);
    g = lerp2(1);
    b = lerp2(2);
    if (c >= 4) a = lerp2(3);
  } else {
    r = g = b = lerp2(0);
    if (c == 2) a = lerp2(1);
  }
  return {r * base.r, g * base.g, b * base.b, a * base.a};
}

}  // namespace

Uv primitive_uv(const Primitive& prim, PrimitiveShapes shapes, uint32_t face, const Vec3& local_point) {
  const Vec3& p = local_point;
  switch (prim.type) {
    case PrimitiveType::kBlock:
      return box_face_uv(prim.local_box, face, p);
    case PrimitiveType::kSphere:
      return sphere_uv(p);
    case PrimitiveType::kCylinder:
      return face <= 2 ? cylinder_uv(prim.p, face, p) : Uv{};
    case PrimitiveType::kTorus:
      return torus_uv(prim.p[0], p);
    case PrimitiveType::kHalfspace:
      return halfspace_uv(prim.p, p);
    case PrimitiveType::kQuadric:
      if (face == 0)
        return {unit(p.x, prim.local_box.lo.x, prim.local_box.hi.x),
                unit(p.y, prim.local_box.lo.y, prim.local_box.hi.y)};
      return face <= 6 ? box_face_uv(prim.local_box, face - 1, p) : Uv{};
    case PrimitiveType::kMesh:
      return prim.mesh < shapes.meshes.size() ? mesh_uv(shapes.meshes[prim.mesh], face, p) : Uv{};
    case PrimitiveType::kRevolve: {
      if (prim.mesh >= shapes.profiles.size()) return {};
      const RevolveProfile& prof = shapes.profiles[prim.mesh];
      if (face >= prof.edges.size()) return {};
      // A plane z = const (annulus) has no z to map: its radius instead.
      if (prof.edges[face].kind == RevolveEdge::Kind::kAnnulus)
        return {turn(p.y, p.x), unit(std::hypot(p.x, p.y), 0, prof.rmax)};
      return {turn(p.y, p.x), unit(p.z, prof.zmin, prof.zmax)};
    }
  }
  return {};
}

Color sample_texture(const Texture& tex, const std::vector<ImageF>& images, const Uv& uv, const Color& base) {
  switch (tex.kind) {
    case Texture::Kind::kNone:
      return base;
    case Texture::Kind::kChecker: {
      // floor, not truncation: the cells either side of 0 differ in parity,
      // so there is no double-width square at the origin.
      const bool second = odd(std::floor(uv.u * tex.scale)) != odd(std::floor(uv.v * tex.scale));
      return second ? tex.color2 : base;
    }
    case Texture::Kind::kGrid: {
      const double half = 0.5 * tex.line_width;
      const bool line = from_integer(uv.u * tex.scale) < half || from_integer(uv.v * tex.scale) < half;
      return line ? tex.color2 : base;
    }
    case Texture::Kind::kImage:
      if (tex.image < 0 || static_cast<size_t>(tex.image) >= images.size()) return base;
      return sample_image(images[static_cast<size_t>(tex.image)], uv, base);
  }
  return base;
}

}  // namespace raycast
