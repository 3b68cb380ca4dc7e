// Affine 4x4 homogeneous transforms (Roth's combined transforms).
//
// A point is [x,y,z,1] and a direction [dx,dy,dz,0]; only the top three rows
// are stored because every transform in a scene is affine (bottom row
// [0,0,0,1]). Normals transform by the inverse transpose.
#pragma once

#include <array>
#include <optional>

#include "math/vec.hpp"

namespace raycast {

/// A 4x4 affine matrix, row-major, the bottom row implicitly [0 0 0 1].
struct Mat4 {
  std::array<std::array<double, 4>, 3> m{{{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}}};

  static Mat4 identity() { return {}; }
  static Mat4 translate(const Vec3& t);
  static Mat4 scale(const Vec3& s);
  /// Rotation by `degrees` about the unit-or-not `axis` through the origin
  /// (right-handed: counter-clockwise looking down the axis towards the origin).
  static Mat4 rotate(double degrees, const Vec3& axis);
  /// OpenSCAD's rotate([ax,ay,az]): about X, then Y, then Z (R = Rz·Ry·Rx).
  static Mat4 rotate_xyz(const Vec3& degrees);
  /// Reflection through the plane through the origin with normal `n`.
  static Mat4 mirror(const Vec3& n);
  /// Shear: x += xy*y + xz*z, y += yx*x + yz*z, z += zx*x + zy*y.
  static Mat4 shear(double xy, double xz, double yx, double yz, double zx, double zy);

  Vec3 point(const Vec3& p) const {
    return {m[0][0] * p.x + m[0][1] * p.y + m[0][2] * p.z + m[0][3],
            m[1][0] * p.x + m[1][1] * p.y + m[1][2] * p.z + m[1][3],
            m[2][0] * p.x + m[2][1] * p.y + m[2][2] * p.z + m[2][3]};
  }
  Vec3 direction(const Vec3& d) const {
    return {m[0][0] * d.x + m[0][1] * d.y + m[0][2] * d.z, m[1][0] * d.x + m[1][1] * d.y + m[1][2] * d.z,
            m[2][0] * d.x + m[2][1] * d.y + m[2][2] * d.z};
  }
  /// Multiplies by the transpose of the linear part: with M = inverse, this
  /// maps a local normal to a world normal (unnormalised).
  Vec3 transpose_direction(const Vec3& n) const {
    return {m[0][0] * n.x + m[1][0] * n.y + m[2][0] * n.z, m[0][1] * n.x + m[1][1] * n.y + m[2][1] * n.z,
            m[0][2] * n.x + m[1][2] * n.y + m[2][2] * n.z};
  }
  double determinant3() const;
  /// The inverse, or nothing when the matrix is singular or nearly so (the
  /// linear part's determinant is tiny against the size of its entries).
  std::optional<Mat4> inverse() const;
  bool is_finite() const;
};

Mat4 operator*(const Mat4& a, const Mat4& b);

/// A transform with its inverse, cached once at build time.
struct Transform {
  Mat4 world_from_local;
  Mat4 local_from_world;

  /// Maps a local-frame normal to the world frame (inverse transpose), normalised.
  Vec3 normal_to_world(const Vec3& n_local) const {
    return normalize(local_from_world.transpose_direction(n_local));
  }
};

}  // namespace raycast
