// A DICOM series from a folder, read through GDCM (Debian's libgdcm-dev):
// every file of the folder that GDCM reads as an image is a slice.
//
// Facts used (DICOM PS3.3 C.7.6.2, "Image Plane Module"):
// - Image Orientation (Patient) (0020,0037): the direction cosines of the
//   first row (the direction of increasing column index, our i) and of the
//   first column (increasing row index, our j), in the patient's LPS frame.
// - Image Position (Patient) (0020,0032): the centre of the first voxel
//   transmitted, in mm, LPS.
// - Pixel Spacing (0028,0030): the spacing between rows (along j) first, then
//   between columns (along i).
// - Slice Thickness (0018,0050) is the nominal thickness, not the spacing;
//   the spacing comes from the positions, sorted along the slice normal
//   row × column.
// - Rescale Slope (0028,1053) and Intercept (0028,1052): value = stored ·
//   slope + intercept (Hounsfield units for CT); they may differ per slice.
#include <fmt/format.h>
#include <gdcmDataSet.h>
#include <gdcmImage.h>
#include <gdcmImageReader.h>
#include <gdcmPixelFormat.h>
#include <gdcmTag.h>
#include <gdcmTrace.h>
#include <sys/stat.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "volume/volume_io.hpp"

namespace raycast::volume {

namespace {

[[noreturn]] void fail(const std::string& file, const std::string& message) { throw Error(FileLoc{file, 0, 0}, message); }

// A tag's value as text, trailing spaces and NULs removed ("" when absent).
std::string tag_text(const gdcm::DataSet& ds, uint16_t group, uint16_t element) {
  const gdcm::Tag tag(group, element);
  if (!ds.FindDataElement(tag)) return {};
  const gdcm::ByteValue* bv = ds.GetDataElement(tag).GetByteValue();
  if (bv == nullptr || bv->GetPointer() == nullptr) return {};
  std::string s(bv->GetPointer(), bv->GetLength());
  while (!s.empty() && (s.back() == ' ' || s.back() == '\0')) s.pop_back();
  size_t start = 0;
  while (start < s.size() && s[start] == ' ') ++start;
  return s.substr(start);
}

// A decimal string (DS) tag of `count` values separated by backslashes;
// `count` 0: the tag may be absent (an empty vector is returned then).
std::vector<double> tag_numbers(const std::string& file, const gdcm::DataSet& ds, uint16_t group,
                                uint16_t element, const char* name, size_t count, bool required) {
  const std::string text = tag_text(ds, group, element);
  if (text.empty()) {
    if (required)
      fail(file, fmt::format("{} ({:04X},{:04X}) is missing: a volume needs it", name, group, element));
    return {};
  }
  std::vector<double> v;
  size_t pos = 0;
  while (pos <= text.size()) {
    const size_t bs = std::min(text.find('\\', pos), text.size());
    std::string part = text.substr(pos, bs - pos);
    while (!part.empty() && part.front() == ' ') part.erase(part.begin());
    while (!part.empty() && part.back() == ' ') part.pop_back();
    if (!part.empty() && part.front() == '+') part.erase(part.begin());
    double x = 0;
    const auto [end, ec] = std::from_chars(part.data(), part.data() + part.size(), x);
    if (part.empty() || ec != std::errc() || end != part.data() + part.size() || !std::isfinite(x))
      fail(file, fmt::format("{} ({:04X},{:04X}): expected {} numbers separated by '\\', found '{}'", name, group,
                             element, count, text));
    v.push_back(x);
    pos = bs + 1;
  }
  if (v.size() != count)
    fail(file, fmt::format("{} ({:04X},{:04X}): expected {} numbers, found {} ('{}')", name, group, element,
                           count, v.size(), text));
  return v;
}

struct SliceFile {
  std::string path;
  std::string series;
  int rows = 0, cols = 0;
  Vec3 position, row_dir, col_dir;  // LPS
  double row_spacing = 0, col_spacing = 0;
  double slope = 1, intercept = 0;
  gdcm::PixelFormat::ScalarType scalar = gdcm::PixelFormat::UNKNOWN;
  std::string scalar_name;
  double along = 0;  // the position along the slice normal
};

const char* scalar_name(gdcm::PixelFormat::ScalarType t) {
  switch (t) {
    case gdcm::PixelFormat::UINT8: return "uint8";
    case gdcm::PixelFormat::INT8: return "int8";
    case gdcm::PixelFormat::UINT16: return "uint16";
    case gdcm::PixelFormat::INT16: return "int16";
    case gdcm::PixelFormat::UINT32: return "uint32";
    case gdcm::PixelFormat::INT32: return "int32";
    case gdcm::PixelFormat::FLOAT32: return "float32";
    case gdcm::PixelFormat::FLOAT64: return "float64";
    default: return nullptr;
  }
}

VoxelType voxel_type_of(gdcm::PixelFormat::ScalarType t) {
  switch (t) {
    case gdcm::PixelFormat::UINT8: return VoxelType::kU8;
    case gdcm::PixelFormat::INT8: return VoxelType::kI8;
    case gdcm::PixelFormat::UINT16: return VoxelType::kU16;
    case gdcm::PixelFormat::INT16: return VoxelType::kI16;
    case gdcm::PixelFormat::UINT32: return VoxelType::kU32;
    case gdcm::PixelFormat::INT32: return VoxelType::kI32;
    case gdcm::PixelFormat::FLOAT32: return VoxelType::kF32;
    default: return VoxelType::kF64;
  }
}

Vec3 vec(const std::vector<double>& v, size_t at) { return {v[at], v[at + 1], v[at + 2]}; }

// The header of one slice (the pixels are read later, once the series is known to be whole).
SliceFile read_slice_header(const std::string& path, const gdcm::ImageReader& reader) {
  SliceFile s;
  s.path = path;
  const gdcm::Image& img = reader.GetImage();
  const gdcm::DataSet& ds = reader.GetFile().GetDataSet();
  if (img.GetNumberOfDimensions() == 3 && img.GetDimension(2) > 1)
    fail(path, fmt::format("a multi-frame image ({} frames): only series of single-frame slices are read",
                           img.GetDimension(2)));
  const gdcm::PixelFormat& pf = img.GetPixelFormat();
  if (pf.GetSamplesPerPixel() != 1)
    fail(path, fmt::format("{} samples per pixel (colour): a volume needs one value per voxel",
                           pf.GetSamplesPerPixel()));
  s.scalar = pf.GetScalarType();
  const char* name = scalar_name(s.scalar);
  if (name == nullptr) fail(path, fmt::format("unsupported pixel format ({} bits allocated)", pf.GetBitsAllocated()));
  s.scalar_name = name;
  s.cols = static_cast<int>(img.GetDimension(0));
  s.rows = static_cast<int>(img.GetDimension(1));
  if (s.cols < 1 || s.rows < 1) fail(path, "an image without rows or columns");
  s.series = tag_text(ds, 0x0020, 0x000E);
  const std::vector<double> ipp = tag_numbers(path, ds, 0x0020, 0x0032, "Image Position (Patient)", 3, true);
  const std::vector<double> iop = tag_numbers(path, ds, 0x0020, 0x0037, "Image Orientation (Patient)", 6, true);
  const std::vector<double> ps = tag_numbers(path, ds, 0x0028, 0x0030, "Pixel Spacing", 2, true);
  s.position = vec(ipp, 0);
  s.row_dir = vec(iop, 0);
  s.col_dir = vec(iop, 3);
  const double lr = length(s.row_dir), lc = length(s.col_dir);
  if (std::abs(lr - 1) > 1e-3 || std::abs(lc - 1) > 1e-3 || std::abs(dot(s.row_dir, s.col_dir)) > 1e-3)
    fail(path, "Image Orientation (Patient) (0020,0037): the row and column directions must be orthogonal unit "
               "vectors");
  s.row_dir = s.row_dir / lr;
  s.col_dir = s.col_dir / lc;
  s.row_spacing = ps[0];
  s.col_spacing = ps[1];
  if (!(s.row_spacing > 0 && s.col_spacing > 0))
    fail(path, fmt::format("Pixel Spacing (0028,0030): expected two positive sizes in mm, found {} and {}", ps[0],
                           ps[1]));
  const std::vector<double> slope = tag_numbers(path, ds, 0x0028, 0x1053, "Rescale Slope", 1, false);
  const std::vector<double> inter = tag_numbers(path, ds, 0x0028, 0x1052, "Rescale Intercept", 1, false);
  if (!slope.empty()) s.slope = slope[0];
  if (!inter.empty()) s.intercept = inter[0];
  if (s.slope == 0) fail(path, "Rescale Slope (0028,1053) is 0");
  return s;
}

// GDCM reads a native Pixel Data element that the file cuts short with a
// warning only, keeping the declared length: the element (its last
// occurrence of the tag, little-endian, after which nothing but padding
// follows in practice) must fit in the file.
bool pixel_data_fits(const std::string& path, uint64_t declared) {
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string tag("\xE0\x7F\x10\x00", 4);
  const size_t at = bytes.rfind(tag);
  if (at == std::string::npos) return true;  // not found (another byte order): GDCM's own checks only
  const bool explicit_vr = at + 6 <= bytes.size() && bytes[at + 4] == 'O' && (bytes[at + 5] == 'W' || bytes[at + 5] == 'B');
  const uint64_t header = explicit_vr ? 12 : 8;
  return at + header + declared <= bytes.size();
}

}  // namespace

bool is_directory(const std::string& path) {
  struct stat st{};
  return ::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

Volume read_dicom(const std::string& folder, const ReadOptions& options) {
  namespace fs = std::filesystem;
  // GDCM's own messages (to stderr) off: what matters is said in our errors.
  gdcm::Trace::WarningOff();
  gdcm::Trace::DebugOff();
  gdcm::Trace::ErrorOff();
  std::vector<std::string> names;
  std::error_code ec;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec))
    if (it->is_regular_file(ec)) names.push_back(it->path().string());
  if (ec) fail(folder, fmt::format("cannot list the folder: {}", ec.message()));
  std::sort(names.begin(), names.end());
  std::vector<SliceFile> slices;
  std::vector<std::string> skipped;
  for (const std::string& name : names) {
    gdcm::ImageReader reader;
    reader.SetFileName(name.c_str());
    if (!reader.Read()) {
      skipped.push_back(name);
      continue;
    }
    slices.push_back(read_slice_header(name, reader));
  }
  if (slices.empty())
    fail(folder, names.empty() ? "an empty folder: expected a DICOM series"
                               : fmt::format("no DICOM image among the folder's {} files", names.size()));
  // One series: the same Series Instance UID, size, orientation and pixel format throughout.
  const SliceFile& s0 = slices.front();
  for (const SliceFile& s : slices) {
    if (s.series != s0.series)
      fail(folder, fmt::format("a mixed folder: {} has Series Instance UID '{}', {} has '{}'; put one series in a "
                               "folder",
                               s0.path, s0.series, s.path, s.series));
    if (s.rows != s0.rows || s.cols != s0.cols)
      fail(s.path, fmt::format("{}x{} pixels, but {} has {}x{}: one series has one size", s.cols, s.rows, s0.path,
                               s0.cols, s0.rows));
    if (length(s.row_dir - s0.row_dir) > 1e-4 || length(s.col_dir - s0.col_dir) > 1e-4)
      fail(s.path, fmt::format("Image Orientation (Patient) differs from {}'s: the slices are not parallel",
                               s0.path));
    if (std::abs(s.row_spacing - s0.row_spacing) > 1e-6 * s0.row_spacing ||
        std::abs(s.col_spacing - s0.col_spacing) > 1e-6 * s0.col_spacing)
      fail(s.path, fmt::format("Pixel Spacing differs from {}'s", s0.path));
    if (s.scalar != s0.scalar)
      fail(s.path, fmt::format("{} pixels, but {} has {}", s.scalar_name, s0.path, s0.scalar_name));
  }
  const Vec3 normal = cross(s0.row_dir, s0.col_dir);
  for (SliceFile& s : slices) s.along = dot(s.position, normal);
  std::stable_sort(slices.begin(), slices.end(),
                   [](const SliceFile& a, const SliceFile& b) { return a.along < b.along; });
  const size_t n = slices.size();
  // The spacing from the positions: every gap the same (to 1 % or 0.01 mm), none missing, none repeated.
  double spacing = 0;
  if (n > 1) {
    std::vector<double> gaps;
    for (size_t k = 1; k < n; ++k) gaps.push_back(slices[k].along - slices[k - 1].along);
    for (size_t k = 1; k < n; ++k)
      if (!(gaps[k - 1] > 1e-6))
        fail(folder, fmt::format("{} and {} are at the same position ({:.6g} mm along the normal): a repeated "
                                 "slice or two series",
                                 slices[k - 1].path, slices[k].path, slices[k].along));
    std::vector<double> sorted = gaps;
    std::sort(sorted.begin(), sorted.end());
    spacing = sorted[sorted.size() / 2];
    for (size_t k = 1; k < n; ++k) {
      const double g = gaps[k - 1];
      if (std::abs(g - spacing) <= std::max(0.01 * spacing, 0.01)) continue;
      const double ratio = g / spacing;
      if (std::abs(ratio - std::round(ratio)) < 0.05 && ratio > 1.5)
        fail(folder, fmt::format("{:.0f} slice{} missing between {} and {} (a gap of {:.6g} mm, the series' "
                                 "spacing {:.6g} mm)",
                                 std::round(ratio) - 1, std::round(ratio) - 1 > 1 ? "s" : "", slices[k - 1].path,
                                 slices[k].path, g, spacing));
      fail(folder, fmt::format("uneven slice spacing: {:.6g} mm between {} and {}, {:.6g} mm elsewhere; a volume "
                               "needs even spacing",
                               g, slices[k - 1].path, slices[k].path, spacing));
    }
  }
  check_dims(folder, s0.cols, s0.rows, static_cast<int64_t>(n), 1, options);
  Volume vol;
  vol.nx = s0.cols;
  vol.ny = s0.rows;
  vol.nz = static_cast<int>(n);
  vol.source = folder;
  vol.voxel_type = s0.scalar_name;
  // Index → LPS: P0 + i·Δcol·row_dir + j·Δrow·col_dir + k·step, where the
  // step is the mean offset between neighbouring slices (which also covers a
  // gantry tilt, where it is not along the normal); then LPS → RAS.
  const Vec3 ax = s0.row_dir * s0.col_spacing, ay = s0.col_dir * s0.row_spacing;
  const Vec3 az = n > 1 ? (slices.back().position - slices.front().position) / static_cast<double>(n - 1)
                        : normal * std::max(s0.row_spacing, s0.col_spacing);
  const Vec3 p0 = slices.front().position;
  const Vec3 cols[4] = {ax, ay, az, p0};
  for (int r = 0; r < 3; ++r) {
    const double sign = r < 2 ? -1 : 1;
    for (int c = 0; c < 4; ++c) vol.affine[static_cast<size_t>(r)][static_cast<size_t>(c)] = sign * cols[c][r];
  }
  check_affine(folder, vol);
  // The pixels, slice by slice, each with its own rescale.
  const size_t per_slice = static_cast<size_t>(vol.nx) * static_cast<size_t>(vol.ny);
  vol.data.assign(per_slice * n, 0.0f);
  const VoxelType type = voxel_type_of(s0.scalar);
  const size_t bytes = per_slice * static_cast<size_t>(voxel_bytes(type));
  std::vector<unsigned char> buffer;
  std::vector<float> values(per_slice);
  for (size_t k = 0; k < n; ++k) {
    gdcm::ImageReader reader;
    reader.SetFileName(slices[k].path.c_str());
    if (!reader.Read()) fail(slices[k].path, "could not be read again");
    // Native (uncompressed) pixels: GDCM reads a short Pixel Data element
    // with a warning only, so its length is checked here.
    const gdcm::DataSet& ds = reader.GetFile().GetDataSet();
    const gdcm::Tag pixel_tag(0x7FE0, 0x0010);
    if (!ds.FindDataElement(pixel_tag)) fail(slices[k].path, "no Pixel Data (7FE0,0010)");
    const gdcm::ByteValue* raw = ds.GetDataElement(pixel_tag).GetByteValue();
    if (raw != nullptr && (raw->GetLength() < bytes || !pixel_data_fits(slices[k].path, raw->GetLength())))
      fail(slices[k].path, fmt::format("truncated file: the Pixel Data of {} bytes ({}x{} {}) does not fit in the "
                                       "file",
                                       raw->GetLength(), vol.nx, vol.ny, s0.scalar_name));
    const gdcm::Image& img = reader.GetImage();
    if (img.GetBufferLength() != bytes)
      fail(slices[k].path, fmt::format("the pixel data holds {} bytes, expected {} ({}x{} {})",
                                       img.GetBufferLength(), bytes, vol.nx, vol.ny, s0.scalar_name));
    buffer.resize(bytes);
    if (!img.GetBuffer(reinterpret_cast<char*>(buffer.data())))
      fail(slices[k].path, "the pixel data could not be decoded (a truncated file or an unsupported compression)");
    // GDCM hands the pixels over in the machine's byte order.
    convert_voxels(buffer, type, false, slices[k].slope, slices[k].intercept, values);
    std::copy(values.begin(), values.end(), vol.data.begin() + static_cast<std::ptrdiff_t>(k * per_slice));
  }
  check_finite(folder, vol);
  if (!skipped.empty())
    vol.warnings.push_back(fmt::format("{}: {} file{} that are not DICOM images left out (the first: {})", folder,
                                       skipped.size(), skipped.size() == 1 ? "" : "s", skipped.front()));
  return vol;
}

}  // namespace raycast::volume
