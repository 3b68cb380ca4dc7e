// raycast — the pieces the volume readers and writers share.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "raycast/volume.hpp"

namespace raycast::volume {

enum class VoxelType { kU8, kI8, kU16, kI16, kU32, kI32, kF32, kF64 };

/// "uint8" ... "float64"; throws std::invalid_argument for another name.
VoxelType parse_voxel_type(const std::string& name);
int voxel_bytes(VoxelType type);
std::string voxel_type_name(VoxelType type);

/// Throws raycast::Error for sizes below 1, above the limits, or a volume
/// index outside 0 .. nt − 1.
void check_dims(const std::string& file, int64_t nx, int64_t ny, int64_t nz, int64_t nt,
                const ReadOptions& options);
/// Throws raycast::Error for a singular voxel-to-world matrix.
void check_affine(const std::string& file, const Volume& volume);
/// Raw voxels → value · slope + inter, out.size() of them.
void convert_voxels(const std::vector<unsigned char>& bytes, VoxelType type, bool swap, double slope,
                    double inter, std::vector<float>& out);
/// Reads volume options.volume (of nx·ny·nz voxels, already set in `volume`)
/// from `offset` bytes into the file (gzip-compressed or not) into volume.data.
void read_payload(const std::string& file, uint64_t offset, VoxelType type, bool big_endian, double slope,
                  double inter, const ReadOptions& options, Volume& volume);

/// Throws raycast::Error naming the file when a voxel is NaN or infinite.
void check_finite(const std::string& file, const Volume& volume);
/// True for an existing folder.
bool is_directory(const std::string& path);

using Affine = std::array<std::array<double, 4>, 3>;
/// World → index: the inverse of the volume's affine.
Affine inverse_affine(const Volume& volume);
inline Vec3 apply_affine(const Affine& a, const Vec3& p) {
  return {a[0][0] * p.x + a[0][1] * p.y + a[0][2] * p.z + a[0][3],
          a[1][0] * p.x + a[1][1] * p.y + a[1][2] * p.z + a[1][3],
          a[2][0] * p.x + a[2][1] * p.y + a[2][2] * p.z + a[2][3]};
}

/// Trilinear interpolation at an index-space point, clamped to the box of
/// the voxel centres, in voxels of type T (float, or uint16 offsets).
template <typename T>
inline float trilinear_at(const T* data, int nx, int ny, int nz, const Vec3& p) {
  const double x = std::clamp(p.x, 0.0, static_cast<double>(nx - 1));
  const double y = std::clamp(p.y, 0.0, static_cast<double>(ny - 1));
  const double z = std::clamp(p.z, 0.0, static_cast<double>(nz - 1));
  const int i = std::min(static_cast<int>(x), std::max(nx - 2, 0));
  const int j = std::min(static_cast<int>(y), std::max(ny - 2, 0));
  const int k = std::min(static_cast<int>(z), std::max(nz - 2, 0));
  const float fx = static_cast<float>(x - i), fy = static_cast<float>(y - j), fz = static_cast<float>(z - k);
  const size_t sy = static_cast<size_t>(nx), sz = sy * static_cast<size_t>(ny);
  const size_t ox = nx > 1 ? 1 : 0, oy = ny > 1 ? sy : 0, oz = nz > 1 ? sz : 0;
  const T* d = data + static_cast<size_t>(i) + static_cast<size_t>(j) * sy + static_cast<size_t>(k) * sz;
  const float d000 = static_cast<float>(d[0]), d100 = static_cast<float>(d[ox]);
  const float d010 = static_cast<float>(d[oy]), d110 = static_cast<float>(d[oy + ox]);
  const float d001 = static_cast<float>(d[oz]), d101 = static_cast<float>(d[oz + ox]);
  const float d011 = static_cast<float>(d[oz + oy]), d111 = static_cast<float>(d[oz + oy + ox]);
  const float c00 = d000 + fx * (d100 - d000);
  const float c10 = d010 + fx * (d110 - d010);
  const float c01 = d001 + fx * (d101 - d001);
  const float c11 = d011 + fx * (d111 - d011);
  const float c0 = c00 + fy * (c10 - c00);
  const float c1 = c01 + fy * (c11 - c01);
  return c0 + fz * (c1 - c0);
}

inline float trilinear(const Volume& vol, const Vec3& p) {
  return trilinear_at(vol.data.data(), vol.nx, vol.ny, vol.nz, p);
}

}  // namespace raycast::volume
