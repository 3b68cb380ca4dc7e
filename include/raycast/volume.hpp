// raycast — volume rendering of scans (CT, MRI): readers, transfer
// functions, ray casting, slices and measurement (issue 21).
//
// The world is RAS+ in millimetres (NIfTI's convention): +x towards the
// patient's right, +y anterior, +z superior. Voxel (i, j, k) has its centre at
// world = A · (i, j, k, 1), A the volume's 3×4 affine.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "raycast/error.hpp"
#include "raycast/mass.hpp"
#include "raycast/scene.hpp"
#include "raycast/vec.hpp"

namespace raycast::volume {

/// A scalar volume, values in the file's rescaled units (Hounsfield for CT),
/// stored as float, i fastest then j then k.
struct Volume {
  int nx = 0, ny = 0, nz = 0;
  std::vector<float> data;
  /// Index → world (mm, RAS+): row r of the 3×4 matrix gives world[r].
  std::array<std::array<double, 4>, 3> affine{{{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}}};
  std::string source;      // the file (or "phantom")
  std::string voxel_type;  // "uint8", "int16", "float32", ... as stored in the file
  int volumes = 1;         // the number of volumes (time points) in the file
  std::vector<std::string> warnings;  // what the reader noticed but did not refuse

  float at(int i, int j, int k) const {
    return data[(static_cast<size_t>(k) * static_cast<size_t>(ny) + static_cast<size_t>(j)) *
                    static_cast<size_t>(nx) +
                static_cast<size_t>(i)];
  }
  size_t voxel_count() const {
    return static_cast<size_t>(nx) * static_cast<size_t>(ny) * static_cast<size_t>(nz);
  }
  Vec3 to_world(const Vec3& ijk) const;
  /// The length in mm of one step along index axis a (0, 1, 2).
  double spacing(int axis) const;
  /// The smallest and largest voxel value.
  std::pair<float, float> range() const;
};

/// Raw voxels: what the command line says about a headerless file.
struct RawLayout {
  int nx = 0, ny = 0, nz = 0;
  std::string type = "uint16";  // uint8 int8 uint16 int16 uint32 int32 float32 float64
  bool big_endian = false;
  uint64_t offset = 0;    // bytes to skip
  Vec3 spacing{1, 1, 1};  // mm
};

struct ReadOptions {
  int volume = 0;  // which volume (time point) of a 4-D file
  /// Refuse files with more voxels than this (checked from the header, before allocating).
  uint64_t max_voxels = uint64_t{1} << 30;
};

/// Reads .nii / .nii.gz (NIfTI-1 and -2), .nrrd / .nhdr, .mha / .mhd, or a
/// DICOM series folder, by the name. Throws raycast::Error naming the file
/// (and the line of a text header) for everything malformed or unsupported.
Volume read_volume(const std::string& path, const ReadOptions& options = {});
Volume read_nifti(const std::string& path, const ReadOptions& options = {});
Volume read_nrrd(const std::string& path, const ReadOptions& options = {});
Volume read_metaimage(const std::string& path, const ReadOptions& options = {});
Volume read_raw(const std::string& path, const RawLayout& layout, const ReadOptions& options = {});
/// A DICOM series: the image files of one folder (through GDCM), sorted by
/// Image Position (Patient) along the slice normal, the spacing from the
/// positions, Rescale Slope / Intercept applied per slice, LPS → RAS. A
/// folder of several series, with a missing slice, uneven spacing, repeated
/// positions or slices that differ in size, orientation or pixel type is
/// refused naming the files; files that are not DICOM images are left out
/// with a warning (Volume::warnings).
Volume read_dicom(const std::string& folder, const ReadOptions& options = {});

/// Writes a NIfTI-1 file (.nii, or gzip-compressed .nii.gz) with the volume's
/// affine as its sform and qform (when the affine is a rotation times a
/// scale), voxels as float32 or — type "uint16"/"int16" — rounded integers
/// stored as (value − inter) / slope.
void write_nifti(const std::string& path, const Volume& volume, const std::string& type = "float32",
                 double slope = 1, double inter = 0);

/// The 3-D Shepp–Logan head phantom, n³ voxels spanning 2·half_mm
/// millimetres, centred on the origin, in Hounsfield-like units (air −1000,
/// skull 1000, brain 40, ventricles 0, lesions 80). A voxel that a surface
/// crosses is the mean over `supersample`³ points inside it (partial
/// volume, as a scanner sees it), so surfaces are smooth, not stairs.
Volume shepp_logan(int n, double half_mm = 100, int supersample = 4);
/// The ten ellipsoids: centre and semi-axes in mm for a phantom of half_mm,
/// the rotation (rows: the ellipsoid's axes in world), and the value added.
struct Ellipsoid {
  Vec3 center, semi_axes;
  std::array<Vec3, 3> axes;
  double value;
};
std::vector<Ellipsoid> shepp_logan_ellipsoids(double half_mm = 100);

/// A piecewise-linear transfer function: colour (linear RGB) and opacity per
/// millimetre of path over the value.
struct TransferFunction {
  struct Point {
    double value, r, g, b, opacity;
  };
  std::vector<Point> points;  // sorted by value, at least one
  std::string name;
  bool relative = false;  // values are fractions of the volume's range (0 = its minimum, 1 = its maximum)
};
/// A preset ("ct-bone", "ct-soft", "mr") or a JSON file {"points": [[v, r, g, b, opacity], ...]}.
TransferFunction load_transfer_function(const std::string& name_or_file);
TransferFunction parse_transfer_function(const std::string& json_text, const std::string& file);
std::vector<std::string> transfer_presets();

enum class Mode { kComposite, kShaded, kMip, kMinip, kAverage, kIso };

struct RenderOptions {
  Mode mode = Mode::kComposite;
  int width = 512, height = 512;
  int threads = 0;  // 0: all cores
  /// A camera as in `raycast render`; used unless view_axis >= 0.
  Camera camera;
  /// -1: the camera; 0, 1, 2: the exact axis-aligned view along i, j or k
  /// (one pixel per voxel column, the image's size the volume's).
  int view_axis = -1;
  double step = 0;  // sample spacing in mm; 0: the smallest voxel spacing
  bool jitter = true;
  bool early_termination = true;
  double termination_opacity = 0.99;
  bool skip_empty = true;
  TransferFunction tf;
  double window = 0, level = 0;  // grey modes; window 0: the volume's range
  double iso = 0;
  Color iso_color{0.9, 0.85, 0.75, 1};
  Color background{0, 0, 0, 1};
  /// Only the inside of this solid is rendered (nullptr: everything).
  const Scene* clip = nullptr;
  const std::atomic<bool>* cancel = nullptr;
  /// When set, called with the fraction done after each tile, from the
  /// worker threads (the CLI's progress bar stores it in an atomic).
  std::function<void(double)> progress;
};

struct RenderResult {
  int width = 0, height = 0;
  std::vector<float> rgb;     // linear RGB, row 0 at the top
  std::vector<float> values;  // per pixel: the projected value (mip/minip/average), the opacity
                              // (composite, shaded; 0 on a miss), the distance to the surface
                              // (iso); NaN on a miss
  std::vector<float> depth;   // distance along the ray to the iso surface (or where the opacity
                              // passes 0.5); +inf on a miss
  uint64_t samples = 0;       // trilinear samples taken
  double seconds = 0;
};

/// Renders one picture; a Renderer keeps the volume's min/max macro-cell
/// grid between pictures (the transfer function's empty cells are found
/// again for each, which is cheap).
class Renderer {
 public:
  explicit Renderer(const Volume& volume);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;
  /// Throws raycast::Error("interrupted") when options.cancel becomes true.
  RenderResult render(const RenderOptions& options) const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};
RenderResult render(const Volume& volume, const RenderOptions& options);

/// Output files (whole or not at all; "-" is standard output). A linear RGB
/// picture as an 8-bit sRGB PNG; values as a grey PNG through the window
/// (code = 255 · clamp((v − (level − window/2)) / window), NaN → 0); values
/// as a one-channel PFM.
void write_rgb(const std::string& path, int width, int height, const std::vector<float>& rgb);
void write_grey(const std::string& path, int width, int height, const std::vector<float>& values,
                double window, double level);
void write_values_pfm(const std::string& path, int width, int height, const std::vector<float>& values);
/// A picture as 8-bit RGBA (a window's texture): linear RGB sRGB-encoded,
/// or with `grey` the codes of write_grey (r.rgb holds the grey modes'
/// windowed values).
void to_rgba8(const RenderResult& r, bool grey, std::vector<uint8_t>& rgba);

/// A camera that frames the volume: looking at its centre from heading and
/// pitch (degrees; the conventions sheet's), the whole box in view.
Camera frame_volume(const Volume& volume, double aspect, double heading, double pitch, double fov,
                    bool orthographic);

/// A slice: axis 0..2 and a voxel index, or a world plane (axis 0..2 = x,
/// y, z in mm) sampled trilinearly. Values in the image, row 0 at the top.
struct Slice {
  int width = 0, height = 0;
  std::vector<float> values;  // NaN outside the volume
};
Slice index_slice(const Volume& volume, int axis, int index);
Slice world_slice(const Volume& volume, int axis, double position_mm, double pixel_mm = 0);

/// The region above `iso` (trilinear), inside `clip` when given: its volume
/// in mm³ with an error estimate (quadrature + sampling).
struct MeasureOptions {
  double iso = 0;
  double density = 0;  // g/cm³ for a mass; 0: no mass
  const Scene* clip = nullptr;
  double tolerance = 1e-3;  // relative, of the quadrature (the sampling error is usually larger)
  int threads = 0;
  const std::atomic<bool>* cancel = nullptr;
};
struct Measurement {
  Estimate volume;  // mm³
  Estimate mass;    // g (when a density was given)
  double quadrature_error = 0, sampling_error = 0;
  bool converged = false;
  double tolerance = 0;
  uint64_t rays = 0;
  double seconds = 0;
};
Measurement measure(const Volume& volume, const MeasureOptions& options);

}  // namespace raycast::volume
