// Height maps from files. Everything raster goes through GDAL: PNG (8- or
// 16-bit grey codes, scaled by --height-scale, spaced by --cell), GeoTIFF and
// SRTM .hgt tiles (elevations, cell sizes and nodata from the file). Colour
// maps are PNGs read by io/image.
#include <cpl_conv.h>
#include <cpl_error.h>
#include <fmt/format.h>
#include <gdal.h>
#include <ogr_srs_api.h>

#include <cmath>
#include <cstring>
#include <mutex>
#include <raycast/error.hpp>

#include "io/image.hpp"
#include "terrain/height_field.hpp"
// Last: renames the GDAL calls below to the table opened on first use.
#include "terrain/gdal_lazy.hpp"

namespace raycast::terrain {

namespace {

// GDAL's errors are collected rather than printed; the last one explains a failure.
struct QuietGdal {
  QuietGdal() {
    static std::once_flag once;
    std::call_once(once, [] { GDALAllRegister(); });
    CPLPushErrorHandler(CPLQuietErrorHandler);
    CPLErrorReset();
  }
  ~QuietGdal() { CPLPopErrorHandler(); }
  QuietGdal(const QuietGdal&) = delete;
  QuietGdal& operator=(const QuietGdal&) = delete;
  static std::string last() {
    const char* m = CPLGetLastErrorMsg();
    return m && *m ? m : "unknown GDAL error";
  }
};

struct Dataset {
  GDALDatasetH h = nullptr;
  ~Dataset() {
    if (h) GDALClose(h);
  }
};

// The file's elevation unit in metres ("" and metres are 1).
bool unit_in_metres(const char* unit, double& m) {
  std::string u = unit ? unit : "";
  for (char& ch : u) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  if (u.empty() || u == "m" || u == "metre" || u == "meter" || u == "metres" || u == "meters") {
    m = 1;
    return true;
  }
  if (u == "ft" || u == "foot" || u == "feet" || u == "international foot") {
    m = 0.3048;
    return true;
  }
  if (u == "us survey foot" || u == "us-ft") {
    m = 1200.0 / 3937.0;
    return true;
  }
  return false;
}

}  // namespace

void metres_per_degree(double latitude_deg, double& per_lon, double& per_lat) {
  // WGS 84: a = 6378137 m, f = 1/298.257223563. Radii of curvature (e.g.
  // Snyder, "Map Projections — A Working Manual", USGS 1987, eq. 4-18, 4-20):
  // meridional M = a(1 − e²)/(1 − e² sin²φ)^(3/2), prime vertical N = a/(1 − e² sin²φ)^(1/2);
  // a degree of latitude is M·π/180, a degree of longitude N·cos φ·π/180.
  constexpr double a = 6378137.0, fl = 1 / 298.257223563, e2 = fl * (2 - fl);
  const double phi = latitude_deg * M_PI / 180, s = std::sin(phi);
  const double w = 1 - e2 * s * s;
  per_lat = a * (1 - e2) / (w * std::sqrt(w)) * M_PI / 180;
  per_lon = a / std::sqrt(w) * std::cos(phi) * M_PI / 180;
}

uint64_t fill_nodata(std::vector<float>& h, std::vector<uint8_t>& invalid, int nx, int ny, bool& ok) {
  const size_t n = h.size();
  uint64_t filled = 0;
  std::vector<size_t> front, next;
  std::vector<uint8_t> queued(n, 0);
  auto for_neighbours = [&](size_t p, auto&& fn) {
    const int i = static_cast<int>(p % nx), k = static_cast<int>(p / nx);
    for (int dk = -1; dk <= 1; ++dk)
      for (int di = -1; di <= 1; ++di) {
        const int a = i + di, b = k + dk;
        if ((di || dk) && a >= 0 && b >= 0 && a < nx && b < ny) fn(static_cast<size_t>(b) * nx + a);
      }
  };
  size_t valid = 0;
  for (size_t p = 0; p < n; ++p) {
    if (!invalid[p]) {
      ++valid;
      continue;
    }
    bool touches = false;
    for_neighbours(p, [&](size_t q) { touches = touches || !invalid[q]; });
    if (touches) front.push_back(p), queued[p] = 1;
  }
  ok = valid > 0;
  if (!ok) return 0;
  std::vector<float> values;
  while (!front.empty()) {
    // Every sample of the front from the samples valid before it, so the order does not matter.
    values.resize(front.size());
    for (size_t f = 0; f < front.size(); ++f) {
      double sum = 0;
      int count = 0;
      for_neighbours(front[f], [&](size_t q) {
        if (!invalid[q]) sum += h[q], ++count;
      });
      values[f] = static_cast<float>(sum / count);
    }
    next.clear();
    for (size_t f = 0; f < front.size(); ++f) {
      h[front[f]] = values[f];
      invalid[front[f]] = 0;
      ++filled;
    }
    for (size_t p : front)
      for_neighbours(p, [&](size_t q) {
        if (invalid[q] && !queued[q]) queued[q] = 1, next.push_back(q);
      });
    front.swap(next);
  }
  return filled;
}

HeightField load_height_file(const std::string& path, const TerrainLoadOptions& options, TerrainInfo& info) {
  const FileLoc loc{path};
  const QuietGdal quiet;
  Dataset ds;
  ds.h = GDALOpenEx(path.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY, nullptr, nullptr, nullptr);
  if (!ds.h) throw Error(loc, fmt::format("cannot read height map: {}", QuietGdal::last()));
  const std::string driver = GDALGetDriverShortName(GDALGetDatasetDriver(ds.h));
  const int nx = GDALGetRasterXSize(ds.h), ny = GDALGetRasterYSize(ds.h), bands = GDALGetRasterCount(ds.h);
  if (bands < 1) throw Error(loc, "height map has no raster band");
  if (nx < 2 || ny < 2) throw Error(loc, fmt::format("height map is {}x{}: at least 2x2 samples are needed", nx, ny));
  if (static_cast<uint64_t>(nx) * static_cast<uint64_t>(ny) > options.max_samples)
    throw Error(loc, fmt::format("height map is {}x{} samples, more than the limit of {}", nx, ny,
                                 options.max_samples));
  GDALRasterBandH band = GDALGetRasterBand(ds.h, 1);
  const GDALDataType type = GDALGetRasterDataType(band);
  const bool png = driver == "PNG";
  if (png) {
    // A PNG height map is grey codes: colour belongs in --color.
    if (bands > 2 || GDALGetRasterColorInterpretation(band) == GCI_PaletteIndex)
      throw Error(loc, fmt::format("expected a grey PNG height map (8 or 16 bits), found {} channels{}; give "
                                   "colour with --color",
                                   bands, GDALGetRasterColorInterpretation(band) == GCI_PaletteIndex ? " (palette)" : ""));
    if (type != GDT_Byte && type != GDT_UInt16)
      throw Error(loc, "expected an 8- or 16-bit grey PNG height map");
  } else if (GDALDataTypeIsComplex(type)) {
    throw Error(loc, "height map has complex samples");
  }

  std::vector<double> raw(static_cast<size_t>(nx) * ny);
  if (GDALRasterIO(band, GF_Read, 0, 0, nx, ny, raw.data(), nx, ny, GDT_Float64, 0, 0) != CE_None)
    throw Error(loc, fmt::format("cannot read height map samples: {}", QuietGdal::last()));

  info.source = path;
  info.columns = nx;
  info.rows = ny;
  // A PNG's (and an unreferenced raster's) cells are square: --cell both ways.
  double cell_x = options.cell;
  double cell_y = cell_x;
  double scale = options.height_scale, offset = 0;
  bool flip_x = false, flip_y = false;
  if (png) {
    if (!(cell_x > 0) || !std::isfinite(cell_x)) throw Error(loc, "the cell size must be positive");
    if (!std::isfinite(scale)) throw Error(loc, "the height scale must be finite");
  } else {
    // Elevations as the file gives them: its scale and offset, its unit in metres.
    int has_scale = 0, has_offset = 0;
    const double s = GDALGetRasterScale(band, &has_scale), o = GDALGetRasterOffset(band, &has_offset);
    double unit = 1;
    if (!unit_in_metres(GDALGetRasterUnitType(band), unit))
      info.warnings.push_back(fmt::format("{}: elevation unit '{}' is not metres or feet; taken as metres", path,
                                          GDALGetRasterUnitType(band)));
    scale = (has_scale ? s : 1) * unit;
    offset = (has_offset ? o : 0) * unit;
    if (options.height_scale_given)
      info.warnings.push_back(fmt::format("{}: --height-scale ignored: the file's elevations are used", path));
    double gt[6];
    if (GDALGetGeoTransform(ds.h, gt) == CE_None) {
      if (gt[2] != 0 || gt[4] != 0)
        throw Error(loc, "height map is rotated or sheared (geotransform terms 2 and 4): not supported");
      if (!(gt[1] != 0 && gt[5] != 0 && std::isfinite(gt[1]) && std::isfinite(gt[5])))
        throw Error(loc, "height map has a degenerate geotransform (zero pixel size)");
      flip_x = gt[1] < 0;
      flip_y = gt[5] > 0;  // row 0 at the south edge
      const OGRSpatialReferenceH srs = GDALGetSpatialRef(ds.h);
      if (srs && OSRIsGeographic(srs)) {
        // Degrees (or the CRS's angular unit) to metres at the tile's centre latitude.
        const double to_deg = OSRGetAngularUnits(srs, nullptr) * 180 / M_PI;
        const double lat = (gt[3] + gt[5] * ny * 0.5) * to_deg;
        if (!(std::abs(lat) < 90)) throw Error(loc, fmt::format("centre latitude {} is not on the globe", lat));
        double per_lon = 0, per_lat = 0;
        metres_per_degree(lat, per_lon, per_lat);
        cell_x = std::abs(gt[1]) * to_deg * per_lon;
        cell_y = std::abs(gt[5]) * to_deg * per_lat;
        info.geographic = true;
      } else {
        const double unit_m = srs ? OSRGetLinearUnits(srs, nullptr) : 1.0;
        if (!srs) info.warnings.push_back(fmt::format("{}: no coordinate system: cells taken as metres", path));
        cell_x = std::abs(gt[1]) * unit_m;
        cell_y = std::abs(gt[5]) * unit_m;
      }
      if (options.cell_given) info.warnings.push_back(fmt::format("{}: --cell ignored: the file's cell size is used", path));
    } else if (!(cell_x > 0) || !std::isfinite(cell_x)) {
      throw Error(loc, "the cell size must be positive");
    }
  }

  HeightField f;
  f.nx = nx;
  f.ny = ny;
  f.cell_x = cell_x;
  f.cell_y = cell_y;
  f.h.resize(raw.size());
  int has_nodata = 0;
  const double nodata = GDALGetRasterNoDataValue(band, &has_nodata);
  std::vector<uint8_t> invalid(raw.size(), 0);
  uint64_t bad = 0;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const double code = raw[static_cast<size_t>(j) * nx + i];
      // Image row j = 0 is the north edge (unless the file says otherwise): lattice row ny − 1.
      const int si = flip_x ? nx - 1 - i : i, sk = flip_y ? j : ny - 1 - j;
      const size_t at = static_cast<size_t>(sk) * nx + si;
      const double v = code * scale + offset;
      if ((has_nodata && !png && code == nodata) || !std::isfinite(v)) {
        invalid[at] = 1;
        f.h[at] = 0;
        ++bad;
      } else {
        f.h[at] = static_cast<float>(v);
      }
    }
  if (bad > 0) {
    bool ok = false;
    info.nodata_filled = fill_nodata(f.h, invalid, nx, ny, ok);
    if (!ok) throw Error(loc, "height map has no valid sample (all are nodata)");
    info.warnings.push_back(
        fmt::format("{}: {} nodata sample{} filled from their neighbours", path, bad, bad == 1 ? "" : "s"));
  }
  info.cell_x = f.cell_x;
  info.cell_y = f.cell_y;
  f.update_range();
  return f;
}

void load_color_map(const std::string& path, HeightField& f, uint64_t max_samples) {
  const ImageF img = read_png(path, max_samples);
  if (img.width != f.nx || img.height != f.ny)
    throw Error(FileLoc{path}, fmt::format("colour map is {}x{}, the height map {}x{}: they must match",
                                           img.width, img.height, f.nx, f.ny));
  f.color.resize(static_cast<size_t>(f.nx) * f.ny);
  for (int j = 0; j < f.ny; ++j)
    for (int i = 0; i < f.nx; ++i) {
      const float* p = img.pixel(i, j);
      f.color[static_cast<size_t>(f.ny - 1 - j) * f.nx + i] =
          pack_rgba(linear_to_srgb8(p[0]), linear_to_srgb8(p[1]), linear_to_srgb8(p[2]));
    }
}

}  // namespace raycast::terrain
