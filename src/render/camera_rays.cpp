#include "render/camera_rays.hpp"

#include <cmath>
#include <numbers>

namespace raycast {

CameraRays::CameraRays(const Camera& camera, int width, int height)
    : eye_(camera.eye),
      forward_(normalize(camera.center - camera.eye)),
      right_(normalize(cross(forward_, camera.up))),
      up_(cross(right_, forward_)),
      width_(width),
      height_(height),
      ortho_(camera.orthographic) {
  const double aspect = static_cast<double>(width) / height;
  half_h_ = ortho_ ? camera.height / 2 : std::tan(camera.fov * std::numbers::pi / 360);
  half_w_ = half_h_ * aspect;
}

}  // namespace raycast
