// The scan readers on small files the tests write: every field that sets
// the geometry, and every malformed header or truncated file rejected with
// a clear error naming the file.
#include <gtest/gtest.h>
#include <unistd.h>
#include <zlib.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <raycast/volume.hpp>
#include <string>

namespace {

using namespace raycast;
using namespace raycast::volume;

std::string temp_dir() {
  static const std::string dir = [] {
    auto p = std::filesystem::temp_directory_path() / ("raycast_volume_" + std::to_string(getpid()));
    std::filesystem::create_directories(p);
    return p.string();
  }();
  return dir;
}

std::string path(const std::string& name) { return temp_dir() + "/" + name; }

void write_bytes(const std::string& file, const std::string& bytes) {
  std::ofstream out(file, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

std::string read_bytes(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

template <typename T>
void poke(std::string& b, size_t at, T v) {
  std::memcpy(b.data() + at, &v, sizeof v);
}

Volume small_volume(int nx, int ny, int nz, uint32_t seed) {
  Volume v;
  v.nx = nx, v.ny = ny, v.nz = nz;
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> d(-1000, 2000);
  for (size_t i = 0; i < v.voxel_count(); ++i) v.data.push_back(static_cast<float>(d(rng)));
  return v;
}

// Expects read to throw raycast::Error whose message names the file and contains `part`.
template <typename F>
void expect_error(F read, const std::string& file, const std::string& part) {
  try {
    read();
    ADD_FAILURE() << "no error for " << file << " (expected '" << part << "')";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(file), std::string::npos) << what;
    EXPECT_NE(what.find(part), std::string::npos) << what;
  }
}

void expect_affine(const Volume& v, const std::array<std::array<double, 4>, 3>& a, double tol) {
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) EXPECT_NEAR(v.affine[r][c], a[r][c], tol) << r << "," << c;
}

TEST(VolumeNifti, RoundTripFloatAndSform) {
  Volume v = small_volume(5, 4, 3, 1);
  v.affine = {{{0, -2, 0, 10}, {1.5, 0, 0, -20}, {0, 0, 3, 5}}};
  write_nifti(path("a.nii"), v);
  const Volume r = read_nifti(path("a.nii"));
  EXPECT_EQ(r.nx, 5);
  EXPECT_EQ(r.ny, 4);
  EXPECT_EQ(r.nz, 3);
  EXPECT_EQ(r.voxel_type, "float32");
  EXPECT_EQ(r.data, v.data);
  expect_affine(r, v.affine, 1e-6);
  EXPECT_NEAR(r.spacing(0), 1.5, 1e-6);
  EXPECT_NEAR(r.spacing(1), 2, 1e-6);
}

TEST(VolumeNifti, GzipAndRescaledUint16) {
  Volume v = small_volume(6, 5, 4, 2);
  write_nifti(path("b.nii.gz"), v, "uint16", 1, -1024);
  // Really compressed: the gzip magic.
  const std::string bytes = read_bytes(path("b.nii.gz"));
  ASSERT_GE(bytes.size(), 2u);
  EXPECT_EQ(static_cast<unsigned char>(bytes[0]), 0x1f);
  EXPECT_EQ(static_cast<unsigned char>(bytes[1]), 0x8b);
  const Volume r = read_volume(path("b.nii.gz"));
  EXPECT_EQ(r.voxel_type, "uint16");
  EXPECT_EQ(r.data, v.data);  // whole HU values survive value + 1024 as uint16
}

TEST(VolumeNifti, QformQuaternionAndUnits) {
  Volume v = small_volume(3, 3, 3, 3);
  write_nifti(path("q.nii"), v);
  std::string b = read_bytes(path("q.nii"));
  poke<int16_t>(b, 254, 0);  // no sform
  poke<int16_t>(b, 252, 1);  // qform
  // A rotation of 90° about z: quaternion (a, b, c, d) = (cos 45°, 0, 0, sin 45°).
  const float s = static_cast<float>(std::sqrt(0.5));
  poke<float>(b, 256, 0.0f);
  poke<float>(b, 260, 0.0f);
  poke<float>(b, 264, s);
  poke<float>(b, 268, 1.0f);
  poke<float>(b, 272, 2.0f);
  poke<float>(b, 276, 3.0f);
  poke<float>(b, 76, -1.0f);  // qfac −1: k flipped
  poke<float>(b, 80, 2.0f);
  poke<float>(b, 84, 3.0f);
  poke<float>(b, 88, 4.0f);
  b[123] = 1;  // metres
  write_bytes(path("q.nii"), b);
  const Volume r = read_nifti(path("q.nii"));
  // R = [[0,-1,0],[1,0,0],[0,0,1]], columns scaled by (2, 3, −4), ×1000 for metres.
  expect_affine(r, {{{0, -3000, 0, 1000}, {2000, 0, 0, 2000}, {0, 0, -4000, 3000}}}, 1e-2);
}

TEST(VolumeNifti, PixdimOnlyAndBigEndian) {
  Volume v = small_volume(4, 3, 2, 4);
  write_nifti(path("p.nii"), v, "int16");
  std::string b = read_bytes(path("p.nii"));
  poke<int16_t>(b, 254, 0);
  poke<int16_t>(b, 252, 0);
  write_bytes(path("p.nii"), b);
  Volume r = read_nifti(path("p.nii"));
  expect_affine(r, {{{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}}}, 1e-9);
  EXPECT_EQ(r.data, v.data);
  // The same file byte-swapped field by field is read the same.
  std::string be = b;
  auto swap_at = [&](size_t at, size_t n) { std::reverse(be.begin() + static_cast<long>(at), be.begin() + static_cast<long>(at + n)); };
  swap_at(0, 4);
  for (int i = 0; i < 8; ++i) swap_at(40 + 2 * static_cast<size_t>(i), 2);
  swap_at(70, 2);
  swap_at(72, 2);
  for (int i = 0; i < 8; ++i) swap_at(76 + 4 * static_cast<size_t>(i), 4);
  swap_at(108, 4);
  swap_at(112, 4);
  swap_at(116, 4);
  for (size_t at = 352; at < be.size(); at += 2) swap_at(at, 2);
  write_bytes(path("pbe.nii"), be);
  r = read_nifti(path("pbe.nii"));
  EXPECT_EQ(r.data, v.data);
  EXPECT_NEAR(r.spacing(2), 1, 1e-9);
}

TEST(VolumeNifti, Nifti2AndFourD) {
  // A hand-written NIfTI-2 header: 2x2x2, 3 volumes, float64.
  std::string b(544, '\0');
  poke<int32_t>(b, 0, 540);
  std::memcpy(b.data() + 4, "n+2\0\r\n\032\n", 8);
  poke<int16_t>(b, 12, 64);
  poke<int16_t>(b, 14, 64);
  const int64_t dim[8] = {4, 2, 2, 2, 3, 1, 1, 1};
  for (int i = 0; i < 8; ++i) poke<int64_t>(b, 16 + 8 * static_cast<size_t>(i), dim[i]);
  const double pixdim[8] = {1, 0.5, 0.5, 2, 1, 1, 1, 1};
  for (int i = 0; i < 8; ++i) poke<double>(b, 104 + 8 * static_cast<size_t>(i), pixdim[i]);
  poke<int64_t>(b, 168, 544);
  poke<double>(b, 176, 2.0);  // slope
  poke<double>(b, 184, 1.0);  // inter
  poke<int32_t>(b, 500, 2);   // mm
  for (int t = 0; t < 3; ++t)
    for (int i = 0; i < 8; ++i) {
      const double x = 100 * t + i;
      b.append(reinterpret_cast<const char*>(&x), 8);
    }
  write_bytes(path("n2.nii"), b);
  const Volume r0 = read_nifti(path("n2.nii"));
  EXPECT_EQ(r0.volumes, 3);
  EXPECT_FLOAT_EQ(r0.data[5], 2 * 5 + 1);
  ReadOptions o;
  o.volume = 2;
  const Volume r2 = read_nifti(path("n2.nii"), o);
  EXPECT_FLOAT_EQ(r2.data[5], 2 * 205 + 1);
  EXPECT_NEAR(r2.spacing(2), 2, 1e-12);
  o.volume = 3;
  expect_error([&] { read_nifti(path("n2.nii"), o); }, path("n2.nii"), "3 volumes");
}

TEST(VolumeNifti, MalformedRejected) {
  Volume v = small_volume(4, 4, 4, 5);
  write_nifti(path("good.nii"), v);
  const std::string good = read_bytes(path("good.nii"));
  auto variant = [&](const std::string& name, auto edit) {
    std::string b = good;
    edit(b);
    write_bytes(path(name), b);
    return path(name);
  };
  std::string f = variant("size.nii", [](std::string& b) { poke<int32_t>(b, 0, 123); });
  expect_error([&] { read_nifti(f); }, f, "sizeof_hdr");
  f = variant("magic.nii", [](std::string& b) { std::memcpy(b.data() + 344, "xyz\0", 4); });
  expect_error([&] { read_nifti(f); }, f, "magic");
  f = variant("rgb.nii", [](std::string& b) {
    poke<int16_t>(b, 70, 128);
    poke<int16_t>(b, 72, 24);
  });
  expect_error([&] { read_nifti(f); }, f, "components");
  f = variant("vector.nii", [](std::string& b) {
    poke<int16_t>(b, 40, 5);
    poke<int16_t>(b, 48, 1);
    poke<int16_t>(b, 50, 3);
  });
  expect_error([&] { read_nifti(f); }, f, "components");
  f = variant("negdim.nii", [](std::string& b) { poke<int16_t>(b, 44, -4); });
  expect_error([&] { read_nifti(f); }, f, "dim[2]");
  f = variant("bitpix.nii", [](std::string& b) { poke<int16_t>(b, 72, 16); });
  expect_error([&] { read_nifti(f); }, f, "bitpix");
  f = variant("offset.nii", [](std::string& b) { poke<float>(b, 108, 100.0f); });
  expect_error([&] { read_nifti(f); }, f, "vox_offset");
  f = variant("datatype.nii", [](std::string& b) { poke<int16_t>(b, 70, 999); });
  expect_error([&] { read_nifti(f); }, f, "datatype");
  f = variant("singular.nii", [](std::string& b) {
    for (size_t at = 280; at < 328; at += 4) poke<float>(b, at, 0.0f);
  });
  expect_error([&] { read_nifti(f); }, f, "singular");
  f = variant("nan.nii", [](std::string& b) { poke<float>(b, 280, std::nanf("")); });
  expect_error([&] { read_nifti(f); }, f, "non-finite");
  f = variant("short.nii", [](std::string& b) { b.resize(352 + 4 * 64 - 7); });
  expect_error([&] { read_nifti(f); }, f, "truncated");
  f = variant("header.nii", [](std::string& b) { b.resize(200); });
  expect_error([&] { read_nifti(f); }, f, "truncated NIfTI header");
  // A header that claims a huge volume is refused before allocating.
  f = variant("huge.nii", [](std::string& b) {
    poke<int16_t>(b, 42, 32767);
    poke<int16_t>(b, 44, 32767);
    poke<int16_t>(b, 46, 32767);
  });
  expect_error([&] { read_nifti(f); }, f, "voxels is more than the limit");
  expect_error([&] { read_nifti(path("missing.nii")); }, path("missing.nii"), "cannot open");
  // A corrupt gzip stream.
  std::string gz = read_bytes(path("good.nii"));
  write_nifti(path("good.nii.gz"), v);
  std::string g = read_bytes(path("good.nii.gz"));
  g.resize(g.size() / 2);
  write_bytes(path("cut.nii.gz"), g);
  expect_error([&] { read_volume(path("cut.nii.gz")); }, path("cut.nii.gz"), "");
}

TEST(VolumeNrrd, AttachedDetachedGzipAndLps) {
  Volume v = small_volume(3, 4, 5, 6);
  std::string raw;
  for (float x : v.data) {
    const int16_t s = static_cast<int16_t>(x);
    raw.append(reinterpret_cast<const char*>(&s), 2);
  }
  const std::string header =
      "NRRD0004\n# a comment\ntype: short\ndimension: 3\nsizes: 3 4 5\nencoding: raw\nendian: little\n"
      "space: left-posterior-superior\nspace directions: (0.5,0,0) (0,0.75,0) (0,0,2)\n"
      "space origin: (10,20,30)\nunits:=mm\n";
  write_bytes(path("a.nrrd"), header + "\n" + raw);
  Volume r = read_volume(path("a.nrrd"));
  EXPECT_EQ(r.data, v.data);
  // LPS: x and y negated on the way in.
  expect_affine(r, {{{-0.5, 0, 0, -10}, {0, -0.75, 0, -20}, {0, 0, 2, 30}}}, 1e-12);
  // Detached: .nhdr + raw file, RAS, CRLF line ends.
  write_bytes(path("a.raw"), raw);
  write_bytes(path("a.nhdr"),
              "NRRD0004\r\ntype: int16\r\ndimension: 3\r\nsizes: 3 4 5\r\nencoding: raw\r\nendian: little\r\n"
              "space: RAS\r\nspacings: 1 2 3\r\ndata file: a.raw\r\n");
  r = read_volume(path("a.nhdr"));
  EXPECT_EQ(r.data, v.data);
  expect_affine(r, {{{1, 0, 0, 0}, {0, 2, 0, 0}, {0, 0, 3, 0}}}, 1e-12);
  // Attached gzip.
  std::string packed(compressBound(static_cast<uLong>(raw.size())) + 64, '\0');
  z_stream z{};
  ASSERT_EQ(deflateInit2(&z, 6, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY), Z_OK);
  z.next_in = reinterpret_cast<Bytef*>(raw.data());
  z.avail_in = static_cast<uInt>(raw.size());
  z.next_out = reinterpret_cast<Bytef*>(packed.data());
  z.avail_out = static_cast<uInt>(packed.size());
  ASSERT_EQ(deflate(&z, Z_FINISH), Z_STREAM_END);
  packed.resize(z.total_out);
  deflateEnd(&z);
  std::string gzh = header;
  gzh.replace(gzh.find("encoding: raw"), 13, "encoding: gzip");
  write_bytes(path("g.nrrd"), gzh + "\n" + packed);
  r = read_volume(path("g.nrrd"));
  EXPECT_EQ(r.data, v.data);
}

TEST(VolumeNrrd, MalformedRejected) {
  const std::string base = "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n";
  auto check = [&](const std::string& name, const std::string& text, const std::string& part) {
    write_bytes(path(name), text);
    expect_error([&] { read_nrrd(path(name)); }, path(name), part);
  };
  check("m1.nrrd", "NRRX0004\n", "not a NRRD file");
  check("m2.nrrd", "NRRD0004\ntype: uchar\ndimension: 3\nencoding: raw\n\n12345678", "'sizes'");
  check("m3.nrrd", "NRRD0004\ntype: complex\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n\n12345678",
        "unsupported voxel type");
  check("m4.nrrd", base + "\n1234567", "truncated");
  check("m5.nrrd", "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 x 2\nencoding: raw\n\n12345678", ":4:1");
  check("m6.nrrd", "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: bzip2\n\n12345678", "encoding");
  check("m7.nrrd",
        "NRRD0004\ntype: uchar\ndimension: 4\nsizes: 3 2 2 2\nkinds: RGB-color domain domain domain\n"
        "encoding: raw\n\n" + std::string(24, 'x'),
        "components");
  check("m8.nrrd", "NRRD0004\ntype: short\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n\n" + std::string(16, 'x'),
        "endian");
  check("m9.nrrd", base + "space: left-up-forward\n\n12345678", "space");
  check("m10.nrrd", base + "garbage line\n\n12345678", "expected 'key: value'");
  check("m11.nhdr", base, "data file");
}

TEST(VolumeMetaImage, LocalDetachedAndLps) {
  Volume v = small_volume(4, 3, 2, 7);
  std::string raw;
  for (float x : v.data) {
    const float f = x;
    raw.append(reinterpret_cast<const char*>(&f), 4);
  }
  const std::string common =
      "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\n"
      "TransformMatrix = 0 1 0 -1 0 0 0 0 1\nOffset = 1 2 3\nElementSpacing = 0.5 0.5 2\n"
      "DimSize = 4 3 2\nElementType = MET_FLOAT\n";
  write_bytes(path("a.mha"), common + "ElementDataFile = LOCAL\n" + raw);
  Volume r = read_volume(path("a.mha"));
  EXPECT_EQ(r.data, v.data);
  // Axis i along LPS (0,1,0), j along LPS (−1,0,0); RAS negates x and y.
  expect_affine(r, {{{0, 0.5, 0, -1}, {-0.5, 0, 0, -2}, {0, 0, 2, 3}}}, 1e-12);
  write_bytes(path("a.vox"), raw);
  write_bytes(path("a.mhd"), common + "ElementDataFile = a.vox\n");
  r = read_volume(path("a.mhd"));
  EXPECT_EQ(r.data, v.data);
}

TEST(VolumeMetaImage, MalformedRejected) {
  auto check = [&](const std::string& name, const std::string& text, const std::string& part) {
    write_bytes(path(name), text);
    expect_error([&] { read_metaimage(path(name)); }, path(name), part);
  };
  check("m1.mha", "NDims = 3\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n12345678", "DimSize");
  check("m2.mha", "NDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n1234567",
        "truncated");
  check("m3.mha",
        "NDims = 3\nDimSize = 2 2 2\nElementNumberOfChannels = 3\nElementType = MET_UCHAR\nElementDataFile = "
        "LOCAL\n" + std::string(24, 'x'),
        "components");
  check("m4.mha", "NDims = 3\nDimSize = 2 2 2\nElementType = MET_LONG_LONG\nElementDataFile = LOCAL\n12345678",
        "ElementType");
  check("m5.mha", "NDims = 2\nDimSize = 2 2\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n1234", "NDims");
  check("m6.mha", "NDims = 3\nDimSize = 2 0 2\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n", ":2:1");
  write_bytes(path("m7.mhd"), "NDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\nElementDataFile = nothere.raw\n");
  expect_error([&] { read_metaimage(path("m7.mhd")); }, path("nothere.raw"), "cannot open");
}

TEST(VolumeRaw, ReadsAndRejects) {
  std::string raw;
  for (int i = 0; i < 24; ++i) {
    const uint16_t x = static_cast<uint16_t>(1000 + i);
    raw.push_back(static_cast<char>(x >> 8));  // big-endian
    raw.push_back(static_cast<char>(x & 255));
  }
  write_bytes(path("v.raw"), "HDR!" + raw);
  RawLayout l;
  l.nx = 2, l.ny = 3, l.nz = 4;
  l.big_endian = true;
  l.offset = 4;
  l.spacing = {0.5, 1, 2};
  const Volume r = read_raw(path("v.raw"), l);
  EXPECT_FLOAT_EQ(r.at(1, 2, 3), 1023);
  EXPECT_NEAR(r.spacing(2), 2, 1e-12);
  l.nz = 5;
  expect_error([&] { read_raw(path("v.raw"), l); }, path("v.raw"), "truncated");
  l.nz = 4;
  l.type = "uint12";
  expect_error([&] { read_raw(path("v.raw"), l); }, path("v.raw"), "voxel type");
}

TEST(VolumePhantom, ValuesAtKnownPoints) {
  const Volume p = shepp_logan(128);
  const auto ell = shepp_logan_ellipsoids();
  ASSERT_EQ(ell.size(), 10u);
  // World point → nearest voxel value.
  auto value_at = [&](const Vec3& w) {
    const double h = 200.0 / 128;
    const int i = static_cast<int>(std::floor((w.x + 100) / h)), j = static_cast<int>(std::floor((w.y + 100) / h)),
              k = static_cast<int>(std::floor((w.z + 100) / h));
    return p.at(i, j, k);
  };
  EXPECT_FLOAT_EQ(value_at({-95, -95, -95}), -1000);  // air
  EXPECT_FLOAT_EQ(value_at({0, 0, 0}), 40);           // brain
  EXPECT_FLOAT_EQ(value_at({0, 10, 25}), 80);         // a lesion (ellipsoid 6)
  EXPECT_FLOAT_EQ(value_at({0, 89, 0}), 1000);        // skull, front
  EXPECT_FLOAT_EQ(value_at(ell[2].center), 0);        // a ventricle
}

TEST(VolumeTransferFunction, PresetsAndFileErrors) {
  for (const std::string& name : transfer_presets()) EXPECT_GE(load_transfer_function(name).points.size(), 2u);
  const TransferFunction tf = parse_transfer_function(R"({"points": [[0, 1, 0, 0, 0], [100, 0, 1, 0, 0.5]]})", "t.json");
  EXPECT_EQ(tf.points.size(), 2u);
  auto bad = [](const std::string& text, const std::string& part) {
    try {
      parse_transfer_function(text, "t.json");
      ADD_FAILURE() << text;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
  };
  bad("{\"points\": [[0, 1, 0, 0]]}", "/points/0");
  bad("{\"points\": [[0, 1, 0, 0, 2]]}", "/points/0/4");
  bad("{\"points\": [[5, 1, 0, 0, 0], [5, 1, 1, 1, 1]]}", "/points/1/0");
  bad("{\"points\": [[0, \"red\", 0, 0, 0]]}", "/points/0/1");
  bad("{\"pts\": []}", "points");
  bad("{\n  \"points\": [[0, 1,, 0, 0]]}", "t.json:2:");
  const std::string file = path("missing_tf.json");
  bad("", "t.json");
  try {
    load_transfer_function(file);
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("not a preset"), std::string::npos);
  }
}

}  // namespace
