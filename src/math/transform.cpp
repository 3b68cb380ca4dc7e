#include "math/transform.hpp"

#include <cmath>
#include <numbers>

namespace raycast {

Mat4 Mat4::translate(const Vec3& t) {
  Mat4 r;
  r.m[0][3] = t.x;
  r.m[1][3] = t.y;
  r.m[2][3] = t.z;
  return r;
}

Mat4 Mat4::scale(const Vec3& s) {
  Mat4 r;
  r.m[0][0] = s.x;
  r.m[1][1] = s.y;
  r.m[2][2] = s.z;
  return r;
}

namespace {
// cos and sin of an angle in degrees, exact at multiples of 90 degrees so
// that rotate([0,0,90]) is an exact permutation (as OpenSCAD does).
void cos_sin_degrees(double degrees, double& c, double& s) {
  const double q = degrees / 90.0;
  if (q == std::floor(q) && std::fabs(q) < 1e15) {
    const long k = ((static_cast<long>(q) % 4) + 4) % 4;
    static constexpr double kCos[4] = {1, 0, -1, 0};
    static constexpr double kSin[4] = {0, 1, 0, -1};
    c = kCos[k];
    s = kSin[k];
    return;
  }
  const double rad = degrees * std::numbers::pi / 180.0;
  c = std::cos(rad);
  s = std::sin(rad);
}
}  // namespace

Mat4 Mat4::rotate(double degrees, const Vec3& axis) {
  const Vec3 u = normalize(axis);
  double c, s;
  cos_sin_degrees(degrees, c, s);
  const double t = 1 - c;
  // Rodrigues' rotation formula as a matrix.
  Mat4 r;
  r.m[0] = {t * u.x * u.x + c, t * u.x * u.y - s * u.z, t * u.x * u.z + s * u.y, 0};
  r.m[1] = {t * u.x * u.y + s * u.z, t * u.y * u.y + c, t * u.y * u.z - s * u.x, 0};
  r.m[2] = {t * u.x * u.z - s * u.y, t * u.y * u.z + s * u.x, t * u.z * u.z + c, 0};
  return r;
}

Mat4 Mat4::rotate_xyz(const Vec3& degrees) {
  return rotate(degrees.z, {0, 0, 1}) * rotate(degrees.y, {0, 1, 0}) * rotate(degrees.x, {1, 0, 0});
}

Mat4 Mat4::mirror(const Vec3& n) {
  const Vec3 u = normalize(n);
  // Householder reflection I - 2 u u^T.
  Mat4 r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r.m[i][j] = (i == j ? 1.0 : 0.0) - 2 * u[i] * u[j];
  return r;
}

Mat4 Mat4::shear(double xy, double xz, double yx, double yz, double zx, double zy) {
  Mat4 r;
  r.m[0][1] = xy;
  r.m[0][2] = xz;
  r.m[1][0] = yx;
  r.m[1][2] = yz;
  r.m[2][0] = zx;
  r.m[2][1] = zy;
  return r;
}

Mat4 operator*(const Mat4& a, const Mat4& b) {
  Mat4 r;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 4; ++j) {
      double v = a.m[i][0] * b.m[0][j] + a.m[i][1] * b.m[1][j] + a.m[i][2] * b.m[2][j];
      if (j == 3) v += a.m[i][3];
      r.m[i][j] = v;
    }
  }
  return r;
}

double Mat4::determinant3() const {
  return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
         m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
         m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
}

bool Mat4::is_finite() const {
  for (const auto& row : m)
    for (double v : row)
      if (!std::isfinite(v)) return false;
  return true;
}

std::optional<Mat4> Mat4::inverse() const {
  // Work on the linear part scaled to entries of at most 1, so that neither
  // scale(1e300) overflows the determinant nor scale(1e-6) underflows it.
  double big = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) big = std::max(big, std::fabs(m[i][j]));
  if (!(big > 0) || !std::isfinite(big)) return std::nullopt;
  Mat4 a = *this;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) a.m[i][j] /= big;
  const double det = a.determinant3();
  // Compare against the product of the column norms (Hadamard's bound), so
  // the test is scale-free: scale(1e-6) is fine, a flattened matrix is not.
  double bound = 1;
  for (int j = 0; j < 3; ++j)
    bound *= std::sqrt(a.m[0][j] * a.m[0][j] + a.m[1][j] * a.m[1][j] + a.m[2][j] * a.m[2][j]);
  if (!std::isfinite(det) || bound == 0 || std::fabs(det) <= 1e-12 * bound) return std::nullopt;
  const double inv_det = 1.0 / (det * big);  // the inverse of the unscaled matrix is adj(a) / (det(a)·big)
  Mat4 r;
  r.m[0][0] = (a.m[1][1] * a.m[2][2] - a.m[1][2] * a.m[2][1]) * inv_det;
  r.m[0][1] = (a.m[0][2] * a.m[2][1] - a.m[0][1] * a.m[2][2]) * inv_det;
  r.m[0][2] = (a.m[0][1] * a.m[1][2] - a.m[0][2] * a.m[1][1]) * inv_det;
  r.m[1][0] = (a.m[1][2] * a.m[2][0] - a.m[1][0] * a.m[2][2]) * inv_det;
  r.m[1][1] = (a.m[0][0] * a.m[2][2] - a.m[0][2] * a.m[2][0]) * inv_det;
  r.m[1][2] = (a.m[0][2] * a.m[1][0] - a.m[0][0] * a.m[1][2]) * inv_det;
  r.m[2][0] = (a.m[1][0] * a.m[2][1] - a.m[1][1] * a.m[2][0]) * inv_det;
  r.m[2][1] = (a.m[0][1] * a.m[2][0] - a.m[0][0] * a.m[2][1]) * inv_det;
  r.m[2][2] = (a.m[0][0] * a.m[1][1] - a.m[0][1] * a.m[1][0]) * inv_det;
  const Vec3 t{m[0][3], m[1][3], m[2][3]};
  const Vec3 it = r.direction(t);
  r.m[0][3] = -it.x;
  r.m[1][3] = -it.y;
  r.m[2][3] = -it.z;
  return r;
}

}  // namespace raycast
