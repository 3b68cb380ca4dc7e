// DICOM series (src/volume/dicom.cpp) on small series the test writes with
// GDCM's writer: the geometry (sorted by position, spacing from the
// positions, orientation, LPS → RAS) and the values (Rescale Slope and
// Intercept per slice) against the NIfTI of the same phantom, and every
// broken series refused naming the files.
#include <gdcmAttribute.h>
#include <gdcmDataElement.h>
#include <gdcmDataSet.h>
#include <gdcmFile.h>
#include <gdcmFileMetaInformation.h>
#include <gdcmTransferSyntax.h>
#include <gdcmWriter.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <raycast/volume.hpp>
#include <string>

namespace {

using namespace raycast;
using namespace raycast::volume;
namespace fs = std::filesystem;

std::string fresh_dir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("raycast_dicom_" + std::to_string(getpid())) / name;
  fs::remove_all(p);
  fs::create_directories(p);
  return p.string();
}

void put_text(gdcm::DataSet& ds, uint16_t g, uint16_t e, gdcm::VR vr, std::string value) {
  if (value.size() % 2 != 0) value += vr == gdcm::VR::UI ? '\0' : ' ';
  gdcm::DataElement de(gdcm::Tag(g, e));
  de.SetVR(vr);
  de.SetByteValue(value.data(), static_cast<uint32_t>(value.size()));
  ds.Replace(de);
}

std::string ds_list(std::initializer_list<double> v) {
  std::string s;
  for (double x : v) {
    if (!s.empty()) s += '\\';
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.8g", x);
    s += buf;
  }
  return s;
}

struct SeriesGeometry {
  Vec3 row{1, 0, 0}, col{0, 1, 0};  // LPS direction cosines
  Vec3 first{-50, -40, 10};         // LPS position of the first slice's first voxel
  double row_spacing = 0.8, col_spacing = 0.9, slice_gap = 2.5;
};

// Writes one slice: int16 stored values, the given rescale.
void write_slice(const std::string& file, const std::string& series, int nx, int ny, const int16_t* stored,
                 const Vec3& position, const SeriesGeometry& g, double slope, double inter) {
  gdcm::Writer w;
  gdcm::File& f = w.GetFile();
  gdcm::DataSet& ds = f.GetDataSet();
  const std::string sop_class = "1.2.840.10008.5.1.4.1.1.2";  // CT Image Storage
  static int instance = 0;
  const std::string sop_instance = "1.2.826.0.1.3680043.2.1125.9." + std::to_string(getpid()) + "." +
                                   std::to_string(++instance);
  put_text(ds, 0x0008, 0x0016, gdcm::VR::UI, sop_class);
  put_text(ds, 0x0008, 0x0018, gdcm::VR::UI, sop_instance);
  put_text(ds, 0x0008, 0x0060, gdcm::VR::CS, "CT");
  put_text(ds, 0x0020, 0x000D, gdcm::VR::UI, "1.2.826.0.1.3680043.2.1125.1");
  put_text(ds, 0x0020, 0x000E, gdcm::VR::UI, series);
  put_text(ds, 0x0020, 0x0032, gdcm::VR::DS, ds_list({position.x, position.y, position.z}));
  put_text(ds, 0x0020, 0x0037, gdcm::VR::DS, ds_list({g.row.x, g.row.y, g.row.z, g.col.x, g.col.y, g.col.z}));
  put_text(ds, 0x0028, 0x0030, gdcm::VR::DS, ds_list({g.row_spacing, g.col_spacing}));
  put_text(ds, 0x0018, 0x0050, gdcm::VR::DS, "7");  // a thickness unlike the spacing: not to be used
  put_text(ds, 0x0028, 0x1053, gdcm::VR::DS, ds_list({slope}));
  put_text(ds, 0x0028, 0x1052, gdcm::VR::DS, ds_list({inter}));
  put_text(ds, 0x0028, 0x0004, gdcm::VR::CS, "MONOCHROME2");
  auto put_us = [&](uint16_t e, uint16_t v) {
    gdcm::DataElement de(gdcm::Tag(0x0028, e));
    de.SetVR(gdcm::VR::US);
    de.SetByteValue(reinterpret_cast<const char*>(&v), 2);
    ds.Replace(de);
  };
  put_us(0x0002, 1);                              // samples per pixel
  put_us(0x0010, static_cast<uint16_t>(ny));      // rows
  put_us(0x0011, static_cast<uint16_t>(nx));      // columns
  put_us(0x0100, 16);                             // bits allocated
  put_us(0x0101, 16);                             // bits stored
  put_us(0x0102, 15);                             // high bit
  put_us(0x0103, 1);                              // signed
  gdcm::DataElement pixels(gdcm::Tag(0x7FE0, 0x0010));
  pixels.SetVR(gdcm::VR::OW);
  pixels.SetByteValue(reinterpret_cast<const char*>(stored), static_cast<uint32_t>(2 * nx * ny));
  ds.Replace(pixels);
  gdcm::FileMetaInformation& meta = f.GetHeader();
  meta.SetDataSetTransferSyntax(gdcm::TransferSyntax::ExplicitVRLittleEndian);
  w.SetFileName(file.c_str());
  ASSERT_TRUE(w.Write()) << file;
}

struct Phantom {
  int nx = 12, ny = 10, nz = 7;
  std::vector<int16_t> stored;  // i fastest, then j, then k
  std::vector<double> slope, inter;
};

Phantom make_phantom() {
  Phantom p;
  std::mt19937 rng(21);
  std::uniform_int_distribution<int> d(-500, 3000);
  p.stored.resize(static_cast<size_t>(p.nx * p.ny * p.nz));
  for (auto& s : p.stored) s = static_cast<int16_t>(d(rng));
  for (int k = 0; k < p.nz; ++k) {
    p.slope.push_back(k % 2 == 0 ? 1.0 : 0.5);  // a rescale per slice (powers of two: exact in float)
    p.inter.push_back(k % 3 == 0 ? -1024.0 : -1000.0);
  }
  return p;
}

// Writes the phantom's slices in a shuffled order of file names, so that the
// names do not sort by position; slice k at first + k·gap·normal (+ offset).
std::vector<std::string> write_series(const std::string& dir, const Phantom& p, const SeriesGeometry& g,
                                      const std::string& series = "1.2.826.0.1.3680043.2.1125.2") {
  std::vector<int> order(static_cast<size_t>(p.nz));
  for (int k = 0; k < p.nz; ++k) order[static_cast<size_t>(k)] = k;
  std::shuffle(order.begin(), order.end(), std::mt19937(5));
  const Vec3 normal = cross(g.row, g.col);
  std::vector<std::string> files(static_cast<size_t>(p.nz));
  for (int n = 0; n < p.nz; ++n) {
    const int k = order[static_cast<size_t>(n)];
    const std::string file = dir + "/IM" + std::to_string(1000 + n) + ".dcm";
    write_slice(file, series, p.nx, p.ny, p.stored.data() + static_cast<size_t>(k * p.nx * p.ny),
                g.first + normal * (k * g.slice_gap), g, p.slope[static_cast<size_t>(k)],
                p.inter[static_cast<size_t>(k)]);
    files[static_cast<size_t>(k)] = file;
  }
  return files;
}

// The same phantom as a NIfTI file, its affine worked out independently:
// RAS = diag(−1, −1, 1) · (first + i·Δcol·row + j·Δrow·col + k·gap·normal).
Volume nifti_twin(const Phantom& p, const SeriesGeometry& g, const std::string& dir) {
  Volume v;
  v.nx = p.nx, v.ny = p.ny, v.nz = p.nz;
  for (int k = 0; k < p.nz; ++k)
    for (int j = 0; j < p.ny; ++j)
      for (int i = 0; i < p.nx; ++i) {
        const size_t at = static_cast<size_t>((k * p.ny + j) * p.nx + i);
        v.data.push_back(static_cast<float>(p.stored[at] * p.slope[static_cast<size_t>(k)] +
                                            p.inter[static_cast<size_t>(k)]));
      }
  const Vec3 normal = cross(g.row, g.col);
  const Vec3 c[4] = {g.row * g.col_spacing, g.col * g.row_spacing, normal * g.slice_gap, g.first};
  for (int r = 0; r < 3; ++r)
    for (int col = 0; col < 4; ++col) v.affine[r][col] = (r < 2 ? -1 : 1) * c[col][r];
  write_nifti(dir + "/twin.nii", v);
  return read_nifti(dir + "/twin.nii");
}

void expect_same(const Volume& a, const Volume& b) {
  ASSERT_EQ(a.nx, b.nx);
  ASSERT_EQ(a.ny, b.ny);
  ASSERT_EQ(a.nz, b.nz);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) EXPECT_NEAR(a.affine[r][c], b.affine[r][c], 1e-5) << r << "," << c;
  ASSERT_EQ(a.data.size(), b.data.size());
  size_t differ = 0;
  for (size_t i = 0; i < a.data.size(); ++i) differ += a.data[i] != b.data[i] ? 1 : 0;
  EXPECT_EQ(differ, 0u);
}

template <typename F>
void expect_error(F read, const std::vector<std::string>& parts) {
  try {
    read();
    ADD_FAILURE() << "no error (expected '" << parts.front() << "')";
  } catch (const Error& e) {
    const std::string what = e.what();
    for (const std::string& part : parts) EXPECT_NE(what.find(part), std::string::npos) << what;
  }
}

TEST(VolumeDicom, AxialSeriesMatchesItsNiftiTwin) {
  const std::string dir = fresh_dir("axial");
  const Phantom p = make_phantom();
  const SeriesGeometry g;
  write_series(dir, p, g);
  const Volume twin = nifti_twin(p, g, fresh_dir("axial_twin"));
  const Volume v = read_volume(dir);  // a folder: DICOM
  expect_same(v, twin);
  EXPECT_EQ(v.voxel_type, "int16");
  EXPECT_TRUE(v.warnings.empty());
  // The spacing along k is the positions' 2.5 mm, not Slice Thickness's 7.
  EXPECT_NEAR(v.spacing(2), 2.5, 1e-9);
  EXPECT_NEAR(v.spacing(0), 0.9, 1e-9);
  EXPECT_NEAR(v.spacing(1), 0.8, 1e-9);
}

TEST(VolumeDicom, ObliqueDescendingSeriesMatchesItsNiftiTwin) {
  const std::string dir = fresh_dir("oblique");
  const Phantom p = make_phantom();
  SeriesGeometry g;
  // Rows and columns rotated 30° about the LPS z axis and tilted 20° about
  // x; a negative gap: the slices run against the normal.
  const double a = 30 * M_PI / 180, b = 20 * M_PI / 180;
  g.row = {std::cos(a), std::sin(a), 0};
  g.col = {-std::sin(a) * std::cos(b), std::cos(a) * std::cos(b), std::sin(b)};
  g.slice_gap = -1.25;
  g.first = {12.5, -7.25, 40};
  write_series(dir, p, g);
  // The reader sorts along the normal, so its first slice is the phantom's
  // last: the twin is the phantom with k reversed.
  Phantom rev = p;
  for (int k = 0; k < p.nz; ++k) {
    const int src = p.nz - 1 - k;
    std::copy_n(p.stored.begin() + src * p.nx * p.ny, p.nx * p.ny, rev.stored.begin() + k * p.nx * p.ny);
    rev.slope[static_cast<size_t>(k)] = p.slope[static_cast<size_t>(src)];
    rev.inter[static_cast<size_t>(k)] = p.inter[static_cast<size_t>(src)];
  }
  SeriesGeometry gr = g;
  gr.first = g.first + cross(g.row, g.col) * (g.slice_gap * (p.nz - 1));
  gr.slice_gap = -g.slice_gap;
  const Volume twin = nifti_twin(rev, gr, fresh_dir("oblique_twin"));
  expect_same(read_dicom(dir), twin);
}

TEST(VolumeDicom, BrokenSeriesRefused) {
  const Phantom p = make_phantom();
  const SeriesGeometry g;
  {  // a slice missing
    const std::string dir = fresh_dir("missing");
    const auto files = write_series(dir, p, g);
    fs::remove(files[3]);
    expect_error([&] { read_dicom(dir); }, {"1 slice missing", files[2], files[4]});
  }
  {  // uneven spacing
    const std::string dir = fresh_dir("uneven");
    const auto files = write_series(dir, p, g);
    std::vector<int16_t> slice(p.stored.begin(), p.stored.begin() + p.nx * p.ny);
    write_slice(files[5], "1.2.826.0.1.3680043.2.1125.2", p.nx, p.ny, slice.data(),
                g.first + Vec3{0, 0, 5 * g.slice_gap + 0.9}, g, 1, 0);
    expect_error([&] { read_dicom(dir); }, {"uneven slice spacing", files[5]});
  }
  {  // two series in one folder
    const std::string dir = fresh_dir("mixed");
    write_series(dir, p, g);
    std::vector<int16_t> slice(p.stored.begin(), p.stored.begin() + p.nx * p.ny);
    write_slice(dir + "/other.dcm", "1.2.826.0.1.3680043.2.1125.3", p.nx, p.ny, slice.data(),
                g.first + Vec3{0, 0, 100}, g, 1, 0);
    expect_error([&] { read_dicom(dir); }, {"mixed folder", "1.2.826.0.1.3680043.2.1125.3"});
  }
  {  // a repeated position
    const std::string dir = fresh_dir("repeated");
    write_series(dir, p, g);
    std::vector<int16_t> slice(p.stored.begin(), p.stored.begin() + p.nx * p.ny);
    write_slice(dir + "/again.dcm", "1.2.826.0.1.3680043.2.1125.2", p.nx, p.ny, slice.data(), g.first, g, 1, 0);
    expect_error([&] { read_dicom(dir); }, {"same position"});
  }
  {  // a malformed position
    const std::string dir = fresh_dir("badpos");
    const auto files = write_series(dir, p, g);
    std::vector<int16_t> slice(p.stored.begin(), p.stored.begin() + p.nx * p.ny);
    SeriesGeometry bad = g;
    bad.row_spacing = -1;
    write_slice(files[1], "1.2.826.0.1.3680043.2.1125.2", p.nx, p.ny, slice.data(), g.first + Vec3{0, 0, 2.5},
                bad, 1, 0);
    expect_error([&] { read_dicom(dir); }, {files[1], "Pixel Spacing"});
  }
  {  // nothing readable, and an empty folder
    const std::string dir = fresh_dir("none");
    expect_error([&] { read_dicom(dir); }, {dir, "empty folder"});
    std::ofstream(dir + "/notes.txt") << "not DICOM\n";
    expect_error([&] { read_dicom(dir); }, {dir, "no DICOM image"});
  }
  {  // a stray file is left out, with a warning
    const std::string dir = fresh_dir("stray");
    write_series(dir, p, g);
    std::ofstream(dir + "/README.txt") << "not DICOM\n";
    const Volume v = read_dicom(dir);
    EXPECT_EQ(v.nz, p.nz);
    ASSERT_EQ(v.warnings.size(), 1u);
    EXPECT_NE(v.warnings[0].find("README.txt"), std::string::npos) << v.warnings[0];
  }
  {  // a truncated slice
    const std::string dir = fresh_dir("truncated");
    const auto files = write_series(dir, p, g);
    fs::resize_file(files[2], fs::file_size(files[2]) - 40);
    expect_error([&] { read_dicom(dir); }, {files[2], "truncated"});
  }
}

}  // namespace
