// Scan readers: NIfTI-1/2 (.nii, .nii.gz), NRRD (.nrrd, .nhdr), MetaImage
// (.mha, .mhd) and raw voxels, into a float Volume in RAS+ millimetres.
//
// Facts used (no code taken from the reference implementations):
// - NIfTI-1: nifti1.h (NIfTI DFWG, 2004): the 348-byte header, sform
//   (srow_x/y/z) when sform_code > 0, else the quaternion qform when
//   qform_code > 0 (qfac in pixdim[0]), else pixdim scaling ("method 1");
//   xyzt_units & 7: 1 m, 2 mm, 3 µm. NIfTI-2: nifti2.h (2011), the same fields
//   widened to 64 bits in a 540-byte header.
// - NRRD: teem's "NRRD file format" page (format version 5): "key: value"
//   lines, a blank line before attached data; LPS spaces are negated in x, y.
// - MetaImage: ITK/VTK MetaIO documentation: "Key = Value", ElementDataFile
//   last; TransformMatrix holds the axis directions one after another, in LPS.
#include <fmt/format.h>
#include <zlib.h>

#include <algorithm>
#include <bit>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include "volume/volume_io.hpp"

namespace raycast::volume {

namespace {

[[noreturn]] void fail(const std::string& file, const std::string& message, int line = 0) {
  throw Error(FileLoc{file, line, line > 0 ? 1 : 0}, message);
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && lower(s.substr(s.size() - tail.size())) == tail;
}

std::string directory_of(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? std::string() : path.substr(0, slash + 1);
}

// A file read through zlib: gzread passes an uncompressed file through as it is.
class GzFile {
 public:
  GzFile(const std::string& path) : path_(path), f_(gzopen(path.c_str(), "rb")) {
    if (f_ == nullptr) fail(path, fmt::format("cannot open file: {}", std::strerror(errno)));
    gzbuffer(f_, 1 << 17);
  }
  ~GzFile() { gzclose(f_); }
  GzFile(const GzFile&) = delete;
  GzFile& operator=(const GzFile&) = delete;
  // Reads up to n bytes; returns how many (less at the end of the file).
  size_t read(void* out, size_t n) {
    size_t done = 0;
    char* p = static_cast<char*>(out);
    while (done < n) {
      const unsigned chunk = static_cast<unsigned>(std::min<size_t>(n - done, 1u << 30));
      const int got = gzread(f_, p + done, chunk);
      if (got < 0) {
        int code = 0;
        const char* msg = gzerror(f_, &code);
        fail(path_, fmt::format("cannot read file: {}", msg != nullptr ? msg : "zlib error"));
      }
      if (got == 0) break;
      done += static_cast<size_t>(got);
    }
    return done;
  }
  void skip(uint64_t n) {
    std::vector<char> buf(1 << 16);
    while (n > 0) {
      const size_t want = static_cast<size_t>(std::min<uint64_t>(n, buf.size()));
      if (read(buf.data(), want) != want) fail(path_, "truncated file: it ends before the voxel data");
      n -= want;
    }
  }

 private:
  std::string path_;
  gzFile f_;
};

}  // namespace

VoxelType parse_voxel_type(const std::string& name) {
  static const std::map<std::string, VoxelType> types{
      {"uint8", VoxelType::kU8},     {"int8", VoxelType::kI8},       {"uint16", VoxelType::kU16},
      {"int16", VoxelType::kI16},    {"uint32", VoxelType::kU32},    {"int32", VoxelType::kI32},
      {"float32", VoxelType::kF32},  {"float64", VoxelType::kF64}};
  auto it = types.find(name);
  if (it == types.end()) throw std::invalid_argument(name);
  return it->second;
}

int voxel_bytes(VoxelType t) {
  switch (t) {
    case VoxelType::kU8:
    case VoxelType::kI8:
      return 1;
    case VoxelType::kU16:
    case VoxelType::kI16:
      return 2;
    case VoxelType::kU32:
    case VoxelType::kI32:
    case VoxelType::kF32:
      return 4;
    case VoxelType::kF64:
      return 8;
  }
  return 1;
}

std::string voxel_type_name(VoxelType t) {
  switch (t) {
    case VoxelType::kU8: return "uint8";
    case VoxelType::kI8: return "int8";
    case VoxelType::kU16: return "uint16";
    case VoxelType::kI16: return "int16";
    case VoxelType::kU32: return "uint32";
    case VoxelType::kI32: return "int32";
    case VoxelType::kF32: return "float32";
    case VoxelType::kF64: return "float64";
  }
  return "?";
}

void check_dims(const std::string& file, int64_t nx, int64_t ny, int64_t nz, int64_t nt,
                const ReadOptions& options) {
  if (nx < 1 || ny < 1 || nz < 1 || nt < 1)
    fail(file, fmt::format("bad dimensions {}x{}x{} (x{}): every size must be at least 1", nx, ny, nz, nt));
  const int64_t lim = std::numeric_limits<int>::max();
  if (nx > lim || ny > lim || nz > lim || nt > lim)
    fail(file, fmt::format("dimensions {}x{}x{} are too large", nx, ny, nz));
  const double voxels = static_cast<double>(nx) * static_cast<double>(ny) * static_cast<double>(nz);
  if (voxels > static_cast<double>(options.max_voxels))
    fail(file, fmt::format("{}x{}x{} = {:.0f} voxels is more than the limit of {}", nx, ny, nz, voxels,
                           options.max_voxels));
  if (options.volume < 0 || options.volume >= nt)
    fail(file, fmt::format("--volume {}: the file has {} volume{} (0 to {})", options.volume, nt,
                           nt == 1 ? "" : "s", nt - 1));
}

void convert_voxels(const std::vector<unsigned char>& bytes, VoxelType type, bool swap, double slope,
                    double inter, std::vector<float>& out) {
  const size_t n = out.size();
  const int size = voxel_bytes(type);
  const unsigned char* p = bytes.data();
  for (size_t v = 0; v < n; ++v, p += size) {
    unsigned char b[8];
    for (int c = 0; c < size; ++c) b[c] = swap ? p[size - 1 - c] : p[c];
    double x = 0;
    switch (type) {
      case VoxelType::kU8: x = b[0]; break;
      case VoxelType::kI8: x = static_cast<int8_t>(b[0]); break;
      case VoxelType::kU16: { uint16_t t; std::memcpy(&t, b, 2); x = t; break; }
      case VoxelType::kI16: { int16_t t; std::memcpy(&t, b, 2); x = t; break; }
      case VoxelType::kU32: { uint32_t t; std::memcpy(&t, b, 4); x = t; break; }
      case VoxelType::kI32: { int32_t t; std::memcpy(&t, b, 4); x = t; break; }
      case VoxelType::kF32: { float t; std::memcpy(&t, b, 4); x = t; break; }
      case VoxelType::kF64: { double t; std::memcpy(&t, b, 8); x = t; break; }
    }
    out[v] = static_cast<float>(x * slope + inter);
  }
}

// Reads volume `options.volume` of nx·ny·nz voxels that start `offset` bytes
// into the (possibly gzip-compressed) file.
void read_payload(const std::string& file, uint64_t offset, VoxelType type, bool big_endian, double slope,
                  double inter, const ReadOptions& options, Volume& vol) {
  GzFile f(file);
  const uint64_t volume_bytes = vol.voxel_count() * static_cast<uint64_t>(voxel_bytes(type));
  f.skip(offset + volume_bytes * static_cast<uint64_t>(options.volume));
  std::vector<unsigned char> bytes(volume_bytes);
  const size_t got = f.read(bytes.data(), bytes.size());
  if (got != bytes.size())
    fail(file, fmt::format("truncated file: expected {} bytes of {} voxels, found {}", volume_bytes,
                           voxel_type_name(type), got));
  vol.data.assign(vol.voxel_count(), 0.0f);
  const bool swap = big_endian != (std::endian::native == std::endian::big);
  convert_voxels(bytes, type, swap, slope, inter, vol.data);
  vol.voxel_type = voxel_type_name(type);
  check_finite(file, vol);
}

void check_finite(const std::string& file, const Volume& vol) {
  for (float v : vol.data)
    if (!std::isfinite(v)) fail(file, "the voxels hold a NaN or an infinity");
}

// ---------------------------------------------------------------- NIfTI

namespace {

template <typename T>
T get(const unsigned char* h, size_t at, bool swap) {
  unsigned char b[sizeof(T)];
  for (size_t c = 0; c < sizeof(T); ++c) b[c] = swap ? h[at + sizeof(T) - 1 - c] : h[at + c];
  T v;
  std::memcpy(&v, b, sizeof(T));
  return v;
}

VoxelType nifti_type(const std::string& file, int code) {
  switch (code) {
    case 2: return VoxelType::kU8;
    case 4: return VoxelType::kI16;
    case 8: return VoxelType::kI32;
    case 16: return VoxelType::kF32;
    case 64: return VoxelType::kF64;
    case 256: return VoxelType::kI8;
    case 512: return VoxelType::kU16;
    case 768: return VoxelType::kU32;
    case 32: case 128: case 1792: case 2048: case 2304:
      fail(file, fmt::format("datatype {} has several components per voxel (complex or RGB): only scalar "
                             "volumes can be rendered",
                             code));
    default:
      fail(file, fmt::format("unsupported NIfTI datatype {}", code));
  }
}

struct NiftiFields {
  int64_t dim[8];
  double pixdim[8];
  int datatype, bitpix;
  double vox_offset, slope, inter;
  int qform_code, sform_code, units;
  double qb, qc, qd, qx, qy, qz;
  double srow[3][4];
};

// The qform's rotation from the quaternion (b, c, d), a = sqrt(1 − b² − c² − d²).
void quaternion_affine(const NiftiFields& n, std::array<std::array<double, 4>, 3>& a) {
  const double b = n.qb, c = n.qc, d = n.qd;
  const double aa = std::sqrt(std::max(0.0, 1.0 - (b * b + c * c + d * d)));
  const double r[3][3] = {{aa * aa + b * b - c * c - d * d, 2 * (b * c - aa * d), 2 * (b * d + aa * c)},
                          {2 * (b * c + aa * d), aa * aa + c * c - b * b - d * d, 2 * (c * d - aa * b)},
                          {2 * (b * d - aa * c), 2 * (c * d + aa * b), aa * aa + d * d - c * c - b * b}};
  const double qfac = n.pixdim[0] < 0 ? -1.0 : 1.0;
  const double s[3] = {n.pixdim[1], n.pixdim[2], n.pixdim[3] * qfac};
  const double off[3] = {n.qx, n.qy, n.qz};
  for (int row = 0; row < 3; ++row) {
    for (int col = 0; col < 3; ++col) a[row][col] = r[row][col] * s[col];
    a[row][3] = off[row];
  }
}

}  // namespace

Volume read_nifti(const std::string& file, const ReadOptions& options) {
  unsigned char h[540] = {};
  size_t got = 0;
  {
    GzFile f(file);
    got = f.read(h, sizeof h);
  }
  if (got < 4) fail(file, "not a NIfTI file: shorter than its header");
  int32_t size = get<int32_t>(h, 0, false);
  bool swap = false;
  if (size != 348 && size != 540) {
    swap = true;
    size = get<int32_t>(h, 0, true);
  }
  if (size != 348 && size != 540)
    fail(file, fmt::format("not a NIfTI file: sizeof_hdr is {} (expected 348 or 540)", get<int32_t>(h, 0, false)));
  if (got < static_cast<size_t>(size))
    fail(file, fmt::format("truncated NIfTI header: {} of {} bytes", got, size));
  NiftiFields n{};
  const bool v2 = size == 540;
  if (!v2) {
    if (std::memcmp(h + 344, "n+1\0", 4) != 0 && std::memcmp(h + 344, "ni1\0", 4) != 0)
      fail(file, "not a NIfTI-1 file: the magic at byte 344 is not \"n+1\" or \"ni1\"");
    if (std::memcmp(h + 344, "ni1\0", 4) == 0)
      fail(file, "a two-file NIfTI pair (.hdr/.img, magic \"ni1\") is not supported; convert it to .nii");
    for (int i = 0; i < 8; ++i) n.dim[i] = get<int16_t>(h, 40 + 2 * i, swap);
    n.datatype = get<int16_t>(h, 70, swap);
    n.bitpix = get<int16_t>(h, 72, swap);
    for (int i = 0; i < 8; ++i) n.pixdim[i] = get<float>(h, 76 + 4 * i, swap);
    n.vox_offset = get<float>(h, 108, swap);
    n.slope = get<float>(h, 112, swap);
    n.inter = get<float>(h, 116, swap);
    n.units = h[123];
    n.qform_code = get<int16_t>(h, 252, swap);
    n.sform_code = get<int16_t>(h, 254, swap);
    n.qb = get<float>(h, 256, swap);
    n.qc = get<float>(h, 260, swap);
    n.qd = get<float>(h, 264, swap);
    n.qx = get<float>(h, 268, swap);
    n.qy = get<float>(h, 272, swap);
    n.qz = get<float>(h, 276, swap);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) n.srow[r][c] = get<float>(h, 280 + 16 * r + 4 * c, swap);
  } else {
    if (std::memcmp(h + 4, "n+2\0\r\n\032\n", 8) != 0)
      fail(file, "not a NIfTI-2 file: the magic at byte 4 is not \"n+2\"");
    n.datatype = get<int16_t>(h, 12, swap);
    n.bitpix = get<int16_t>(h, 14, swap);
    for (int i = 0; i < 8; ++i) n.dim[i] = get<int64_t>(h, 16 + 8 * i, swap);
    for (int i = 0; i < 8; ++i) n.pixdim[i] = get<double>(h, 104 + 8 * i, swap);
    n.vox_offset = static_cast<double>(get<int64_t>(h, 168, swap));
    n.slope = get<double>(h, 176, swap);
    n.inter = get<double>(h, 184, swap);
    n.qform_code = get<int32_t>(h, 344, swap);
    n.sform_code = get<int32_t>(h, 348, swap);
    n.qb = get<double>(h, 352, swap);
    n.qc = get<double>(h, 360, swap);
    n.qd = get<double>(h, 368, swap);
    n.qx = get<double>(h, 376, swap);
    n.qy = get<double>(h, 384, swap);
    n.qz = get<double>(h, 392, swap);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) n.srow[r][c] = get<double>(h, 400 + 32 * r + 8 * c, swap);
    n.units = get<int32_t>(h, 500, swap);
  }
  const int64_t ndim = n.dim[0];
  if (ndim < 1 || ndim > 7) fail(file, fmt::format("dim[0] = {}: expected 1 to 7 dimensions", ndim));
  for (int i = 1; i <= ndim; ++i)
    if (n.dim[i] < 1) fail(file, fmt::format("dim[{}] = {}: every size must be at least 1", i, n.dim[i]));
  int64_t d[8];
  for (int i = 1; i < 8; ++i) d[i] = i <= ndim ? n.dim[i] : 1;
  if (d[5] > 1)
    fail(file, fmt::format("dim[5] = {}: several components per voxel (a vector or RGB volume); only scalar "
                           "volumes can be rendered",
                           d[5]));
  if (d[6] > 1 || d[7] > 1) fail(file, "dimensions beyond the 4th (time) are not supported");
  const VoxelType type = nifti_type(file, n.datatype);
  if (n.bitpix != 8 * voxel_bytes(type))
    fail(file, fmt::format("bitpix {} does not match datatype {} ({} bits)", n.bitpix, n.datatype,
                           8 * voxel_bytes(type)));
  check_dims(file, d[1], d[2], d[3], d[4], options);
  if (!(n.vox_offset >= size) || n.vox_offset > 1e12 || n.vox_offset != std::floor(n.vox_offset))
    fail(file, fmt::format("vox_offset {} is not a whole number of bytes after the {}-byte header",
                           n.vox_offset, size));
  for (int i = 1; i <= 3; ++i)
    if (!std::isfinite(n.pixdim[i])) fail(file, fmt::format("pixdim[{}] is not a finite number", i));
  double slope = n.slope, inter = n.inter;
  if (!std::isfinite(slope) || !std::isfinite(inter)) fail(file, "scl_slope or scl_inter is not finite");
  if (slope == 0) {  // nifti1.h: scl_slope 0 means no scaling
    slope = 1;
    inter = 0;
  }
  const int space_units = n.units & 7;
  const double to_mm = space_units == 1 ? 1000.0 : space_units == 3 ? 0.001 : 1.0;

  Volume vol;
  vol.nx = static_cast<int>(d[1]);
  vol.ny = static_cast<int>(d[2]);
  vol.nz = static_cast<int>(d[3]);
  vol.volumes = static_cast<int>(d[4]);
  vol.source = file;
  auto& a = vol.affine;
  if (n.sform_code > 0) {
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) a[r][c] = n.srow[r][c];
  } else if (n.qform_code > 0) {
    if (!std::isfinite(n.qb) || !std::isfinite(n.qc) || !std::isfinite(n.qd) ||
        n.qb * n.qb + n.qc * n.qc + n.qd * n.qd > 1 + 1e-6)
      fail(file, "the qform quaternion (quatern_b, c, d) is not a unit quaternion's");
    quaternion_affine(n, a);
  } else {
    a = {{{n.pixdim[1], 0, 0, 0}, {0, n.pixdim[2], 0, 0}, {0, 0, n.pixdim[3], 0}}};
  }
  for (auto& row : a)
    for (double& x : row) {
      if (!std::isfinite(x)) fail(file, "the voxel-to-world transform holds a non-finite number");
      x *= to_mm;
    }
  check_affine(file, vol);
  read_payload(file, static_cast<uint64_t>(n.vox_offset), type, swap != (std::endian::native == std::endian::big),
               slope, inter, options, vol);
  return vol;
}

void check_affine(const std::string& file, const Volume& vol) {
  const auto& a = vol.affine;
  const double det = a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) -
                     a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
                     a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
  const double scale = vol.spacing(0) * vol.spacing(1) * vol.spacing(2);
  if (!(std::abs(det) > 1e-9 * scale) || !(scale > 0))
    fail(file, "the voxel spacing is zero or the axes are degenerate (the voxel-to-world matrix is singular)");
}

// ---------------------------------------------------------------- text headers (NRRD, MetaImage)

namespace {

struct HeaderLine {
  std::string key, value;
  int line;
};

std::vector<double> numbers(const std::string& file, int line, const std::string& key, const std::string& text) {
  std::vector<double> out;
  const char* p = text.data();
  const char* end = p + text.size();
  while (p < end) {
    if (std::isspace(static_cast<unsigned char>(*p)) || *p == ',' || *p == '(' || *p == ')') {
      ++p;
      continue;
    }
    double x = 0;
    auto [q, ec] = std::from_chars(p, end, x);
    if (ec != std::errc() || !std::isfinite(x))
      fail(file, fmt::format("{}: expected numbers, found '{}'", key, text), line);
    out.push_back(x);
    p = q;
  }
  return out;
}

std::vector<int64_t> integers(const std::string& file, int line, const std::string& key, const std::string& text,
                              size_t count) {
  std::vector<int64_t> out;
  for (double x : numbers(file, line, key, text)) {
    if (x != std::floor(x) || x < 1 || x > 9e15)
      fail(file, fmt::format("{}: expected positive whole numbers, found '{}'", key, text), line);
    out.push_back(static_cast<int64_t>(x));
  }
  if (count > 0 && out.size() != count)
    fail(file, fmt::format("{}: expected {} numbers, found {}", key, count, out.size()), line);
  return out;
}

std::string trim(const std::string& s) {
  size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

// Reads the text header: lines up to a blank line (NRRD) or up to the
// `last_key` line (MetaImage), and the byte offset just after it.
std::vector<HeaderLine> read_header(const std::string& file, char separator, const std::string& last_key,
                                    uint64_t& data_offset, std::string& first_line) {
  std::ifstream in(file, std::ios::binary);
  if (!in) fail(file, fmt::format("cannot open file: {}", std::strerror(errno)));
  std::vector<HeaderLine> lines;
  std::string line;
  int number = 0;
  uint64_t offset = 0;
  const uint64_t kMaxHeader = 1 << 20;
  while (true) {
    if (!std::getline(in, line)) {
      data_offset = offset;
      return lines;  // the header ran to the end of the file
    }
    offset += line.size() + 1;
    ++number;
    if (offset > kMaxHeader) fail(file, "the text header is longer than 1 MiB: not a header", number);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (number == 1 && line.size() >= 3 && std::memcmp(line.data(), "\xEF\xBB\xBF", 3) == 0) line.erase(0, 3);
    if (number == 1) {
      first_line = line;
      if (separator == ':') continue;  // NRRD's magic
    }
    if (separator == ':' && line.empty()) break;
    if (line.empty() || line[0] == '#') continue;
    size_t at = std::string::npos;
    size_t skip = 1;
    if (separator == ':') {
      at = line.find(": ");
      const size_t kv = line.find(":=");
      if (kv != std::string::npos && (at == std::string::npos || kv < at)) continue;  // key/value pair
      skip = 2;
    } else {
      at = line.find('=');
    }
    if (at == std::string::npos)
      fail(file, fmt::format("expected 'key{} value', found '{}'", separator == ':' ? ":" : " =", line), number);
    HeaderLine h{lower(trim(line.substr(0, at))), trim(line.substr(at + skip)), number};
    lines.push_back(h);
    if (!last_key.empty() && h.key == last_key) break;
  }
  data_offset = offset;
  return lines;
}

const HeaderLine* find(const std::vector<HeaderLine>& lines, const std::string& key) {
  for (const HeaderLine& l : lines)
    if (l.key == key) return &l;
  return nullptr;
}

// The checks NRRD's and MetaImage's readers share.

// The first of `keys` the header has, or nullptr.
const HeaderLine* find_any(const std::vector<HeaderLine>& lines, std::initializer_list<const char*> keys) {
  for (const char* k : keys)
    if (const HeaderLine* l = find(lines, k)) return l;
  return nullptr;
}

// A field the header must have: `format` names the header in the message, `shown` the field.
const HeaderLine& need(const std::string& file, const std::vector<HeaderLine>& lines, const char* format,
                       const std::string& key, const std::string& shown) {
  const HeaderLine* l = find(lines, key);
  if (l == nullptr) fail(file, fmt::format("the {} header has no '{}' field", format, shown));
  return *l;
}

// At least (or, exact, exactly) `count` numbers in a field's value.
std::vector<double> numbers_n(const std::string& file, const HeaderLine& l, const std::string& shown, size_t count,
                              bool exact, const char* what = nullptr) {
  std::vector<double> v = numbers(file, l.line, shown, l.value);
  if (exact ? v.size() != count : v.size() < count)
    fail(file, what != nullptr ? fmt::format("{}: expected {}", shown, what)
                               : fmt::format("{}: expected {} numbers", shown, count),
         l.line);
  return v;
}

// A detached data file named by the header, relative to the header's folder.
std::string detached_path(const std::string& file, const HeaderLine& l, const std::string& shown) {
  const std::string value = l.value;
  if (value.empty()) fail(file, fmt::format("{}: expected a file name", shown), l.line);
  if (lower(value).rfind("list", 0) == 0 || value.find('%') != std::string::npos)
    fail(file, fmt::format("{}: lists and patterns of files are not supported", shown), l.line);
  return value[0] == '/' ? value : directory_of(file) + value;
}

// A header size of -1: the voxels are the last bytes of the data file.
uint64_t offset_from_end(const std::string& data_file, const Volume& vol, VoxelType type) {
  std::ifstream in(data_file, std::ios::binary | std::ios::ate);
  if (!in) fail(data_file, fmt::format("cannot open file: {}", std::strerror(errno)));
  const uint64_t bytes =
      vol.voxel_count() * static_cast<uint64_t>(voxel_bytes(type)) * static_cast<uint64_t>(vol.volumes);
  const uint64_t size = static_cast<uint64_t>(in.tellg());
  if (size < bytes) fail(data_file, fmt::format("truncated file: {} bytes, expected at least {}", size, bytes));
  return size - bytes;
}

// Decompresses a whole zlib (MetaImage) stream of known output size.
void read_compressed(const std::string& file, uint64_t offset, uint64_t compressed_size, VoxelType type,
                     bool big_endian, const ReadOptions& options, Volume& vol, int line) {
  std::ifstream in(file, std::ios::binary);
  in.seekg(0, std::ios::end);
  const uint64_t file_size = static_cast<uint64_t>(in.tellg());
  if (offset > file_size) fail(file, "truncated file: no compressed data after the header");
  const uint64_t size = compressed_size > 0 ? compressed_size : file_size - offset;
  if (offset + size > file_size) fail(file, "truncated file: CompressedDataSize is larger than the data", line);
  std::vector<unsigned char> packed(size);
  in.seekg(static_cast<std::streamoff>(offset));
  in.read(reinterpret_cast<char*>(packed.data()), static_cast<std::streamsize>(size));
  const uint64_t volume_bytes = vol.voxel_count() * static_cast<uint64_t>(voxel_bytes(type));
  const uint64_t want = volume_bytes * static_cast<uint64_t>(options.volume + 1);
  std::vector<unsigned char> bytes(want);
  z_stream z{};
  if (inflateInit2(&z, 15 + 32) != Z_OK) fail(file, "zlib: cannot start decompression");
  z.next_in = packed.data();
  z.avail_in = static_cast<uInt>(std::min<uint64_t>(size, UINT32_MAX));
  z.next_out = bytes.data();
  z.avail_out = static_cast<uInt>(std::min<uint64_t>(want, UINT32_MAX));
  const int rc = inflate(&z, Z_FINISH);
  const uint64_t out = z.total_out;
  inflateEnd(&z);
  if (rc != Z_STREAM_END && rc != Z_BUF_ERROR && rc != Z_OK)
    fail(file, fmt::format("corrupt compressed voxel data (zlib: {})", z.msg != nullptr ? z.msg : "error"));
  if (out < want)
    fail(file, fmt::format("truncated file: the compressed data holds {} of the {} bytes expected", out, want));
  bytes.erase(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(volume_bytes * static_cast<uint64_t>(options.volume)));
  vol.data.assign(vol.voxel_count(), 0.0f);
  convert_voxels(bytes, type, big_endian != (std::endian::native == std::endian::big), 1, 0, vol.data);
  vol.voxel_type = voxel_type_name(type);
  check_finite(file, vol);
}

}  // namespace

// ---------------------------------------------------------------- NRRD

Volume read_nrrd(const std::string& file, const ReadOptions& options) {
  uint64_t offset = 0;
  std::string magic;
  const std::vector<HeaderLine> lines = read_header(file, ':', "", offset, magic);
  if (magic.size() != 8 || magic.compare(0, 7, "NRRD000") != 0 || magic[7] < '1' || magic[7] > '5')
    fail(file, fmt::format("not a NRRD file: the first line is '{}' (expected NRRD0001 to NRRD0005)",
                           magic.substr(0, 40)), 1);
  auto need = [&](const std::string& key) -> const HeaderLine& { return volume::need(file, lines, "NRRD", key, key); };
  const HeaderLine& tl = need("type");
  static const std::map<std::string, VoxelType> types{
      {"signed char", VoxelType::kI8}, {"int8", VoxelType::kI8}, {"int8_t", VoxelType::kI8},
      {"uchar", VoxelType::kU8}, {"unsigned char", VoxelType::kU8}, {"uint8", VoxelType::kU8}, {"uint8_t", VoxelType::kU8},
      {"short", VoxelType::kI16}, {"short int", VoxelType::kI16}, {"signed short", VoxelType::kI16},
      {"signed short int", VoxelType::kI16}, {"int16", VoxelType::kI16}, {"int16_t", VoxelType::kI16},
      {"ushort", VoxelType::kU16}, {"unsigned short", VoxelType::kU16}, {"unsigned short int", VoxelType::kU16},
      {"uint16", VoxelType::kU16}, {"uint16_t", VoxelType::kU16},
      {"int", VoxelType::kI32}, {"signed int", VoxelType::kI32}, {"int32", VoxelType::kI32}, {"int32_t", VoxelType::kI32},
      {"uint", VoxelType::kU32}, {"unsigned int", VoxelType::kU32}, {"uint32", VoxelType::kU32}, {"uint32_t", VoxelType::kU32},
      {"float", VoxelType::kF32}, {"double", VoxelType::kF64}};
  auto ti = types.find(lower(tl.value));
  if (ti == types.end()) fail(file, fmt::format("type: unsupported voxel type '{}'", tl.value), tl.line);
  const VoxelType type = ti->second;
  const HeaderLine& dl = need("dimension");
  const std::vector<int64_t> dimension = integers(file, dl.line, "dimension", dl.value, 1);
  const int dims = static_cast<int>(dimension[0]);
  if (dims != 3 && dims != 4) fail(file, fmt::format("dimension: {} (expected 3, or 4 for a series)", dims), dl.line);
  const HeaderLine& sl = need("sizes");
  const std::vector<int64_t> sizes = integers(file, sl.line, "sizes", sl.value, static_cast<size_t>(dims));
  // Which axis is not spatial: from "kinds", else the "none" in space directions.
  int extra = -1;
  const HeaderLine* kinds = find(lines, "kinds");
  const HeaderLine* dirs = find(lines, "space directions");
  std::vector<std::string> dir_tokens;
  if (dirs != nullptr) {
    std::istringstream ss(dirs->value);
    std::string tok;
    while (ss >> tok) {
      if (tok == "none") {
        dir_tokens.push_back(tok);
        continue;
      }
      // A vector "(x,y,z)" may hold spaces: gather up to the ')'.
      std::string v = tok;
      while (v.find(')') == std::string::npos && ss >> tok) v += tok;
      dir_tokens.push_back(v);
    }
    if (dir_tokens.size() != static_cast<size_t>(dims))
      fail(file, fmt::format("space directions: expected {} entries (vectors or none), found {}", dims,
                             dir_tokens.size()), dirs->line);
  }
  bool components = false;
  if (dims == 4) {
    if (kinds != nullptr) {
      std::istringstream ss(lower(kinds->value));
      std::vector<std::string> k;
      std::string tok;
      while (ss >> tok) k.push_back(tok);
      if (k.size() != 4) fail(file, fmt::format("kinds: expected 4 entries, found {}", k.size()), kinds->line);
      for (int i = 0; i < 4; ++i)
        if (k[static_cast<size_t>(i)] != "domain" && k[static_cast<size_t>(i)] != "space") {
          extra = i;
          const std::string& kk = k[static_cast<size_t>(i)];
          components = kk != "time" && kk != "list" && kk != "none" && kk != "???";
        }
    } else {
      for (int i = 0; i < 4; ++i)
        if (!dir_tokens.empty() && dir_tokens[static_cast<size_t>(i)] == "none") extra = i;
    }
    if (extra < 0) fail(file, "a 4-D NRRD needs one non-spatial axis (kinds or a 'none' space direction)");
    if (components || (extra == 0 && sizes[0] <= 4 && kinds == nullptr))
      fail(file, "several components per voxel (a vector or colour axis): only scalar volumes can be rendered");
    if (extra != 3) fail(file, "only a 4-D NRRD whose last axis is the series (time) is supported");
  }
  check_dims(file, sizes[0], sizes[1], sizes[2], dims == 4 ? sizes[3] : 1, options);
  Volume vol;
  vol.nx = static_cast<int>(sizes[0]);
  vol.ny = static_cast<int>(sizes[1]);
  vol.nz = static_cast<int>(sizes[2]);
  vol.volumes = dims == 4 ? static_cast<int>(sizes[3]) : 1;
  vol.source = file;
  // Space: RAS as it is; LPS (and scanner-xyz, DICOM's) negated in x and y.
  bool lps = false;
  if (const HeaderLine* sp = find(lines, "space")) {
    const std::string s = lower(sp->value);
    if (s == "left-posterior-superior" || s == "lps" || s == "scanner-xyz" ||
        s == "left-posterior-superior-time" || s == "lpst")
      lps = true;
    else if (s != "right-anterior-superior" && s != "ras" && s != "right-anterior-superior-time" && s != "rast")
      fail(file, fmt::format("space: '{}' is not supported (expected RAS or LPS)", sp->value), sp->line);
  }
  auto& a = vol.affine;
  if (!dir_tokens.empty()) {
    for (int axis = 0; axis < 3; ++axis) {
      const std::string& t = dir_tokens[static_cast<size_t>(axis)];
      if (t == "none") fail(file, fmt::format("space directions: spatial axis {} is 'none'", axis), dirs->line);
      const std::vector<double> v =
          numbers_n(file, HeaderLine{dirs->key, t, dirs->line}, "space directions", 3, true, "vectors of 3 numbers");
      for (int r = 0; r < 3; ++r) a[r][axis] = v[static_cast<size_t>(r)];
    }
  } else if (const HeaderLine* sp = find(lines, "spacings")) {
    std::vector<double> v;
    std::istringstream ss(sp->value);
    std::string tok;
    while (ss >> tok) {
      if (lower(tok) == "nan") {
        v.push_back(1.0);
        continue;
      }
      // A token the number scanner reads as nothing (",", "()") is an error, not an empty vector's front.
      const std::vector<double> n = numbers(file, sp->line, "spacings", tok);
      if (n.size() != 1) fail(file, fmt::format("spacings: expected a number, found '{}'", tok), sp->line);
      v.push_back(n[0]);
    }
    if (v.size() != static_cast<size_t>(dims))
      fail(file, fmt::format("spacings: expected {} numbers, found {}", dims, v.size()), sp->line);
    a = {{{v[0], 0, 0, 0}, {0, v[1], 0, 0}, {0, 0, v[2], 0}}};
  } else {
    a = {{{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}}};
  }
  if (const HeaderLine* o = find(lines, "space origin")) {
    const std::vector<double> v = numbers_n(file, *o, "space origin", 3, true, "(x,y,z)");
    for (int r = 0; r < 3; ++r) a[r][3] = v[static_cast<size_t>(r)];
  }
  if (lps)
    for (int r = 0; r < 2; ++r)
      for (double& x : a[r]) x = -x;
  check_affine(file, vol);
  // The data: attached after the blank line, or in "data file".
  std::string data_file = file;
  uint64_t data_offset = offset;
  if (const HeaderLine* df = find_any(lines, {"data file", "datafile"}); df != nullptr) {
    data_file = detached_path(file, *df, "data file");
    data_offset = 0;
  } else if (ends_with(file, ".nhdr")) {
    fail(file, "a detached header (.nhdr) needs a 'data file' field");
  }
  const HeaderLine* el = find(lines, "endian");
  bool big = false;
  if (el != nullptr) {
    const std::string e = lower(el->value);
    if (e != "big" && e != "little") fail(file, fmt::format("endian: expected big or little, found '{}'", el->value), el->line);
    big = e == "big";
  } else if (voxel_bytes(type) > 1) {
    fail(file, "the NRRD header has no 'endian' field (needed for multi-byte voxels)");
  }
  if (const HeaderLine* ls = find(lines, "line skip"); ls != nullptr && ls->value != "0")
    fail(file, "line skip: not supported", ls->line);
  const HeaderLine& enc = need("encoding");
  const std::string e = lower(enc.value);
  if (e != "raw" && e != "gzip" && e != "gz")
    fail(file, fmt::format("encoding: '{}' is not supported (raw or gzip)", enc.value), enc.line);
  if (const HeaderLine* bs = find(lines, "byte skip")) {
    if (bs->value == "-1") {
      if (e != "raw") fail(file, "byte skip -1 needs raw encoding", bs->line);
      data_offset = offset_from_end(data_file, vol, type);
    } else {
      const std::vector<double> v = numbers(file, bs->line, "byte skip", bs->value);
      if (v.size() != 1 || v[0] < 0 || v[0] != std::floor(v[0]) || v[0] > 1e15)
        fail(file, fmt::format("byte skip: expected a whole number of bytes or -1, found '{}'", bs->value), bs->line);
      data_offset += static_cast<uint64_t>(v[0]);
    }
  }
  if (e == "raw") {
    read_payload(data_file, data_offset, type, big, 1, 0, options, vol);
  } else {
    // The gzip stream starts at data_offset of the file (attached) or at 0 (detached).
    ReadOptions o = options;
    if (data_offset == 0) {
      read_payload(data_file, 0, type, big, 1, 0, o, vol);
    } else {
      read_compressed(data_file, data_offset, 0, type, big, o, vol, enc.line);
    }
  }
  return vol;
}

// ---------------------------------------------------------------- MetaImage

Volume read_metaimage(const std::string& file, const ReadOptions& options) {
  uint64_t offset = 0;
  std::string first;
  const std::vector<HeaderLine> lines = read_header(file, '=', "elementdatafile", offset, first);
  auto need = [&](const std::string& key, const char* shown) -> const HeaderLine& {
    return volume::need(file, lines, "MetaImage", key, shown);
  };
  const HeaderLine& data = need("elementdatafile", "ElementDataFile");
  if (const HeaderLine* ot = find(lines, "objecttype"); ot != nullptr && lower(ot->value) != "image")
    fail(file, fmt::format("ObjectType: '{}' (expected Image)", ot->value), ot->line);
  const HeaderLine& nd = need("ndims", "NDims");
  const int64_t ndims = integers(file, nd.line, "NDims", nd.value, 1)[0];
  if (ndims != 3 && ndims != 4) fail(file, fmt::format("NDims: {} (expected 3, or 4 for a series)", ndims), nd.line);
  const HeaderLine& ds = need("dimsize", "DimSize");
  const std::vector<int64_t> sizes = integers(file, ds.line, "DimSize", ds.value, static_cast<size_t>(ndims));
  if (const HeaderLine* ch = find(lines, "elementnumberofchannels")) {
    if (integers(file, ch->line, "ElementNumberOfChannels", ch->value, 1)[0] != 1)
      fail(file, "ElementNumberOfChannels > 1: several components per voxel; only scalar volumes can be rendered",
           ch->line);
  }
  const HeaderLine& et = need("elementtype", "ElementType");
  static const std::map<std::string, VoxelType> types{
      {"met_uchar", VoxelType::kU8}, {"met_char", VoxelType::kI8},   {"met_ushort", VoxelType::kU16},
      {"met_short", VoxelType::kI16}, {"met_uint", VoxelType::kU32}, {"met_int", VoxelType::kI32},
      {"met_float", VoxelType::kF32}, {"met_double", VoxelType::kF64}};
  auto ti = types.find(lower(et.value));
  if (ti == types.end()) fail(file, fmt::format("ElementType: unsupported '{}'", et.value), et.line);
  const VoxelType type = ti->second;
  check_dims(file, sizes[0], sizes[1], sizes[2], ndims == 4 ? sizes[3] : 1, options);
  Volume vol;
  vol.nx = static_cast<int>(sizes[0]);
  vol.ny = static_cast<int>(sizes[1]);
  vol.nz = static_cast<int>(sizes[2]);
  vol.volumes = ndims == 4 ? static_cast<int>(sizes[3]) : 1;
  vol.source = file;
  double spacing[3] = {1, 1, 1};
  if (const HeaderLine* sp = find_any(lines, {"elementspacing", "elementsize"}); sp != nullptr) {
    const std::vector<double> v = numbers_n(file, *sp, "ElementSpacing", 3, false);
    for (int i = 0; i < 3; ++i) spacing[i] = v[static_cast<size_t>(i)];
  }
  double dir[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};  // dir[axis] = the axis's direction (LPS)
  if (const HeaderLine* tm = find_any(lines, {"transformmatrix", "rotation", "orientation"}); tm != nullptr) {
    const std::vector<double> v = numbers_n(file, *tm, "TransformMatrix", 9, false);
    for (int axis = 0; axis < 3; ++axis)
      for (int r = 0; r < 3; ++r) dir[axis][r] = v[3 * static_cast<size_t>(axis) + static_cast<size_t>(r)];
  }
  double origin[3] = {0, 0, 0};
  if (const HeaderLine* of = find_any(lines, {"offset", "position", "origin"}); of != nullptr) {
    const std::vector<double> v = numbers_n(file, *of, "Offset", 3, false);
    for (int i = 0; i < 3; ++i) origin[i] = v[static_cast<size_t>(i)];
  }
  // LPS → RAS: x and y negated.
  for (int r = 0; r < 3; ++r) {
    const double sign = r < 2 ? -1.0 : 1.0;
    for (int axis = 0; axis < 3; ++axis) vol.affine[r][axis] = sign * dir[axis][r] * spacing[axis];
    vol.affine[r][3] = sign * origin[r];
  }
  check_affine(file, vol);
  bool big = false;
  if (const HeaderLine* bo = find_any(lines, {"binarydatabyteordermsb", "elementbyteordermsb"}); bo != nullptr) {
    const std::string b = lower(bo->value);
    if (b != "true" && b != "false") fail(file, fmt::format("ByteOrderMSB: expected True or False, found '{}'", bo->value), bo->line);
    big = b == "true";
  }
  bool compressed = false;
  if (const HeaderLine* cd = find(lines, "compresseddata")) compressed = lower(cd->value) == "true";
  uint64_t compressed_size = 0;
  if (const HeaderLine* cs = find(lines, "compresseddatasize"))
    compressed_size = static_cast<uint64_t>(integers(file, cs->line, "CompressedDataSize", cs->value, 1)[0]);
  std::string data_file = file;
  uint64_t data_offset = offset;
  if (lower(data.value) != "local") {
    data_file = detached_path(file, data, "ElementDataFile");
    data_offset = 0;
  }
  if (const HeaderLine* hs = find(lines, "headersize")) {
    const std::string v = trim(hs->value);
    if (v == "-1") {
      data_offset = offset_from_end(data_file, vol, type);
    } else if (v != "0") {
      data_offset += static_cast<uint64_t>(integers(file, hs->line, "HeaderSize", v, 1)[0]);
    }
  }
  if (compressed)
    read_compressed(data_file, data_offset, compressed_size, type, big, options, vol, data.line);
  else
    read_payload(data_file, data_offset, type, big, 1, 0, options, vol);
  return vol;
}

// ---------------------------------------------------------------- raw and dispatch

Volume read_raw(const std::string& file, const RawLayout& layout, const ReadOptions& options) {
  VoxelType type{};
  try {
    type = parse_voxel_type(layout.type);
  } catch (const std::invalid_argument&) {
    fail(file, fmt::format("unknown voxel type '{}' (uint8 int8 uint16 int16 uint32 int32 float32 float64)",
                           layout.type));
  }
  check_dims(file, layout.nx, layout.ny, layout.nz, 1, ReadOptions{0, options.max_voxels});
  Volume vol;
  vol.nx = layout.nx;
  vol.ny = layout.ny;
  vol.nz = layout.nz;
  vol.source = file;
  vol.affine = {{{layout.spacing.x, 0, 0, 0}, {0, layout.spacing.y, 0, 0}, {0, 0, layout.spacing.z, 0}}};
  check_affine(file, vol);
  ReadOptions o = options;
  o.volume = 0;
  read_payload(file, layout.offset, type, layout.big_endian, 1, 0, o, vol);
  return vol;
}

Volume read_volume(const std::string& path, const ReadOptions& options) {
  if (is_directory(path)) return read_dicom(path, options);
  if (ends_with(path, ".nii") || ends_with(path, ".nii.gz")) return read_nifti(path, options);
  if (ends_with(path, ".nrrd") || ends_with(path, ".nhdr")) return read_nrrd(path, options);
  if (ends_with(path, ".mha") || ends_with(path, ".mhd")) return read_metaimage(path, options);
  std::ifstream probe(path);
  if (!probe) fail(path, fmt::format("cannot open file: {}", std::strerror(errno)));
  fail(path, "unknown volume format: expected .nii, .nii.gz, .nrrd, .nhdr, .mha, .mhd or a folder of DICOM "
       "files (or --raw-size for raw voxels)");
}

}  // namespace raycast::volume
