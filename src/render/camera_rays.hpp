// Camera rays: a pinhole or a parallel camera (Roth's two camera models).
#pragma once

#include "math/vec.hpp"
#include "raycast/scene.hpp"

namespace raycast {

/// A camera set up for one image size: a ray per point of the image plane.
class CameraRays {
 public:
  CameraRays(const Camera& camera, int width, int height);

  /// The ray through image position (px, py) in pixels, (0, 0) the top-left
  /// corner of the top-left pixel. Directions are unit length, so t is a
  /// distance (depth maps are distances from the eye along the ray).
  void ray(double px, double py, Vec3& origin, Vec3& dir) const {
    const double sx = (2 * px / width_ - 1) * half_w_;
    const double sy = (1 - 2 * py / height_) * half_h_;
    if (ortho_) {
      origin = eye_ + right_ * sx + up_ * sy;
      dir = forward_;
    } else {
      origin = eye_;
      dir = normalize(forward_ + right_ * sx + up_ * sy);
    }
  }
  /// Perspective rays all start at the eye; orthographic ones on the image plane.
  bool orthographic() const { return ortho_; }
  const Vec3& eye() const { return eye_; }
  const Vec3& forward() const { return forward_; }
  const Vec3& right() const { return right_; }
  const Vec3& up() const { return up_; }

 private:
  Vec3 eye_, forward_, right_, up_;
  double half_w_, half_h_;  // half the image plane at distance 1 (perspective) or in world units (ortho)
  double width_, height_;
  bool ortho_;
};

}  // namespace raycast
