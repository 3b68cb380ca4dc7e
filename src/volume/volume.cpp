// The volume model, the NIfTI-1 writer, the Shepp–Logan phantom and the
// transfer functions.
#include <fmt/format.h>
#include <tbb/parallel_for.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>

#include "io/image.hpp"
#include "volume/volume_io.hpp"

namespace raycast::volume {

Vec3 Volume::to_world(const Vec3& p) const {
  const auto& a = affine;
  return {a[0][0] * p.x + a[0][1] * p.y + a[0][2] * p.z + a[0][3],
          a[1][0] * p.x + a[1][1] * p.y + a[1][2] * p.z + a[1][3],
          a[2][0] * p.x + a[2][1] * p.y + a[2][2] * p.z + a[2][3]};
}

double Volume::spacing(int axis) const {
  return std::sqrt(affine[0][axis] * affine[0][axis] + affine[1][axis] * affine[1][axis] +
                   affine[2][axis] * affine[2][axis]);
}

Affine inverse_affine(const Volume& v) {
  // The 3×3 part inverted by cofactors; the offset moved across.
  const auto& a = v.affine;
  const double det = a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) -
                     a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
                     a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
  double m[3][3];
  m[0][0] = (a[1][1] * a[2][2] - a[1][2] * a[2][1]) / det;
  m[0][1] = (a[0][2] * a[2][1] - a[0][1] * a[2][2]) / det;
  m[0][2] = (a[0][1] * a[1][2] - a[0][2] * a[1][1]) / det;
  m[1][0] = (a[1][2] * a[2][0] - a[1][0] * a[2][2]) / det;
  m[1][1] = (a[0][0] * a[2][2] - a[0][2] * a[2][0]) / det;
  m[1][2] = (a[0][2] * a[1][0] - a[0][0] * a[1][2]) / det;
  m[2][0] = (a[1][0] * a[2][1] - a[1][1] * a[2][0]) / det;
  m[2][1] = (a[0][1] * a[2][0] - a[0][0] * a[2][1]) / det;
  m[2][2] = (a[0][0] * a[1][1] - a[0][1] * a[1][0]) / det;
  Affine out{};
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out[r][c] = m[r][c];
    out[r][3] = -(m[r][0] * a[0][3] + m[r][1] * a[1][3] + m[r][2] * a[2][3]);
  }
  return out;
}

std::pair<float, float> Volume::range() const {
  if (data.empty()) return {0.0f, 0.0f};
  const auto [lo, hi] = std::minmax_element(data.begin(), data.end());
  return {*lo, *hi};
}

// ---------------------------------------------------------------- NIfTI-1 writer

namespace {

template <typename T>
void put(unsigned char* h, size_t at, T v) {
  std::memcpy(h + at, &v, sizeof(T));
}

}  // namespace

void write_nifti(const std::string& path, const Volume& vol, const std::string& type, double slope,
                 double inter) {
  VoxelType vt{};
  try {
    vt = parse_voxel_type(type);
  } catch (const std::invalid_argument&) {
    throw Error(FileLoc{path}, fmt::format("cannot write voxels of type '{}'", type));
  }
  if (vt != VoxelType::kF32 && vt != VoxelType::kU16 && vt != VoxelType::kI16 && vt != VoxelType::kU8)
    throw Error(FileLoc{path}, "the NIfTI writer writes float32, uint16, int16 or uint8");
  if (vol.nx > 32767 || vol.ny > 32767 || vol.nz > 32767)
    throw Error(FileLoc{path}, "NIfTI-1 sizes are at most 32767");
  unsigned char h[352] = {};
  put<int32_t>(h, 0, 348);
  const int16_t dims[8] = {3, static_cast<int16_t>(vol.nx), static_cast<int16_t>(vol.ny),
                           static_cast<int16_t>(vol.nz), 1, 1, 1, 1};
  for (int i = 0; i < 8; ++i) put<int16_t>(h, 40 + 2 * static_cast<size_t>(i), dims[i]);
  const int16_t code = vt == VoxelType::kF32 ? 16 : vt == VoxelType::kU16 ? 512 : vt == VoxelType::kI16 ? 4 : 2;
  put<int16_t>(h, 70, code);
  put<int16_t>(h, 72, static_cast<int16_t>(8 * voxel_bytes(vt)));
  put<float>(h, 76, 1.0f);
  for (int i = 0; i < 3; ++i) put<float>(h, 80 + 4 * static_cast<size_t>(i), static_cast<float>(vol.spacing(i)));
  put<float>(h, 108, 352.0f);
  put<float>(h, 112, static_cast<float>(slope));
  put<float>(h, 116, static_cast<float>(inter));
  h[123] = 2;                // mm
  put<int16_t>(h, 252, 0);   // no qform: the sform says it all
  put<int16_t>(h, 254, 1);   // sform: scanner
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c)
      put<float>(h, 280 + 16 * static_cast<size_t>(r) + 4 * static_cast<size_t>(c),
                 static_cast<float>(vol.affine[r][c]));
  const unsigned char magic[4] = {'n', '+', '1', 0};
  std::memcpy(h + 344, magic, sizeof magic);
  std::vector<unsigned char> bytes(vol.voxel_count() * static_cast<size_t>(voxel_bytes(vt)));
  for (size_t v = 0; v < vol.voxel_count(); ++v) {
    const double x = (vol.data[v] - inter) / slope;
    if (vt == VoxelType::kF32) {
      put<float>(bytes.data(), 4 * v, static_cast<float>(x));
    } else if (vt == VoxelType::kU16) {
      put<uint16_t>(bytes.data(), 2 * v, static_cast<uint16_t>(std::clamp(std::lround(x), 0L, 65535L)));
    } else if (vt == VoxelType::kI16) {
      put<int16_t>(bytes.data(), 2 * v, static_cast<int16_t>(std::clamp(std::lround(x), -32768L, 32767L)));
    } else {
      bytes[v] = static_cast<unsigned char>(std::clamp(std::lround(x), 0L, 255L));
    }
  }
  const bool gz = path.size() > 3 && path.compare(path.size() - 3, 3, ".gz") == 0;
  AtomicFile out(path);
  if (!gz) {
    std::fwrite(h, 1, sizeof h, out.stream());
    std::fwrite(bytes.data(), 1, bytes.size(), out.stream());
  } else {
    // One gzip member (RFC 1952) from deflate with a gzip wrapper (windowBits 15 + 16).
    z_stream z{};
    if (deflateInit2(&z, 6, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) != Z_OK)
      throw Error(FileLoc{path}, "zlib: cannot start compression");
    std::vector<unsigned char> buf(1 << 16);
    auto pump = [&](const unsigned char* data, size_t n, int flush) {
      z.next_in = const_cast<unsigned char*>(data);
      z.avail_in = static_cast<uInt>(n);
      do {
        z.next_out = buf.data();
        z.avail_out = static_cast<uInt>(buf.size());
        deflate(&z, flush);
        std::fwrite(buf.data(), 1, buf.size() - z.avail_out, out.stream());
      } while (z.avail_out == 0);
    };
    pump(h, sizeof h, Z_NO_FLUSH);
    for (size_t at = 0; at < bytes.size(); at += size_t{1} << 30)
      pump(bytes.data() + at, std::min(bytes.size() - at, size_t{1} << 30), Z_NO_FLUSH);
    pump(nullptr, 0, Z_FINISH);
    deflateEnd(&z);
  }
  out.commit();
}

// ---------------------------------------------------------------- Shepp–Logan

std::vector<Ellipsoid> shepp_logan_ellipsoids(double half) {
  // The 3-D Shepp–Logan head (Kak & Slaney, "Principles of Computerized
  // Tomographic Imaging", 1988, table 3.2; Euler angles as in Schabel's
  // phantom3d): centre, semi-axes (in units of the half-size) and angles
  // phi, theta, psi in degrees. The values here are Hounsfield-like, added
  // over a background of -1000 (air): skull 1000, brain 40, ventricles 0,
  // lesions 80.
  struct Row {
    double value, a, b, c, x, y, z, phi, theta, psi;
  };
  static const Row rows[10] = {
      {2000, .6900, .920, .810, 0, 0, 0, 0, 0, 0},       {-960, .6624, .874, .780, 0, -.0184, 0, 0, 0, 0},
      {-40, .1100, .310, .220, .22, 0, 0, -18, 0, 10},   {-40, .1600, .410, .280, -.22, 0, 0, 18, 0, 10},
      {40, .2100, .250, .410, 0, .35, -.15, 0, 0, 0},    {40, .0460, .046, .050, 0, .1, .25, 0, 0, 0},
      {40, .0460, .046, .050, 0, -.1, .25, 0, 0, 0},     {40, .0460, .023, .050, -.08, -.605, 0, 0, 0, 0},
      {40, .0230, .023, .020, 0, -.606, 0, 0, 0, 0},     {40, .0230, .046, .020, .06, -.605, 0, 0, 0, 0}};
  std::vector<Ellipsoid> out;
  const double deg = std::numbers::pi / 180;
  for (const Row& r : rows) {
    const double cf = std::cos(r.phi * deg), sf = std::sin(r.phi * deg);
    const double ct = std::cos(r.theta * deg), st = std::sin(r.theta * deg);
    const double cp = std::cos(r.psi * deg), sp = std::sin(r.psi * deg);
    Ellipsoid e;
    e.center = Vec3{r.x, r.y, r.z} * half;
    e.semi_axes = Vec3{r.a, r.b, r.c} * half;
    e.axes = {Vec3{cp * cf - ct * sf * sp, cp * sf + ct * cf * sp, sp * st},
              Vec3{-sp * cf - ct * sf * cp, -sp * sf + ct * cf * cp, cp * st}, Vec3{st * sf, -st * cf, ct}};
    e.value = r.value;
    out.push_back(e);
  }
  return out;
}

Volume shepp_logan(int n, double half, int supersample) {
  if (n < 2 || n > 2048) throw Error(fmt::format("phantom: size {} outside 2 to 2048", n));
  supersample = std::clamp(supersample, 1, 16);
  Volume vol;
  vol.nx = vol.ny = vol.nz = n;
  vol.source = "phantom";
  vol.voxel_type = "float32";
  const double h = 2 * half / n;
  vol.affine = {{{h, 0, 0, -half + 0.5 * h}, {0, h, 0, -half + 0.5 * h}, {0, 0, h, -half + 0.5 * h}}};
  vol.data.assign(vol.voxel_count(), -1000.0f);
  const int s = supersample;
  const double inv = 1.0 / (s * s * s);
  for (const Ellipsoid& e : shepp_logan_ellipsoids(half)) {
    // The voxels the ellipsoid's bounding box touches: extent along world axis
    // r is sqrt(sum over its axes of (semi · axis[r])²).
    int lo[3], hi[3];
    for (int r = 0; r < 3; ++r) {
      double ext = 0;
      for (int q = 0; q < 3; ++q) ext += std::pow(e.semi_axes[q] * e.axes[static_cast<size_t>(q)][r], 2);
      ext = std::sqrt(ext);
      lo[r] = std::max(0, static_cast<int>(std::floor((e.center[r] - ext + half) / h)) - 1);
      hi[r] = std::min(n - 1, static_cast<int>(std::floor((e.center[r] + ext + half) / h)) + 1);
    }
    if (lo[2] > hi[2]) continue;
    // In the ellipsoid's unit-sphere coordinates a voxel reaches at most
    // `reach` from its centre: only voxels that close to the surface are
    // supersampled, the others are wholly in or out.
    const double reach = 0.5 * std::sqrt(3.0) * h / std::min({e.semi_axes.x, e.semi_axes.y, e.semi_axes.z});
    auto q_at = [&](const Vec3& p) {
      const Vec3 d = p - e.center;
      double q = 0;
      for (int ax = 0; ax < 3; ++ax) {
        const double u = dot(e.axes[static_cast<size_t>(ax)], d) / e.semi_axes[ax];
        q += u * u;
      }
      return q;
    };
    tbb::parallel_for(lo[2], hi[2] + 1, [&](int k) {
      for (int j = lo[1]; j <= hi[1]; ++j)
        for (int i = lo[0]; i <= hi[0]; ++i) {
          const Vec3 c{-half + (i + 0.5) * h, -half + (j + 0.5) * h, -half + (k + 0.5) * h};
          const double r = std::sqrt(q_at(c));
          double fraction = 0;
          if (r <= 1 - reach) {
            fraction = 1;
          } else if (r < 1 + reach) {
            int inside = 0;
            for (int cz = 0; cz < s; ++cz)
              for (int cy = 0; cy < s; ++cy)
                for (int cx = 0; cx < s; ++cx) {
                  const Vec3 p{-half + (i + (cx + 0.5) / s) * h, -half + (j + (cy + 0.5) / s) * h,
                               -half + (k + (cz + 0.5) / s) * h};
                  inside += q_at(p) <= 1 ? 1 : 0;
                }
            fraction = inside * inv;
          }
          if (fraction > 0)
            vol.data[(static_cast<size_t>(k) * n + static_cast<size_t>(j)) * n + static_cast<size_t>(i)] +=
                static_cast<float>(e.value * fraction);
        }
    });
  }
  return vol;
}

// ---------------------------------------------------------------- transfer functions

std::vector<std::string> transfer_presets() { return {"ct-bone", "ct-soft", "mr"}; }

namespace {

TransferFunction preset(const std::string& name) {
  TransferFunction tf;
  tf.name = name;
  if (name == "ct-bone") {
    // Hounsfield units: nothing below cancellous bone, opaque cortical bone.
    tf.points = {{-1000, 0, 0, 0, 0},     {150, 0.55, 0.25, 0.15, 0}, {300, 0.9, 0.7, 0.55, 0.15},
                 {700, 1, 0.95, 0.85, 0.6}, {3000, 1, 1, 1, 0.9}};
  } else if (name == "ct-soft") {
    // Soft tissue (0 to 100 HU) faint and warm, bone bright.
    tf.points = {{-1000, 0, 0, 0, 0},          {-200, 0.5, 0.3, 0.2, 0},   {10, 0.8, 0.35, 0.3, 0.01},
                 {60, 0.95, 0.55, 0.45, 0.04}, {100, 1, 0.8, 0.7, 0.08},  {300, 1, 1, 0.95, 0.3},
                 {3000, 1, 1, 1, 0.6}};
  } else if (name == "mr") {
    // MR intensities have no absolute scale: fractions of the volume's range.
    tf.relative = true;
    tf.points = {{0, 0, 0, 0, 0},          {0.1, 0.3, 0.3, 0.4, 0},  {0.3, 0.6, 0.55, 0.6, 0.02},
                 {0.6, 0.95, 0.85, 0.75, 0.08}, {1, 1, 1, 1, 0.3}};
  }
  return tf;
}

}  // namespace

TransferFunction parse_transfer_function(const std::string& text, const std::string& file) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    // e.byte is 1-based; turn it into a line and column.
    int line = 1, col = 1;
    for (size_t i = 0; i + 1 < e.byte && i < text.size(); ++i) {
      if (text[i] == '\n') {
        ++line;
        col = 1;
      } else {
        ++col;
      }
    }
    std::string what = e.what();
    const size_t colon = what.find("; ");
    throw Error(FileLoc{file, line, col}, colon == std::string::npos ? what : what.substr(colon + 2));
  }
  auto bad = [&](const std::string& path, const std::string& msg) -> Error {
    return Error(FileLoc{file}, fmt::format("{}: {}", path, msg));
  };
  if (!j.is_object() || !j.contains("points")) throw bad("/", "expected an object with \"points\"");
  TransferFunction tf;
  tf.name = file;
  if (j.contains("relative")) {
    if (!j["relative"].is_boolean()) throw bad("/relative", "expected true or false");
    tf.relative = j["relative"].get<bool>();
  }
  const nlohmann::json& pts = j["points"];
  if (!pts.is_array() || pts.empty()) throw bad("/points", "expected a non-empty array of [value, r, g, b, opacity]");
  for (size_t i = 0; i < pts.size(); ++i) {
    const nlohmann::json& p = pts[i];
    const std::string path = fmt::format("/points/{}", i);
    if (!p.is_array() || p.size() != 5) throw bad(path, "expected [value, r, g, b, opacity]");
    double v[5];
    for (size_t c = 0; c < 5; ++c) {
      if (!p[c].is_number()) throw bad(fmt::format("{}/{}", path, c), "expected a number");
      v[c] = p[c].get<double>();
      if (!std::isfinite(v[c])) throw bad(fmt::format("{}/{}", path, c), "expected a finite number");
      if (c > 0 && (v[c] < 0 || v[c] > 1)) throw bad(fmt::format("{}/{}", path, c), "expected 0 to 1");
    }
    if (!tf.points.empty() && v[0] <= tf.points.back().value)
      throw bad(fmt::format("{}/0", path), "the values must increase from point to point");
    tf.points.push_back({v[0], v[1], v[2], v[3], v[4]});
  }
  return tf;
}

TransferFunction load_transfer_function(const std::string& name) {
  for (const std::string& p : transfer_presets())
    if (p == name) return preset(name);
  std::ifstream in(name, std::ios::binary);
  if (!in)
    throw Error(FileLoc{name}, fmt::format("not a preset ({}) and cannot open file: {}", "ct-bone, ct-soft, mr",
                                           std::strerror(errno)));
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  if (text.size() >= 3 && text.compare(0, 3, "\xEF\xBB\xBF") == 0) text.erase(0, 3);
  return parse_transfer_function(text, name);
}

}  // namespace raycast::volume
