// Slices of a volume: a plane of voxels by index, or a world plane sampled
// trilinearly.
#include <fmt/format.h>

#include <cmath>
#include <limits>

#include "volume/volume_io.hpp"

namespace raycast::volume {

Slice index_slice(const Volume& vol, int axis, int index) {
  const int n[3] = {vol.nx, vol.ny, vol.nz};
  if (axis < 0 || axis > 2) throw Error("--slice: the axis must be i, j or k");
  if (index < 0 || index >= n[axis])
    throw Error(fmt::format("--slice: {}={} is outside the volume (0 to {})", "ijk"[axis], index, n[axis] - 1));
  Slice s;
  const int b = (axis + 1) % 3, c = (axis + 2) % 3;
  s.width = n[b];
  s.height = n[c];
  s.values.resize(static_cast<size_t>(s.width) * static_cast<size_t>(s.height));
  for (int y = 0; y < s.height; ++y)
    for (int x = 0; x < s.width; ++x) {
      int ijk[3];
      ijk[axis] = index;
      ijk[b] = x;
      ijk[c] = y;
      s.values[static_cast<size_t>(y) * static_cast<size_t>(s.width) + static_cast<size_t>(x)] =
          vol.at(ijk[0], ijk[1], ijk[2]);
    }
  return s;
}

Slice world_slice(const Volume& vol, int axis, double position, double pixel) {
  if (axis < 0 || axis > 2) throw Error("--slice: the axis must be x, y or z");
  // The world box of the voxel centres.
  Vec3 lo{1e300, 1e300, 1e300}, hi = -lo;
  for (int c = 0; c < 8; ++c) {
    const Vec3 w = vol.to_world({(c & 1) ? vol.nx - 1.0 : 0.0, (c & 2) ? vol.ny - 1.0 : 0.0,
                                 (c & 4) ? vol.nz - 1.0 : 0.0});
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], w[a]);
      hi[a] = std::max(hi[a], w[a]);
    }
  }
  if (position < lo[axis] - 1e-9 || position > hi[axis] + 1e-9)
    throw Error(fmt::format("--slice: {}={}mm is outside the volume ({:.6g} to {:.6g} mm)", "xyz"[axis], position,
                            lo[axis], hi[axis]));
  if (!(pixel > 0)) pixel = std::min({vol.spacing(0), vol.spacing(1), vol.spacing(2)});
  const int b = (axis + 1) % 3, c = (axis + 2) % 3;
  Slice s;
  s.width = std::max(1, static_cast<int>(std::floor((hi[b] - lo[b]) / pixel + 1e-9)) + 1);
  s.height = std::max(1, static_cast<int>(std::floor((hi[c] - lo[c]) / pixel + 1e-9)) + 1);
  if (static_cast<double>(s.width) * s.height > 1e8) throw Error("--slice: the slice would be too large");
  s.values.assign(static_cast<size_t>(s.width) * static_cast<size_t>(s.height),
                  std::numeric_limits<float>::quiet_NaN());
  const Affine inv = inverse_affine(vol);
  const double eps = 1e-6;
  for (int y = 0; y < s.height; ++y)
    for (int x = 0; x < s.width; ++x) {
      Vec3 w;
      w[axis] = position;
      w[b] = lo[b] + x * pixel;
      w[c] = lo[c] + y * pixel;
      const Vec3 p = apply_affine(inv, w);
      if (p.x < -eps || p.y < -eps || p.z < -eps || p.x > vol.nx - 1 + eps || p.y > vol.ny - 1 + eps ||
          p.z > vol.nz - 1 + eps)
        continue;
      s.values[static_cast<size_t>(y) * static_cast<size_t>(s.width) + static_cast<size_t>(x)] = trilinear(vol, p);
    }
  return s;
}

}  // namespace raycast::volume
