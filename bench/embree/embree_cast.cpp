// raycast_embree_cast (issue 6): the peer comparison with Embree 3. Loads a
// scene with raycast, builds an Embree scene of the same geometry, casts
// exactly raycast's primary rays (camera_rays) with rtcIntersect1 (and with
// --packets rtcIntersect16 over 4x4 pixel tiles), and checks that every ray
// agrees with raycast's first hit: hit or miss, and the distance within
// 1e-4 relative.
//
//   raycast_embree_cast SCENE [--size WxH] [--threads N] [--repeat N] [--packets]
//
// Prints one JSON line. Exits 2 when fewer than 99.9 % of the rays agree, 3
// when the scene holds geometry Embree cannot represent (CSG differences and
// intersections, tori, half-spaces, quadrics).
#include <embree3/rtcore.h>
#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/blocked_range2d.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "csg/csg_tree.hpp"
#include "raycast/render.hpp"
#include "raycast/scene.hpp"
#include "scene/scene_impl.hpp"

namespace {

using raycast::CsgKind;
using raycast::Mat4;
using raycast::Primitive;
using raycast::PrimitiveType;
using raycast::Vec3;

constexpr float kInfF = std::numeric_limits<float>::infinity();

struct Options {
  std::string scene;
  int width = 1024, height = 1024;
  int threads = 0, repeat = 5;
  bool packets = false;
};

[[noreturn]] void usage(const std::string& why) {
  std::fprintf(stderr,
               "raycast_embree_cast: %s\n"
               "usage: raycast_embree_cast SCENE [--size WxH] [--threads N] [--repeat N] [--packets]\n",
               why.c_str());
  std::exit(64);
}

int positive(const std::string& flag, const char* text) {
  char* end = nullptr;
  const long v = std::strtol(text, &end, 10);
  if (end == text || *end != '\0' || v < 1 || v > 100000) usage(flag + ": expected a positive count");
  return static_cast<int>(v);
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> const char* {
      if (i + 1 >= argc) usage(a + ": missing value");
      return argv[++i];
    };
    if (a == "--size") {
      const std::string s = value();
      int w = 0, h = 0;
      char x = 0, extra = 0;
      if (std::sscanf(s.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || x != 'x' || w < 1 || h < 1)
        usage("--size: expected WIDTHxHEIGHT");
      o.width = w;
      o.height = h;
    } else if (a == "--threads") {
      o.threads = positive(a, value());
    } else if (a == "--repeat") {
      o.repeat = positive(a, value());
    } else if (a == "--packets") {
      o.packets = true;
    } else if (!a.empty() && a[0] == '-') {
      usage("unknown option " + a);
    } else if (o.scene.empty()) {
      o.scene = a;
    } else {
      usage("more than one scene");
    }
  }
  if (o.scene.empty()) usage("no scene given");
  if (o.threads == 0) o.threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  return o;
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

struct Unsupported : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The uniform scale of a similarity's linear part; throws when the
// transform shears or scales unevenly (a sphere would become an ellipsoid,
// which Embree's spheres cannot express).
double similarity_scale(const Mat4& m) {
  const Vec3 c[3] = {{m.m[0][0], m.m[1][0], m.m[2][0]},
                     {m.m[0][1], m.m[1][1], m.m[2][1]},
                     {m.m[0][2], m.m[1][2], m.m[2][2]}};
  const double s2 = dot(c[0], c[0]);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const double want = i == j ? s2 : 0;
      if (std::fabs(dot(c[i], c[j]) - want) > 1e-9 * s2)
        throw Unsupported("a sphere or cone under a transform that is not a similarity");
    }
  return std::sqrt(s2);
}

// World-space geometry in Embree's single-precision layouts.
struct Geometry {
  std::vector<float> tri_vertices;    // x y z per vertex
  std::vector<uint32_t> tri_indices;  // 3 per triangle
  std::vector<float> spheres;         // x y z r per sphere
  std::vector<float> cone_vertices;   // x y z r, two per cone
  size_t triangles() const { return tri_indices.size() / 3; }
};

void add_triangle_vertex(Geometry& g, const Vec3& p) {
  g.tri_vertices.insert(g.tri_vertices.end(),
                        {static_cast<float>(p.x), static_cast<float>(p.y), static_cast<float>(p.z)});
}

Geometry collect(const raycast::Scene& scene) {
  const raycast::CsgTree& tree = scene.impl().tree;
  // A union's first hit is the closest hit of its members' surfaces, which
  // is all Embree answers; any other CSG operation is beyond it.
  for (const raycast::CsgNode& n : tree.nodes)
    if (n.kind == CsgKind::kIntersection || n.kind == CsgKind::kDifference)
      throw Unsupported("CSG intersection or difference");
  Geometry g;
  for (const Primitive& prim : tree.primitives) {
    const Mat4& m = prim.xf.world_from_local;
    switch (prim.type) {
      case PrimitiveType::kMesh: {
        const raycast::Mesh& mesh = tree.meshes[prim.mesh];
        const auto base = static_cast<uint32_t>(g.tri_vertices.size() / 3);
        for (const Vec3& v : mesh.vertices()) add_triangle_vertex(g, m.point(v));
        for (const auto& t : mesh.triangles())
          g.tri_indices.insert(g.tri_indices.end(), {base + t[0], base + t[1], base + t[2]});
        break;
      }
      case PrimitiveType::kBlock: {
        // Twelve triangles over the local box's corners (corner bit i = axis i at hi).
        const auto base = static_cast<uint32_t>(g.tri_vertices.size() / 3);
        const Vec3 lo = prim.local_box.lo, hi = prim.local_box.hi;
        for (int c = 0; c < 8; ++c)
          add_triangle_vertex(g, m.point({c & 1 ? hi.x : lo.x, c & 2 ? hi.y : lo.y, c & 4 ? hi.z : lo.z}));
        static constexpr uint32_t kFaces[6][4] = {{0, 2, 6, 4}, {1, 5, 7, 3}, {0, 4, 5, 1},
                                                  {2, 3, 7, 6}, {0, 1, 3, 2}, {4, 6, 7, 5}};
        for (const auto& f : kFaces)
          g.tri_indices.insert(g.tri_indices.end(), {base + f[0], base + f[1], base + f[2], base + f[0],
                                                     base + f[2], base + f[3]});
        break;
      }
      case PrimitiveType::kSphere: {
        const Vec3 c = m.point({0, 0, 0});
        const double r = prim.params.sphere.radius * similarity_scale(m);
        g.spheres.insert(g.spheres.end(), {static_cast<float>(c.x), static_cast<float>(c.y),
                                           static_cast<float>(c.z), static_cast<float>(r)});
        break;
      }
      case PrimitiveType::kCylinder: {
        const double s = similarity_scale(m);
        const Vec3 a = m.point({0, 0, 0}), b = m.point({0, 0, prim.params.cylinder.height});
        g.cone_vertices.insert(g.cone_vertices.end(),
                               {static_cast<float>(a.x), static_cast<float>(a.y), static_cast<float>(a.z),
                                static_cast<float>(prim.params.cylinder.r_bottom * s),
                                static_cast<float>(b.x), static_cast<float>(b.y), static_cast<float>(b.z),
                                static_cast<float>(prim.params.cylinder.r_top * s)});
        break;
      }
      default:
        throw Unsupported(fmt::format("primitive type {}", raycast::primitive_type_name(prim.type)));
    }
  }
  return g;
}

void on_embree_error(void*, RTCError code, const char* message) {
  std::fprintf(stderr, "raycast_embree_cast: Embree error %d: %s\n", static_cast<int>(code), message);
  std::exit(1);
}

template <class T>
void fill_buffer(RTCGeometry geom, RTCBufferType type, RTCFormat format, size_t per_item,
                 const std::vector<T>& data) {
  const size_t items = data.size() / per_item;
  auto* dst = static_cast<T*>(rtcSetNewGeometryBuffer(geom, type, 0, format, per_item * sizeof(T), items));
  std::copy(data.begin(), data.end(), dst);
}

void attach(RTCScene scene, RTCGeometry geom) {
  rtcCommitGeometry(geom);
  rtcAttachGeometry(scene, geom);
  rtcReleaseGeometry(geom);
}

// A committed Embree scene of the geometry; `build_s` gets the time of
// rtcCommitScene alone (the BVH build), the buffers being filled before.
RTCScene build_scene(RTCDevice device, const Geometry& g, double& build_s) {
  RTCScene scene = rtcNewScene(device);
  rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_MEDIUM);
  if (g.triangles() > 0) {
    RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    fill_buffer(geom, RTC_BUFFER_TYPE_VERTEX, RTC_FORMAT_FLOAT3, 3, g.tri_vertices);
    fill_buffer(geom, RTC_BUFFER_TYPE_INDEX, RTC_FORMAT_UINT3, 3, g.tri_indices);
    attach(scene, geom);
  }
  if (!g.spheres.empty()) {
    RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_SPHERE_POINT);
    fill_buffer(geom, RTC_BUFFER_TYPE_VERTEX, RTC_FORMAT_FLOAT4, 4, g.spheres);
    attach(scene, geom);
  }
  if (!g.cone_vertices.empty()) {
    // Capped cone segments, each on its own two vertices, with flags saying
    // it has no neighbours: raycast's cylinder() is a closed frustum.
    const size_t cones = g.cone_vertices.size() / 8;
    RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_CONE_LINEAR_CURVE);
    fill_buffer(geom, RTC_BUFFER_TYPE_VERTEX, RTC_FORMAT_FLOAT4, 4, g.cone_vertices);
    std::vector<uint32_t> first(cones);
    for (size_t i = 0; i < cones; ++i) first[i] = static_cast<uint32_t>(2 * i);
    fill_buffer(geom, RTC_BUFFER_TYPE_INDEX, RTC_FORMAT_UINT, 1, first);
    fill_buffer(geom, RTC_BUFFER_TYPE_FLAGS, RTC_FORMAT_UCHAR, 1, std::vector<uint8_t>(cones, 0));
    attach(scene, geom);
  }
  const auto start = std::chrono::steady_clock::now();
  rtcCommitScene(scene);
  build_s = seconds_since(start);
  return scene;
}

struct RayF {
  float ox, oy, oz, dx, dy, dz, tnear, tfar;
};

void cast_single(RTCScene scene, const std::vector<RayF>& rays, std::vector<float>& t) {
  tbb::parallel_for(tbb::blocked_range<size_t>(0, rays.size(), 256),
                    [&](const tbb::blocked_range<size_t>& r) {
                      RTCIntersectContext ctx;
                      rtcInitIntersectContext(&ctx);
                      for (size_t i = r.begin(); i != r.end(); ++i) {
                        const RayF& q = rays[i];
                        RTCRayHit rh;
                        rh.ray.org_x = q.ox;
                        rh.ray.org_y = q.oy;
                        rh.ray.org_z = q.oz;
                        rh.ray.dir_x = q.dx;
                        rh.ray.dir_y = q.dy;
                        rh.ray.dir_z = q.dz;
                        rh.ray.tnear = q.tnear;
                        rh.ray.tfar = q.tfar;
                        rh.ray.time = 0;
                        rh.ray.mask = 0xffffffffu;  // Debian's Embree tests ray masks
                        rh.ray.id = 0;
                        rh.ray.flags = 0;
                        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
                        rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
                        rtcIntersect1(scene, &ctx, &rh);
                        t[i] = rh.hit.geomID == RTC_INVALID_GEOMETRY_ID ? kInfF : rh.ray.tfar;
                      }
                    });
}

// Packets of 16 rays, one per pixel of a 4x4 tile (pixels beyond the image
// edge are masked off).
void cast_packets(RTCScene scene, const std::vector<RayF>& rays, int width, int height,
                  std::vector<float>& t) {
  const int tiles_x = (width + 3) / 4, tiles_y = (height + 3) / 4;
  tbb::parallel_for(
      tbb::blocked_range2d<int>(0, tiles_y, 0, tiles_x), [&](const tbb::blocked_range2d<int>& r) {
        RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
        alignas(64) RTCRayHit16 rh;
        alignas(64) int valid[16];
        size_t index[16];
        for (int ty = r.rows().begin(); ty != r.rows().end(); ++ty)
          for (int tx = r.cols().begin(); tx != r.cols().end(); ++tx) {
            for (int k = 0; k < 16; ++k) {
              const int x = tx * 4 + k % 4, y = ty * 4 + k / 4;
              valid[k] = x < width && y < height ? -1 : 0;
              index[k] = valid[k] ? static_cast<size_t>(y) * width + x : 0;
              const RayF& q = rays[index[k]];
              rh.ray.org_x[k] = q.ox;
              rh.ray.org_y[k] = q.oy;
              rh.ray.org_z[k] = q.oz;
              rh.ray.dir_x[k] = q.dx;
              rh.ray.dir_y[k] = q.dy;
              rh.ray.dir_z[k] = q.dz;
              rh.ray.tnear[k] = q.tnear;
              rh.ray.tfar[k] = q.tfar;
              rh.ray.time[k] = 0;
              rh.ray.mask[k] = 0xffffffffu;
              rh.ray.id[k] = 0;
              rh.ray.flags[k] = 0;
              rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
              rh.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
            }
            rtcIntersect16(valid, scene, &ctx, &rh);
            for (int k = 0; k < 16; ++k)
              if (valid[k])
                t[index[k]] = rh.hit.geomID[k] == RTC_INVALID_GEOMETRY_ID ? kInfF : rh.ray.tfar[k];
          }
      });
}

struct Agreement {
  size_t agree = 0, hit_miss = 0, distance = 0, hits = 0;
  double fraction = 0;
};

Agreement compare(const std::vector<raycast::Hit>& ref, const std::vector<float>& t) {
  Agreement a;
  for (size_t i = 0; i < ref.size(); ++i) {
    const bool hit = std::isfinite(t[i]);
    a.hits += hit;
    if (hit != ref[i].hit) {
      ++a.hit_miss;  // a grazing ray one of the two counts as a hit
    } else if (hit && std::fabs(t[i] - ref[i].surface.t) > 1e-4 * std::fabs(ref[i].surface.t)) {
      ++a.distance;
    } else {
      ++a.agree;
    }
  }
  a.fraction = ref.empty() ? 1 : static_cast<double>(a.agree) / static_cast<double>(ref.size());
  return a;
}

nlohmann::json agreement_json(const Agreement& a) {
  return {{"fraction", a.fraction}, {"hit_miss", a.hit_miss}, {"distance", a.distance}};
}

// A field of /proc/self/status in MiB ("VmRSS", "VmHWM"); -1 without one.
double status_mb(const std::string& key) {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind(key + ":", 0) == 0) return std::stod(line.substr(key.size() + 1)) / 1024.0;
  return -1;
}

// Sets VmHWM back to the current resident set (Linux 4.0 and later), so
// that the next VmHWM is the peak of what follows. False where refused.
bool reset_peak_rss() {
  std::ofstream clear("/proc/self/clear_refs");
  clear << "5";
  return static_cast<bool>(clear.flush());
}

}  // namespace

int main(int argc, char** argv) {
  const Options opt = parse(argc, argv);
  // Memory (issue 24): what an Embree program of its own would hold at its
  // peak with the scene: this process's resident set before anything is
  // loaded (the program and its libraries), the scene file's text (a loader
  // reads it once), Embree's input arrays, and the resident memory Embree's
  // device and BVH build add at their peak. (This program loads the scene
  // with raycast, to cast raycast's own rays and compare the hits; that
  // memory is not Embree's and is left out.)
  const double start_mb = status_mb("VmRSS");
  try {
    const auto load_start = std::chrono::steady_clock::now();
    const raycast::Scene scene = raycast::Scene::load_file(opt.scene);
    const double load_s = seconds_since(load_start);
    const Geometry geometry = collect(scene);
    const double geometry_mb =
        static_cast<double>(sizeof(float) * (geometry.tri_vertices.size() + geometry.spheres.size() +
                                             geometry.cone_vertices.size()) +
                            sizeof(uint32_t) * geometry.tri_indices.size()) /
        (1024.0 * 1024.0);
    double scene_file_mb = 0;
    if (std::ifstream file{opt.scene, std::ios::binary | std::ios::ate})
      scene_file_mb = static_cast<double>(file.tellg()) / (1024.0 * 1024.0);
    const raycast::Camera camera =
        scene.camera().present
            ? scene.camera()
            : raycast::automatic_camera(scene, static_cast<double>(opt.width) / opt.height, false);
    const std::vector<raycast::Ray> rays = raycast::camera_rays(camera, opt.width, opt.height);
    std::vector<RayF> rays_f(rays.size());
    for (size_t i = 0; i < rays.size(); ++i) {
      const raycast::Ray& r = rays[i];
      rays_f[i] = {
          static_cast<float>(r.origin.x), static_cast<float>(r.origin.y),
          static_cast<float>(r.origin.z), static_cast<float>(r.dir.x),
          static_cast<float>(r.dir.y),    static_cast<float>(r.dir.z),
          static_cast<float>(r.t_min),    std::isfinite(r.t_max) ? static_cast<float>(r.t_max) : kInfF};
    }

    tbb::task_arena arena(opt.threads);
    // This program's result buffers first, so that the peak below is Embree's alone.
    std::vector<float> t_single(rays.size()), t_packet(rays.size());
    std::vector<raycast::Hit> ref(rays.size());
    const bool peak_reset = reset_peak_rss();
    const double before_device_mb = status_mb("VmRSS");
    RTCDevice device = rtcNewDevice(nullptr);
    if (!device) throw std::runtime_error("rtcNewDevice failed");
    rtcSetDeviceErrorFunction(device, on_embree_error, nullptr);

    // Builds and casts inside the arena so that Embree's TBB work uses
    // exactly opt.threads threads, like raycast bench --threads.
    RTCScene escene = nullptr;
    double build_peak_mb = -1;
    std::vector<double> build_s, single_s, packet_s;
    arena.execute([&] {
      for (int i = 0; i < opt.repeat; ++i) {
        if (escene) rtcReleaseScene(escene);
        double s = 0;
        escene = build_scene(device, geometry, s);
        build_s.push_back(s);
      }
      if (peak_reset) build_peak_mb = status_mb("VmHWM") - before_device_mb;
      for (int i = 0; i < opt.repeat; ++i) {
        const auto start = std::chrono::steady_clock::now();
        cast_single(escene, rays_f, t_single);
        single_s.push_back(seconds_since(start));
      }
      if (opt.packets)
        for (int i = 0; i < opt.repeat; ++i) {
          const auto start = std::chrono::steady_clock::now();
          cast_packets(escene, rays_f, opt.width, opt.height, t_packet);
          packet_s.push_back(seconds_since(start));
        }
      scene.first_hits(rays, ref);
    });
    rtcReleaseScene(escene);
    rtcReleaseDevice(device);

    const Agreement single = compare(ref, t_single);
    const double n = static_cast<double>(rays.size());
    nlohmann::json out = {
        {"scene", opt.scene},
        {"size", {opt.width, opt.height}},
        {"threads", opt.threads},
        {"repeat", opt.repeat},
        {"load_ms", load_s * 1e3},
        {"geometry",
         {{"triangles", geometry.triangles()},
          {"spheres", geometry.spheres.size() / 4},
          {"cones", geometry.cone_vertices.size() / 8}}},
        {"build_ms", median(build_s) * 1e3},
        {"memory",
         {{"program_mb", start_mb},
          {"scene_file_mb", scene_file_mb},
          {"geometry_mb", geometry_mb},
          {"device_and_build_peak_mb", build_peak_mb},
          // The sum: Embree's peak resident memory with the scene, its loader included.
          {"embree_peak_rss_mb", build_peak_mb < 0 ? -1 : start_mb + scene_file_mb + geometry_mb + build_peak_mb}}},
        {"primary_seconds", median(single_s)},
        {"primary_mrays_per_s", n / median(single_s) / 1e6},
        {"hit_fraction", static_cast<double>(single.hits) / n},
        {"raycast_hit_fraction", static_cast<double>(std::count_if(
                                     ref.begin(), ref.end(), [](const raycast::Hit& h) { return h.hit; })) /
                                     n},
        {"agreement", agreement_json(single)}};
    bool ok = single.fraction >= 0.999;
    if (opt.packets) {
      const Agreement packet = compare(ref, t_packet);
      out["packets"] = {{"primary_seconds", median(packet_s)},
                        {"primary_mrays_per_s", n / median(packet_s) / 1e6},
                        {"agreement", agreement_json(packet)}};
      ok = ok && packet.fraction >= 0.999;
    }
    out["agrees"] = ok;
    std::printf("%s\n", out.dump().c_str());
    if (!ok) {
      std::fprintf(stderr, "raycast_embree_cast: %s: only %.4f %% of the rays agree with raycast\n",
                   opt.scene.c_str(), 100 * single.fraction);
      return 2;
    }
    return 0;
  } catch (const Unsupported& e) {
    std::printf("%s\n", nlohmann::json{{"scene", opt.scene}, {"unsupported", e.what()}}.dump().c_str());
    std::fprintf(stderr, "raycast_embree_cast: %s: unsupported by this comparison: %s\n", opt.scene.c_str(),
                 e.what());
    return 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "raycast_embree_cast: %s\n", e.what());
    return 1;
  }
}
