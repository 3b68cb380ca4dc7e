// Height maps from files the tests write themselves: PNG codes, GeoTIFFs
// (projected and geographic) and an SRTM .hgt tile made with GDAL's C API;
// malformed inputs rejected with the file named.
#include <cpl_conv.h>
#include <gdal.h>
#include <gtest/gtest.h>
#include <ogr_srs_api.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <raycast/error.hpp>
#include <raycast/terrain.hpp>
#include <string>
#include <vector>

#include "io/image.hpp"
#include "terrain/height_field.hpp"

namespace {

using raycast::Terrain;
using raycast::TerrainLoadOptions;

std::string tmp(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) / "terrain_io";
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

std::string load_error(const std::string& path, const TerrainLoadOptions& o = {}) {
  try {
    (void)Terrain::load(path, o);
  } catch (const raycast::Error& e) {
    return e.what();
  }
  return "";
}

// Writes a Float32 (or Int16) single-band raster through a MEM dataset.
void write_raster(const std::string& path, const char* driver, int nx, int ny, const std::vector<double>& values,
                  const double gt[6], int epsg, bool has_nodata, double nodata, GDALDataType type) {
  GDALAllRegister();
  GDALDriverH mem = GDALGetDriverByName("MEM");
  GDALDatasetH src = GDALCreate(mem, "", nx, ny, 1, type, nullptr);
  ASSERT_NE(src, nullptr);
  GDALSetGeoTransform(src, const_cast<double*>(gt));
  OGRSpatialReferenceH srs = OSRNewSpatialReference(nullptr);
  OSRImportFromEPSG(srs, epsg);
  OSRSetAxisMappingStrategy(srs, OAMS_TRADITIONAL_GIS_ORDER);
  GDALSetSpatialRef(src, srs);
  OSRDestroySpatialReference(srs);
  GDALRasterBandH band = GDALGetRasterBand(src, 1);
  if (has_nodata) GDALSetRasterNoDataValue(band, nodata);
  std::vector<double> copy = values;
  ASSERT_EQ(GDALRasterIO(band, GF_Write, 0, 0, nx, ny, copy.data(), nx, ny, GDT_Float64, 0, 0), CE_None);
  GDALDatasetH out = GDALCreateCopy(GDALGetDriverByName(driver), path.c_str(), src, FALSE, nullptr, nullptr, nullptr);
  ASSERT_NE(out, nullptr) << CPLGetLastErrorMsg();
  GDALClose(out);
  GDALClose(src);
}

// Independent of the loader's formula: the usual series for a degree of
// latitude and of longitude on WGS 84 (good to about a centimetre).
double lat_degree_m(double phi) {
  const double p = phi * M_PI / 180;
  return 111132.954 - 559.822 * std::cos(2 * p) + 1.175 * std::cos(4 * p);
}
double lon_degree_m(double phi) {
  const double p = phi * M_PI / 180;
  return 111412.84 * std::cos(p) - 93.5 * std::cos(3 * p) + 0.118 * std::cos(5 * p);
}

TEST(TerrainIo, PngCodesScaledAndPlaced) {
  // 16-bit grey: code = 1000 + 7i + 300j; sample (i, j) at x = i·cell, y = (rows − 1 − j)·cell.
  const int nx = 5, ny = 4;
  std::vector<uint16_t> codes;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) codes.push_back(static_cast<uint16_t>(1000 + 7 * i + 300 * j));
  const std::string path = tmp("h16.png");
  raycast::write_png16(path, nx, ny, 1, codes.data());
  TerrainLoadOptions o;
  o.cell = 2.5;
  o.height_scale = 0.1;
  const Terrain t = Terrain::load(path, o);
  EXPECT_EQ(t.info().columns, nx);
  EXPECT_EQ(t.info().rows, ny);
  EXPECT_DOUBLE_EQ(t.info().cell_x, 2.5);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i)
      EXPECT_NEAR(t.height_at(i * 2.5, (ny - 1 - j) * 2.5), 0.1 * (1000 + 7 * i + 300 * j), 1e-3) << i << "," << j;
  // Between samples: bilinear.
  EXPECT_NEAR(t.height_at(1.25, 7.5), 0.1 * (1000 + 3.5), 1e-3);
  EXPECT_TRUE(std::isnan(t.height_at(-1, 0)));

  // 8-bit grey.
  std::vector<uint8_t> bytes{0, 10, 20, 255};
  const std::string p8 = tmp("h8.png");
  raycast::write_png8(p8, 2, 2, 1, bytes.data());
  const Terrain t8 = Terrain::load(p8);
  EXPECT_DOUBLE_EQ(t8.height_at(0, 1), 0);
  EXPECT_DOUBLE_EQ(t8.height_at(1, 1), 10);
  EXPECT_DOUBLE_EQ(t8.height_at(0, 0), 20);
  EXPECT_DOUBLE_EQ(t8.height_at(1, 0), 255);
}

TEST(TerrainIo, ProjectedGeoTiffWithNodata) {
  const int nx = 6, ny = 5;
  std::vector<double> v;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) v.push_back(100 + i + 10 * j);
  v[2 * nx + 3] = -9999;  // one hole, at column 3, row 2
  const double gt[6] = {500000, 30, 0, 5000000, 0, -30};  // UTM 32N, 30 m pixels
  const std::string path = tmp("utm.tif");
  write_raster(path, "GTiff", nx, ny, v, gt, 32632, true, -9999, GDT_Float32);
  TerrainLoadOptions o;
  o.cell = 7;  // the file's 30 m wins
  o.cell_given = true;
  const Terrain t = Terrain::load(path, o);
  EXPECT_DOUBLE_EQ(t.info().cell_x, 30);
  EXPECT_DOUBLE_EQ(t.info().cell_y, 30);
  EXPECT_FALSE(t.info().geographic);
  EXPECT_EQ(t.info().nodata_filled, 1u);
  ASSERT_EQ(t.info().warnings.size(), 2u);  // the hole, and --cell ignored
  int hole = 0, cell = 0;
  for (const std::string& w : t.info().warnings) {
    hole += w.find(path + ": 1 nodata sample filled") != std::string::npos;
    cell += w.find(path + ": --cell ignored") != std::string::npos;
  }
  EXPECT_EQ(hole, 1);
  EXPECT_EQ(cell, 1);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const double expected = 100 + i + 10 * j;  // the hole's 8 neighbours average to its own value
      EXPECT_NEAR(t.height_at(i * 30.0, (ny - 1 - j) * 30.0), expected, 1e-4) << i << "," << j;
    }
}

TEST(TerrainIo, GeographicGeoTiffCellsInMetres) {
  const int nx = 4, ny = 3;
  std::vector<double> v(nx * ny, 5.0);
  // One arc-second pixels, north-west corner at 6° E, 45.5° N.
  const double arcsec = 1.0 / 3600;
  const double gt[6] = {6, arcsec, 0, 45.5, 0, -arcsec};
  const std::string path = tmp("geo.tif");
  write_raster(path, "GTiff", nx, ny, v, gt, 4326, false, 0, GDT_Float32);
  const Terrain t = Terrain::load(path);
  EXPECT_TRUE(t.info().geographic);
  const double lat = 45.5 - 1.5 * arcsec;  // the tile's centre latitude
  EXPECT_NEAR(t.info().cell_x, lon_degree_m(lat) * arcsec, 1e-4);
  EXPECT_NEAR(t.info().cell_y, lat_degree_m(lat) * arcsec, 1e-4);
  EXPECT_GT(t.info().cell_y, t.info().cell_x * 1.3);  // a degree of longitude is shorter at 45°
}

TEST(TerrainIo, SrtmHgtTile) {
  // GDAL writes .hgt only at SRTM sizes (1201² is SRTM-3) and names.
  const int n = 1201;
  std::vector<double> v(static_cast<size_t>(n) * n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) v[static_cast<size_t>(j) * n + i] = (i % 97) + 2 * (j % 89);
  // A hole of 3x3 and a single sample.
  for (int j = 600; j < 603; ++j)
    for (int i = 300; i < 303; ++i) v[static_cast<size_t>(j) * n + i] = -32768;
  v[static_cast<size_t>(10) * n + 20] = -32768;
  const double px = 1.0 / 1200;
  const double gt[6] = {6 - 0.5 * px, px, 0, 46 + 0.5 * px, 0, -px};
  const std::string path = tmp("N45E006.hgt");
  write_raster(path, "SRTMHGT", n, n, v, gt, 4326, true, -32768, GDT_Int16);
  ASSERT_EQ(std::filesystem::file_size(path), static_cast<uintmax_t>(n) * n * 2);
  const Terrain t = Terrain::load(path);
  EXPECT_EQ(t.info().columns, n);
  EXPECT_EQ(t.info().rows, n);
  EXPECT_TRUE(t.info().geographic);
  EXPECT_EQ(t.info().nodata_filled, 10u);
  const double lat = 45.5;
  EXPECT_NEAR(t.info().cell_x, lon_degree_m(lat) * px, 1e-3);
  EXPECT_NEAR(t.info().cell_y, lat_degree_m(lat) * px, 1e-3);
  const double cx = t.info().cell_x, cy = t.info().cell_y;
  for (int j : {0, 1, 599, 1200})
    for (int i : {0, 5, 1199, 1200})
      EXPECT_NEAR(t.height_at(i * cx, (n - 1 - j) * cy), (i % 97) + 2 * (j % 89), 1e-6) << i << "," << j;
  // The filled samples lie within their neighbours' range.
  const double filled = t.height_at(301 * cx, (n - 1 - 601) * cy);
  EXPECT_GE(filled, (300 % 97) + 2 * (600 % 89) - 1e-6);
  EXPECT_LE(filled, (302 % 97) + 2 * (602 % 89) + 1e-6);
}

TEST(TerrainIo, FillNodataFromNeighboursFrontByFront) {
  // A row of 5 with both ends valid: the front fills inwards, each sample from those valid before it.
  std::vector<float> h{10, 0, 0, 0, 50};
  std::vector<uint8_t> invalid{0, 1, 1, 1, 0};
  bool ok = false;
  EXPECT_EQ(raycast::terrain::fill_nodata(h, invalid, 5, 1, ok), 3u);
  EXPECT_TRUE(ok);
  EXPECT_FLOAT_EQ(h[1], 10);
  EXPECT_FLOAT_EQ(h[3], 50);
  EXPECT_FLOAT_EQ(h[2], 30);  // from both, filled in the second pass
  std::vector<float> none{0, 0};
  std::vector<uint8_t> all{1, 1};
  EXPECT_EQ(raycast::terrain::fill_nodata(none, all, 2, 1, ok), 0u);
  EXPECT_FALSE(ok);
}

TEST(TerrainIo, MalformedInputsNamed) {
  EXPECT_NE(load_error("/nonexistent/map.png").find("/nonexistent/map.png: cannot read height map"),
            std::string::npos)
      << load_error("/nonexistent/map.png");
  const std::string text = tmp("not_a_map.png");
  std::ofstream(text) << "hello, not a PNG\n";
  EXPECT_NE(load_error(text).find(text + ": cannot read height map"), std::string::npos) << load_error(text);
  // A truncated PNG.
  std::vector<uint16_t> codes(64 * 64, 7);
  const std::string whole = tmp("whole.png"), cut = tmp("cut.png");
  raycast::write_png16(whole, 64, 64, 1, codes.data());
  std::filesystem::copy_file(whole, cut, std::filesystem::copy_options::overwrite_existing);
  std::filesystem::resize_file(cut, 60);
  EXPECT_NE(load_error(cut).find(cut + ":"), std::string::npos) << load_error(cut);
  // Colour is not a height.
  std::vector<uint8_t> rgb(4 * 4 * 3, 100);
  const std::string color = tmp("rgb.png");
  raycast::write_png8(color, 4, 4, 3, rgb.data());
  EXPECT_NE(load_error(color).find("expected a grey PNG height map"), std::string::npos) << load_error(color);
  // One sample is not a surface.
  const uint8_t one = 3;
  const std::string tiny = tmp("tiny.png");
  raycast::write_png8(tiny, 1, 1, 1, &one);
  EXPECT_NE(load_error(tiny).find("at least 2x2"), std::string::npos) << load_error(tiny);
  // A colour map of another size.
  TerrainLoadOptions o;
  o.color = color;
  EXPECT_NE(load_error(whole, o).find(color + ": colour map is 4x4, the height map 64x64"), std::string::npos)
      << load_error(whole, o);
  // Too many samples.
  TerrainLoadOptions small;
  small.max_samples = 100;
  EXPECT_NE(load_error(whole, small).find("more than the limit"), std::string::npos);
  // All nodata.
  const double gt[6] = {0, 1, 0, 10, 0, -1};
  const std::string empty = tmp("all_nodata.tif");
  write_raster(empty, "GTiff", 3, 3, std::vector<double>(9, -1), gt, 32632, true, -1, GDT_Float32);
  EXPECT_NE(load_error(empty).find("no valid sample"), std::string::npos) << load_error(empty);
  // A rotated raster.
  const double rotated[6] = {0, 1, 0.5, 10, 0.5, -1};
  const std::string rot = tmp("rotated.tif");
  write_raster(rot, "GTiff", 3, 3, std::vector<double>(9, 1), rotated, 32632, false, 0, GDT_Float32);
  EXPECT_NE(load_error(rot).find("rotated or sheared"), std::string::npos) << load_error(rot);
}

TEST(TerrainIo, ColourMapRowsMatchHeightRows) {
  const std::vector<uint8_t> heights{0, 0, 0, 0};
  const std::string hp = tmp("c_h.png");
  raycast::write_png8(hp, 2, 2, 1, heights.data());
  // Top-left red, top-right green, bottom-left blue, bottom-right white.
  const std::vector<uint8_t> rgb{255, 0, 0, 0, 255, 0, 0, 0, 255, 255, 255, 255};
  const std::string cp = tmp("c_c.png");
  raycast::write_png8(cp, 2, 2, 3, rgb.data());
  TerrainLoadOptions o;
  o.color = cp;
  const Terrain t = Terrain::load(hp, o);
  EXPECT_TRUE(t.info().has_color);
  // Looking straight down near each corner (y = 1 is the image's top row).
  raycast::TerrainRenderOptions ro;
  ro.width = ro.height = 5;
  ro.method = raycast::TerrainMethod::kExact;
  ro.fog = false;
  ro.sun_elevation_deg = 90;
  auto centre = [&](double x, double y) {
    raycast::TerrainCamera cam;
    cam.position = {x, y, 3};
    cam.pitch_deg = -89.9;
    cam.fov_deg = 1;
    const uint32_t c = t.render(cam, ro).rgba[12];
    return std::array<int, 3>{static_cast<int>(c & 0xFF), static_cast<int>((c >> 8) & 0xFF),
                              static_cast<int>((c >> 16) & 0xFF)};
  };
  const auto red = centre(0.01, 0.99), green = centre(0.99, 0.99), blue = centre(0.01, 0.01),
             white = centre(0.99, 0.01);
  EXPECT_GT(red[0], 2 * std::max(red[1], red[2]));
  EXPECT_GT(green[1], 2 * std::max(green[0], green[2]));
  EXPECT_GT(blue[2], 2 * std::max(blue[0], blue[1]));
  EXPECT_GT(std::min({white[0], white[1], white[2]}), 150);
}

}  // namespace
