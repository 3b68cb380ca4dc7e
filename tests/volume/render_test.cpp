// The volume casters against ground truth: projections against the voxel
// columns computed directly, compositing against Beer–Lambert's closed
// form, the isosurface of a sampled sphere against the sphere, a volume
// against its resampled twin, threads and skipping against the plain
// picture, and the measured volume of a phantom ellipsoid against its
// closed form.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <random>
#include <raycast/volume.hpp>

namespace {

using namespace raycast;
using namespace raycast::volume;

Volume random_volume(int nx, int ny, int nz, uint32_t seed) {
  Volume v;
  v.nx = nx, v.ny = ny, v.nz = nz;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> d(-500, 1500);
  for (size_t i = 0; i < v.voxel_count(); ++i) v.data.push_back(d(rng));
  v.affine = {{{0.7, 0, 0, -3}, {0, 1.3, 0, 2}, {0, 0, 2.1, 5}}};
  return v;
}

TEST(VolumeRender, ProjectionsEqualVoxelColumns) {
  const Volume v = random_volume(7, 5, 6, 11);
  const int n[3] = {v.nx, v.ny, v.nz};
  for (int axis = 0; axis < 3; ++axis) {
    const int b = (axis + 1) % 3, c = (axis + 2) % 3;
    for (Mode mode : {Mode::kMip, Mode::kMinip, Mode::kAverage}) {
      for (bool skip : {true, false}) {
        RenderOptions o;
        o.mode = mode;
        o.view_axis = axis;
        o.skip_empty = skip;
        o.threads = 2;
        const RenderResult r = render(v, o);
        ASSERT_EQ(r.width, n[b]);
        ASSERT_EQ(r.height, n[c]);
        for (int y = 0; y < r.height; ++y)
          for (int x = 0; x < r.width; ++x) {
            double mx = -1e30, mn = 1e30, sum = 0;
            for (int m = 0; m < n[axis]; ++m) {
              int ijk[3];
              ijk[axis] = m;
              ijk[b] = x;
              ijk[c] = y;
              const double val = v.at(ijk[0], ijk[1], ijk[2]);
              mx = std::max(mx, val);
              mn = std::min(mn, val);
              sum += val;
            }
            const float got = r.values[static_cast<size_t>(y * r.width + x)];
            if (mode == Mode::kMip) {
EXPECT_EQ(got, static_cast<float>(mx)) << axis << " " << x << "," << y;
}
            if (mode == Mode::kMinip) {
EXPECT_EQ(got, static_cast<float>(mn)) << axis << " " << x << "," << y;
}
            if (mode == Mode::kAverage) {
EXPECT_EQ(got, static_cast<float>(sum / n[axis])) << axis << " " << x << "," << y;
}
          }
      }
    }
  }
}

// A slab of constant value 100, 20 voxels of 0.5 mm (10 mm) thick along k,
// in zeros; the transfer function gives it opacity 0.1 per mm and colour
// (0.8, 0.6, 0.4), nothing below 49.
Volume slab() {
  Volume v;
  v.nx = v.ny = 9;
  v.nz = 40;
  v.data.assign(v.voxel_count(), 0.0f);
  for (int k = 10; k < 30; ++k)
    for (int j = 0; j < 9; ++j)
      for (int i = 0; i < 9; ++i) v.data[(static_cast<size_t>(k) * 9 + j) * 9 + i] = 100;
  v.affine = {{{1, 0, 0, -4}, {0, 1, 0, -4}, {0, 0, 0.5, -10}}};
  return v;
}

TransferFunction slab_tf() {
  TransferFunction tf;
  tf.points = {{0, 1, 1, 1, 0}, {49, 1, 1, 1, 0}, {51, 0.8, 0.6, 0.4, 0.1}, {200, 0.8, 0.6, 0.4, 0.1}};
  return tf;
}

TEST(VolumeRender, CompositeSlabIsBeerLambert) {
  const Volume v = slab();
  RenderOptions o;
  o.mode = Mode::kComposite;
  o.tf = slab_tf();
  o.view_axis = 2;
  o.termination_opacity = 0.999;
  const RenderResult r = render(v, o);
  const double a = 1 - std::pow(0.9, 10.0);  // transmittance (1 − α₁)^L
  for (size_t p = 0; p < r.values.size(); ++p) {
    EXPECT_NEAR(r.values[p], a, 1e-5);
    EXPECT_NEAR(r.rgb[3 * p], 0.8 * a, 1e-5);
    EXPECT_NEAR(r.rgb[3 * p + 2], 0.4 * a, 1e-5);
  }
  // A perspective camera, oblique rays, two steps: the path length inside
  // the slab is 10 mm / cos θ, whatever the step (to the step's resolution).
  for (double step : {0.2, 0.05}) {
    RenderOptions c = o;
    c.view_axis = -1;
    c.step = step;
    c.width = c.height = 9;
    c.camera.eye = {0, 0, 40};
    c.camera.center = {0, 0, 0};
    c.camera.up = {0, 1, 0};
    c.camera.fov = 8;
    const RenderResult rc = render(v, c);
    const double f = 0.5 * c.height / std::tan(c.camera.fov * std::numbers::pi / 360);
    for (int y = 0; y < c.height; ++y)
      for (int x = 0; x < c.width; ++x) {
        const double px = x + 0.5 - 4.5, py = 4.5 - (y + 0.5);
        const double cos_t = f / std::sqrt(f * f + px * px + py * py);
        const double expect = 1 - std::pow(0.9, 10.0 / cos_t);
        EXPECT_NEAR(rc.values[static_cast<size_t>(y * c.width + x)], expect, 0.1 * step * 1.2)
            << "step " << step << " pixel " << x << "," << y;
      }
  }
}

TEST(VolumeRender, IsosurfaceOfSampledSphere) {
  // f = 20 − |p| sampled at 1 mm; the region above 8 is the ball of radius 12.
  Volume v;
  v.nx = v.ny = v.nz = 41;
  for (int k = 0; k < 41; ++k)
    for (int j = 0; j < 41; ++j)
      for (int i = 0; i < 41; ++i)
        v.data.push_back(static_cast<float>(20 - std::sqrt((i - 20.0) * (i - 20.0) + (j - 20.0) * (j - 20.0) +
                                                            (k - 20.0) * (k - 20.0))));
  v.affine = {{{1, 0, 0, -20}, {0, 1, 0, -20}, {0, 0, 1, -20}}};
  RenderOptions o;
  o.mode = Mode::kIso;
  o.iso = 8;
  o.width = o.height = 48;
  o.camera.eye = {0, 0, 100};
  o.camera.center = {0, 0, 0};
  o.camera.up = {0, 1, 0};
  o.camera.orthographic = true;
  o.camera.height = 30;
  const RenderResult r = render(v, o);
  int hits = 0;
  double worst = 0;
  for (int y = 0; y < o.height; ++y)
    for (int x = 0; x < o.width; ++x) {
      const double px = (x + 0.5 - 24) * 30 / 48, py = (24 - (y + 0.5)) * 30 / 48;
      const double rr = px * px + py * py;
      const float d = r.depth[static_cast<size_t>(y * o.width + x)];
      if (rr > 12.5 * 12.5) {
        EXPECT_TRUE(std::isinf(d)) << x << "," << y;
        continue;
      }
      if (rr > 11 * 11) continue;  // the silhouette: grazing rays
      ASSERT_TRUE(std::isfinite(d)) << x << "," << y;
      const double expect = 100 - std::sqrt(144 - rr);
      worst = std::max(worst, std::abs(d - expect));
      ++hits;
    }
  EXPECT_GT(hits, 600);
  // Trilinear interpolation of |p| at radius 12 with 1 mm voxels: under 0.05 mm.
  EXPECT_LT(worst, 0.05);
}

// A volume and its twin resampled with permuted and flipped axes (written
// through NIfTI with that affine) give the same picture.
TEST(VolumeRender, OrientationTwinSamePicture) {
  const Volume a = shepp_logan(40);
  Volume b;
  b.nx = a.nz, b.ny = a.nx, b.nz = a.ny;
  b.data.resize(a.voxel_count());
  // b(i', j', k') = a(nx − 1 − j', k', i').
  for (int k2 = 0; k2 < b.nz; ++k2)
    for (int j2 = 0; j2 < b.ny; ++j2)
      for (int i2 = 0; i2 < b.nx; ++i2)
        b.data[(static_cast<size_t>(k2) * b.ny + j2) * b.nx + i2] = a.at(a.nx - 1 - j2, k2, i2);
  for (int r = 0; r < 3; ++r) {
    b.affine[r][0] = a.affine[r][2];
    b.affine[r][1] = -a.affine[r][0];
    b.affine[r][2] = a.affine[r][1];
    b.affine[r][3] = a.affine[r][3] + (a.nx - 1) * a.affine[r][0];
  }
  const std::string file =
      (std::filesystem::temp_directory_path() / ("raycast_twin_" + std::to_string(getpid()) + ".nii")).string();
  write_nifti(file, b);
  const Volume b2 = read_volume(file);
  std::filesystem::remove(file);
  for (Mode mode : {Mode::kComposite, Mode::kIso, Mode::kMip}) {
    RenderOptions o;
    o.mode = mode;
    o.tf = load_transfer_function("ct-soft");
    o.iso = 60;
    o.width = o.height = 64;
    o.camera = frame_volume(a, 1, 120, 20, 30, false);
    const RenderResult ra = render(a, o), rb = render(b2, o);
    double worst = 0, mean = 0;
    for (size_t i = 0; i < ra.rgb.size(); ++i) {
      const double d = std::abs(ra.rgb[i] - rb.rgb[i]);
      worst = std::max(worst, d);
      mean += d;
    }
    mean /= static_cast<double>(ra.rgb.size());
    EXPECT_LT(worst, 0.02) << static_cast<int>(mode);
    EXPECT_LT(mean, 1e-4) << static_cast<int>(mode);
  }
}

TEST(VolumeRender, SamePictureForAnyThreadCountAndWithSkipping) {
  const Volume v = shepp_logan(48);
  for (Mode mode : {Mode::kComposite, Mode::kShaded, Mode::kIso, Mode::kMip}) {
    RenderOptions o;
    o.mode = mode;
    o.tf = load_transfer_function("ct-bone");
    o.iso = 500;
    o.width = 96;
    o.height = 80;
    o.camera = frame_volume(v, 96.0 / 80, 200, -15, 30, false);
    o.threads = 1;
    const RenderResult one = render(v, o);
    o.threads = 2;
    const RenderResult two = render(v, o);
    o.threads = 3;
    const RenderResult three = render(v, o);
    o.skip_empty = false;
    const RenderResult plain = render(v, o);
    EXPECT_EQ(one.rgb, two.rgb) << static_cast<int>(mode);
    EXPECT_EQ(one.rgb, three.rgb) << static_cast<int>(mode);
    EXPECT_EQ(one.rgb, plain.rgb) << static_cast<int>(mode);
    if (mode != Mode::kMip) {
EXPECT_LT(one.samples, plain.samples) << static_cast<int>(mode);
}
    // Something was drawn.
    double sum = 0;
    for (float x : one.rgb) sum += x;
    EXPECT_GT(sum, 10) << static_cast<int>(mode);
  }
}

TEST(VolumeRender, ClipKeepsOnlyTheInside) {
  const Volume v = slab();
  // Keep x < 0 only: a half-space as a big cube.
  const Scene clip = Scene::from_string("translate([-50, 0, 0]) cube([100, 100, 100], center = true);");
  RenderOptions o;
  o.mode = Mode::kComposite;
  o.tf = slab_tf();
  o.view_axis = 2;
  o.clip = &clip;
  const RenderResult r = render(v, o);
  const double a = 1 - std::pow(0.9, 10.0);
  for (int y = 0; y < r.height; ++y)
    for (int x = 0; x < r.width; ++x) {
      const double wx = x - 4.0;  // the voxel column's world x
      const float got = r.values[static_cast<size_t>(y * r.width + x)];
      if (wx < -0.01) {
EXPECT_NEAR(got, a, 1e-5);
}
      if (wx > 0.01) {
EXPECT_EQ(got, 0.0f);
}
    }
}

TEST(VolumeSlices, IndexAndWorldSlicesAgree) {
  const Volume v = random_volume(6, 5, 4, 3);
  const Slice s = index_slice(v, 2, 2);
  ASSERT_EQ(s.width, 6);
  ASSERT_EQ(s.height, 5);
  for (int y = 0; y < 5; ++y)
    for (int x = 0; x < 6; ++x) EXPECT_EQ(s.values[static_cast<size_t>(y * 6 + x)], v.at(x, y, 2));
  // The world plane through k = 2 (z = 5 + 2 · 2.1), pixels 0.7 mm in x: columns are voxels.
  const Slice w = world_slice(v, 2, 5 + 2 * 2.1, 0.7);
  ASSERT_EQ(w.width, 6);
  for (int x = 0; x < 6; ++x) EXPECT_NEAR(w.values[static_cast<size_t>(x)], v.at(x, 0, 2), 1e-3);
  EXPECT_THROW(index_slice(v, 2, 4), Error);
  EXPECT_THROW(world_slice(v, 2, 100), Error);
}

TEST(VolumeMeasure, PhantomEllipsoidToItsClosedForm) {
  // Ellipsoid 6 of the phantom (a lesion of 80 in brain of 40) overlaps no
  // other: inside a box around it, the region above 60 is that ellipsoid.
  const Volume p = shepp_logan(256);
  const Ellipsoid e = shepp_logan_ellipsoids()[5];
  const Scene clip = Scene::from_string(
      "translate([" + std::to_string(e.center.x) + ", " + std::to_string(e.center.y) + ", " +
      std::to_string(e.center.z) + "]) cube([14, 14, 14], center = true);");
  MeasureOptions o;
  o.iso = 60;
  o.clip = &clip;
  o.tolerance = 1e-4;
  const Measurement m = measure(p, o);
  const double exact = 4.0 / 3 * std::numbers::pi * e.semi_axes.x * e.semi_axes.y * e.semi_axes.z;
  EXPECT_TRUE(m.converged);
  EXPECT_LE(std::abs(m.volume.value - exact), m.volume.error) << m.volume.value << " vs " << exact;
  EXPECT_LT(m.volume.error, 0.1 * exact);  // and the estimate says something
  EXPECT_GT(m.sampling_error, 0);
}

}  // namespace
