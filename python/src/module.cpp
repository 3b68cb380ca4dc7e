// raycast's Python module (_raycast): scenes, batch ray and point queries on
// numpy arrays, pictures, mass properties and the 2-D queries. Every batch
// runs with the GIL released, on the library's own oneTBB pool.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "csg/csg_tree.hpp"        // the tree's kinds, for the winding-number rule
#include "geometry/mesh.hpp"       // the meshes' triangles
#include "geometry/primitive.hpp"  // primitive_uv, for the hits' texture coordinates
#include "raycast/error.hpp"
#include "raycast/geom2d.hpp"
#include "raycast/mass.hpp"
#include "raycast/render.hpp"
#include "raycast/scene.hpp"
#include "scene/scene_impl.hpp"

namespace py = pybind11;

namespace raycast::python {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

std::string shape_text(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

// body(i) for i in [0, n) on the library's pool (the GIL released by the caller).
template <class Body>
void parallel_rows(size_t n, const Body& body) {
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 4096), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i < r.end(); ++i) body(i);
  });
}

// Any array-like of real numbers as a C-contiguous float64 (rows, cols)
// array: other float and integer dtypes and strided arrays are converted;
// non-numeric dtypes, other shapes and non-finite values are refused with
// the argument's name, what was expected and the first bad row.
Array as_matrix(const py::handle& obj, const char* name, py::ssize_t cols, const char* layout) {
  py::array raw;
  try {
    raw = py::array::ensure(obj);
  } catch (const py::error_already_set&) {
    raw = py::array();
  }
  if (!raw) {
    PyErr_Clear();
    throw py::type_error(std::string(name) + ": expected a numpy array of numbers, shape (N, " +
                         std::to_string(cols) + ") " + layout);
  }
  const char kind = raw.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u')
    throw py::type_error(std::string(name) + ": expected an array of real numbers (float64), got dtype " +
                         std::string(py::str(raw.dtype())));
  if (raw.ndim() != 2 || raw.shape(1) != cols)
    throw py::value_error(std::string(name) + ": expected shape (N, " + std::to_string(cols) + ") " + layout +
                          ", got " + shape_text(raw));
  Array a = Array::ensure(raw);
  if (!a) throw py::error_already_set();
  const double* p = a.data();
  const auto n = static_cast<size_t>(a.shape(0)) * static_cast<size_t>(cols);
  // Any non-finite value, found in parallel; then the first one, in order.
  std::atomic<bool> bad{false};
  {
    py::gil_scoped_release release;
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 1 << 16), [&](const tbb::blocked_range<size_t>& r) {
      bool any = false;
      for (size_t i = r.begin(); i < r.end(); ++i) any |= !std::isfinite(p[i]);
      if (any) bad = true;
    });
  }
  if (!bad) return a;
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(p[i]))
      throw py::value_error(std::string(name) + ": row " + std::to_string(i / static_cast<size_t>(cols)) +
                            " holds " + (std::isnan(p[i]) ? "NaN" : "an infinite value") +
                            "; every coordinate must be a finite number");
  }
  return a;
}

// The rays of an (N, 6) array in a buffer of the calling thread, reused
// from call to call (no fresh pages to fault in for every batch), filled in
// parallel with the GIL released. Bad rows are reported by index.
const std::vector<Ray>& as_rays(const py::handle& obj) {
  const Array a = as_matrix(obj, "rays", 6, "(origin x, y, z, direction dx, dy, dz)");
  const double* p = a.data();
  // A reference taken here: inside the parallel loop the name of a
  // thread_local would mean each worker's own.
  thread_local std::vector<Ray> buffer;
  std::vector<Ray>& rays = buffer;
  rays.resize(static_cast<size_t>(a.shape(0)));
  std::atomic<size_t> zero{rays.size()};
  {
    py::gil_scoped_release release;
    parallel_rows(rays.size(), [&](size_t i) {
      const double* q = p + 6 * i;
      rays[i] = Ray{{q[0], q[1], q[2]}, {q[3], q[4], q[5]}};
      if (q[3] == 0 && q[4] == 0 && q[5] == 0) {
        size_t seen = zero.load();
        while (i < seen && !zero.compare_exchange_weak(seen, i)) {
        }
      }
    });
  }
  if (zero.load() < rays.size())
    throw py::value_error("rays: row " + std::to_string(zero.load()) + " has a zero direction");
  return rays;
}

template <class T>
py::array_t<T> vector_array(size_t n) {
  return py::array_t<T>(static_cast<py::ssize_t>(n));
}
py::array_t<double> matrix_array(size_t n, size_t cols) {
  return py::array_t<double>({static_cast<py::ssize_t>(n), static_cast<py::ssize_t>(cols)});
}

py::dict first_hit(const Scene& scene, const py::handle& rays_obj, bool want_uv) {
  const std::vector<Ray>& rays = as_rays(rays_obj);
  const size_t n = rays.size();
  thread_local std::vector<Hit> hit_buffer;  // reused from call to call, like the rays
  std::vector<Hit>& hits = hit_buffer;       // (a reference: see as_rays)
  hits.resize(n);
  auto t = vector_array<double>(n);
  auto point = matrix_array(n, 3), normal = matrix_array(n, 3), uv = matrix_array(n, 2);
  auto primitive = vector_array<int32_t>(n), face = vector_array<int32_t>(n),
       region = vector_array<int32_t>(n), material = vector_array<int32_t>(n);
  double* pt = t.mutable_data();
  double* pp = point.mutable_data();
  double* pn = normal.mutable_data();
  double* puv = uv.mutable_data();
  int32_t* pprim = primitive.mutable_data();
  int32_t* pface = face.mutable_data();
  int32_t* preg = region.mutable_data();
  int32_t* pmat = material.mutable_data();
  {
    py::gil_scoped_release release;
    scene.first_hits(rays, hits);
    const Scene::Impl& impl = scene.impl();
    parallel_rows(n, [&](size_t i) {
      const Hit& h = hits[i];
      const SurfacePoint& s = h.surface;
      if (!h.hit || s.primitive < 0) {
        pt[i] = kInf;
        for (int k = 0; k < 3; ++k) pp[3 * i + k] = pn[3 * i + k] = kNaN;
        puv[2 * i] = puv[2 * i + 1] = kNaN;
        pprim[i] = pface[i] = preg[i] = pmat[i] = -1;
        return;
      }
      pt[i] = s.t;
      pp[3 * i] = s.point.x, pp[3 * i + 1] = s.point.y, pp[3 * i + 2] = s.point.z;
      pn[3 * i] = s.normal.x, pn[3 * i + 1] = s.normal.y, pn[3 * i + 2] = s.normal.z;
      pprim[i] = s.primitive;
      pface[i] = s.face;
      const auto prim_index = static_cast<size_t>(s.primitive);
      preg[i] = impl.primitive_info[prim_index].region;
      pmat[i] = h.material;
      if (!want_uv) {
        puv[2 * i] = puv[2 * i + 1] = kNaN;
        return;
      }
      const Primitive& prim = impl.tree.primitives[prim_index];
      const Uv u = primitive_uv(prim, impl.tree.shapes(), static_cast<uint32_t>(s.face),
                                prim.xf.local_from_world.point(s.point));
      puv[2 * i] = u.u;
      puv[2 * i + 1] = u.v;
    });
  }
  py::dict out;
  out["t"] = t;
  out["point"] = point;
  out["normal"] = normal;
  out["primitive"] = primitive;
  out["face"] = face;
  out["region"] = region;
  out["material"] = material;
  out["uv"] = uv;
  return out;
}

py::dict segments(const Scene& scene, const py::handle& rays_obj) {
  const std::vector<Ray>& rays = as_rays(rays_obj);
  std::vector<Segment> segs;
  std::vector<size_t> offs;
  {
    py::gil_scoped_release release;
    scene.segments(rays, segs, offs);
  }
  const size_t m = segs.size();
  auto offsets = vector_array<int64_t>(offs.size());
  auto t_in = vector_array<double>(m), t_out = vector_array<double>(m);
  auto in_primitive = vector_array<int32_t>(m), in_face = vector_array<int32_t>(m),
       out_primitive = vector_array<int32_t>(m), out_face = vector_array<int32_t>(m),
       region = vector_array<int32_t>(m), material = vector_array<int32_t>(m);
  {
    int64_t* po = offsets.mutable_data();
    double* pti = t_in.mutable_data();
    double* pto = t_out.mutable_data();
    int32_t* pip = in_primitive.mutable_data();
    int32_t* pif = in_face.mutable_data();
    int32_t* pop = out_primitive.mutable_data();
    int32_t* pof = out_face.mutable_data();
    int32_t* preg = region.mutable_data();
    int32_t* pmat = material.mutable_data();
    py::gil_scoped_release release;
    for (size_t i = 0; i < offs.size(); ++i) po[i] = static_cast<int64_t>(offs[i]);
    const Scene::Impl& impl = scene.impl();
    parallel_rows(m, [&](size_t i) {
      const Segment& s = segs[i];
      pti[i] = s.in.t;
      pto[i] = s.out.t;
      pip[i] = s.in.primitive;
      pif[i] = s.in.primitive < 0 ? -1 : s.in.face;
      pop[i] = s.out.primitive;
      pof[i] = s.out.primitive < 0 ? -1 : s.out.face;
      const int p = s.in.primitive >= 0 ? s.in.primitive : s.out.primitive;
      preg[i] = p >= 0 ? impl.primitive_info[static_cast<size_t>(p)].region : -1;
      pmat[i] = s.material;
    });
  }
  py::dict out;
  out["offsets"] = offsets;
  out["t_in"] = t_in;
  out["t_out"] = t_out;
  out["in_primitive"] = in_primitive;
  out["in_face"] = in_face;
  out["out_primitive"] = out_primitive;
  out["out_face"] = out_face;
  out["region"] = region;
  out["material"] = material;
  return out;
}

py::array_t<int32_t> count_crossings(const Scene& scene, const py::handle& rays_obj) {
  const std::vector<Ray>& rays = as_rays(rays_obj);
  auto counts = vector_array<int32_t>(rays.size());
  int32_t* pc = counts.mutable_data();
  py::gil_scoped_release release;
  std::vector<Segment> segs;
  std::vector<size_t> offs;
  scene.segments(rays, segs, offs);
  for (size_t i = 0; i < rays.size(); ++i) {
    int32_t c = 0;
    for (size_t k = offs[i]; k < offs[i + 1]; ++k)
      c += (segs[k].in.primitive >= 0) + (segs[k].out.primitive >= 0);
    pc[i] = c;
  }
  return counts;
}

// ---- The generalized winding number (Jacobson, Kavan and Sorkine-Hornung
// 2013, "Robust inside-outside segmentation using generalized winding
// numbers"): w(p) = sum over triangles of their signed solid angle at p / 4π,
// each solid angle by Van Oosterom and Strackee (1983):
//   tan(Ω/2) = a·(b × c) / (|a||b||c| + (a·b)|c| + (b·c)|a| + (c·a)|b|)
// with a, b, c the corners relative to p. 1 inside a closed outward mesh, 0
// outside, and a smooth, still thresholdable value (0.5) where the mesh has
// holes or duplicated faces. Brute force: O(triangles) per point.

// Whether the solid is a union of closed-or-not meshes only (the rule's scope).
bool meshes_only(const Scene& scene) {
  const CsgTree& tree = scene.impl().tree;
  if (tree.primitives.empty()) return false;
  for (const CsgNode& n : tree.nodes)
    if (n.kind != CsgKind::kUnion && n.kind != CsgKind::kPrimitive && n.kind != CsgKind::kEmpty) return false;
  for (const Primitive& p : tree.primitives)
    if (p.type != PrimitiveType::kMesh) return false;
  return true;
}

// Whether a mesh of the scene is open (edges on an odd number of triangles)
// or was taken as a bare surface: parity along a ray cannot be trusted there.
bool has_open_mesh(const Scene& scene) {
  const CsgTree& tree = scene.impl().tree;
  for (const Primitive& p : tree.primitives)
    if (p.type == PrimitiveType::kMesh && (p.surface || tree.meshes[p.mesh].boundary_edges() > 0))
      return true;
  return false;
}

std::vector<double> winding_numbers(const Scene& scene, const double* pts, size_t n) {
  const CsgTree& tree = scene.impl().tree;
  // Every mesh primitive's triangles in world coordinates, once.
  std::vector<std::array<Vec3, 3>> tris;
  for (const Primitive& p : tree.primitives) {  // solids and open surfaces alike
    const Mesh& m = tree.meshes[p.mesh];
    for (const auto& t : m.triangles())
      tris.push_back({p.xf.world_from_local.point(m.vertices()[t[0]]),
                      p.xf.world_from_local.point(m.vertices()[t[1]]),
                      p.xf.world_from_local.point(m.vertices()[t[2]])});
  }
  std::vector<double> w(n);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 64), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i < r.end(); ++i) {
      const Vec3 q{pts[3 * i], pts[3 * i + 1], pts[3 * i + 2]};
      double sum = 0;
      for (const auto& t : tris) {
        const Vec3 a = t[0] - q, b = t[1] - q, c = t[2] - q;
        const double la = length(a), lb = length(b), lc = length(c);
        const double num = dot(a, cross(b, c));
        const double den = la * lb * lc + dot(a, b) * lc + dot(b, c) * la + dot(c, a) * lb;
        sum += 2 * std::atan2(num, den);
      }
      w[i] = sum / (4 * std::numbers::pi);
    }
  });
  return w;
}

// Point classification by rays: inside when the ray along +x starts inside
// the solid (Roth's segment list begins at t = 0 with no entry surface);
// on (2) when a surface crossing lies within `tolerance` of the point along
// one of the three axes. Each point costs four ray casts.
py::object contains(const Scene& scene, const py::handle& points_obj, double tolerance,
                    const std::string& rule, bool return_rule) {
  if (!(tolerance >= 0) || !std::isfinite(tolerance))
    throw py::value_error("contains: tolerance must be a finite number >= 0");
  if (rule != "auto" && rule != "ray" && rule != "winding")
    throw py::value_error("contains: rule must be 'auto', 'ray' or 'winding', got '" + rule + "'");
  const bool mesh_scene = meshes_only(scene);
  if (rule == "winding" && !mesh_scene)
    throw py::value_error(
        "contains: the winding-number rule needs a scene of meshes only (a union of polyhedra)");
  // auto: the winding number where parity along a ray is fragile (meshes
  // with open edges), the exact ray rule everywhere else.
  const bool winding = rule == "winding" || (rule == "auto" && mesh_scene && has_open_mesh(scene));
  const Array a = as_matrix(points_obj, "points", 3, "(x, y, z)");
  const auto n = static_cast<size_t>(a.shape(0));
  const double* p = a.data();
  auto result = vector_array<int8_t>(n);
  int8_t* pr = result.mutable_data();
  py::gil_scoped_release release;
  // Per point: the ray along +x from the point (inside or not), then three
  // short rays through it along x, y and z, from p - tolerance·axis to
  // p + tolerance·axis (a surface crossing on one of them: on).
  // The short rays start a little way back (1e-3 of the scene's size, at
  // least 2·tolerance): the library drops spans far thinner than the scene.
  static const Vec3 kAxes[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  const Bounds b = scene.bounds();
  const double diag = b.empty ? 0 : length(b.hi - b.lo);
  const double back = std::max(std::isfinite(diag) && diag > 0 ? 1e-3 * diag : 1e-3, 2 * tolerance);
  std::vector<Ray> rays(4 * n);
  for (size_t i = 0; i < n; ++i) {
    const Vec3 o{p[3 * i], p[3 * i + 1], p[3 * i + 2]};
    rays[4 * i] = Ray{o, kAxes[0], 0, kInf};
    for (size_t k = 0; k < 3; ++k) rays[4 * i + 1 + k] = Ray{o - back * kAxes[k], kAxes[k], 0, 2 * back};
  }
  std::vector<Segment> segs;
  std::vector<size_t> offs;
  scene.segments(rays, segs, offs);
  auto near = [&](const SurfacePoint& e) { return e.primitive >= 0 && std::abs(e.t - back) <= tolerance; };
  for (size_t i = 0; i < n; ++i) {
    bool on = false;
    for (size_t k = 1; k < 4 && !on; ++k) {
      for (size_t s = offs[4 * i + k]; s < offs[4 * i + k + 1]; ++s)
        if (near(segs[s].in) || near(segs[s].out)) on = true;
    }
    const bool inside = offs[4 * i + 1] > offs[4 * i] && segs[offs[4 * i]].in.primitive < 0;
    pr[i] = on ? 2 : (inside ? 1 : 0);
  }
  if (winding) {
    const std::vector<double> w = winding_numbers(scene, p, n);
    for (size_t i = 0; i < n; ++i)
      if (pr[i] != 2) pr[i] = w[i] >= 0.5 ? 1 : 0;
  }
  py::gil_scoped_acquire acquire;
  if (return_rule) return py::make_tuple(result, winding ? "winding" : "ray");
  return result;
}

py::array_t<uint8_t> render_picture(const Scene& scene, int width, int height, const py::object& eye,
                                    const py::object& center, const py::object& up, double fov,
                                    bool orthographic, bool shadows, int max_depth, const std::string& aa,
                                    int samples, int threads, uint64_t seed) {
  RenderOptions ro;
  if (width < 1 || height < 1) throw py::value_error("render: width and height must be positive");
  ro.width = width;
  ro.height = height;
  if (aa == "none")
    ro.aa = AntiAliasing::kNone;
  else if (aa == "grid")
    ro.aa = AntiAliasing::kGrid;
  else if (aa == "jitter")
    ro.aa = AntiAliasing::kJitter;
  else if (aa == "adaptive")
    ro.aa = AntiAliasing::kAdaptive;
  else
    throw py::value_error("render: aa must be 'none', 'grid', 'jitter' or 'adaptive', got '" + aa + "'");
  if (samples < 1 || samples > 1024) throw py::value_error("render: samples must be 1 to 1024");
  if (max_depth < 0 || max_depth > 64) throw py::value_error("render: max_depth must be 0 to 64");
  if (threads < 0) throw py::value_error("render: threads must be >= 0");
  ro.shadows = shadows;
  ro.max_depth = max_depth;
  ro.samples = samples;
  ro.threads = threads;
  ro.seed = seed;
  ro.srgb8 = true;  // the PNG's bytes
  if (!eye.is_none() || !center.is_none() || fov > 0 || orthographic) {
    // A view from Python: start from what render() would use, change what was given.
    Camera cam = scene.camera().present
                     ? scene.camera()
                     : automatic_camera(scene, static_cast<double>(width) / height, orthographic);
    auto vec = [](const py::object& o, const char* name) {
      const Array v = as_matrix(py::module_::import("numpy").attr("reshape")(o, py::make_tuple(1, 3)), name,
                                3, "(x, y, z)");
      return Vec3{v.data()[0], v.data()[1], v.data()[2]};
    };
    if (!eye.is_none()) cam.eye = vec(eye, "eye");
    if (!center.is_none()) cam.center = vec(center, "center");
    if (!up.is_none()) cam.up = vec(up, "up");
    if (fov > 0) cam.fov = fov;
    cam.orthographic = orthographic;
    cam.present = true;
    ro.camera = cam;
  }
  RenderResult r;
  {
    py::gil_scoped_release release;
    r = render(scene, ro);
  }
  py::array_t<uint8_t> img(
      {static_cast<py::ssize_t>(r.height), static_cast<py::ssize_t>(r.width), static_cast<py::ssize_t>(3)});
  std::memcpy(img.mutable_data(), r.srgb8.data(), r.srgb8.size());
  return img;
}

py::dict mass(const Scene& scene, double tolerance, int resolution, int threads) {
  if (resolution < 0 || resolution > 100000) throw py::value_error("mass: resolution must be 0 to 100000");
  if (!(tolerance >= 1e-12 && tolerance < 1))
    throw py::value_error("mass: tolerance must be a relative error between 1e-12 and 1");
  if (threads < 0) throw py::value_error("mass: threads must be >= 0");
  MassOptions mo;
  mo.tolerance = tolerance;
  mo.resolution = resolution;
  mo.threads = threads;
  MassProperties m;
  {
    py::gil_scoped_release release;
    m = mass_properties(scene, mo);
  }
  // The same keys and nesting as `raycast mass --json`.
  auto est = [](const Estimate& e) {
    py::dict d;
    d["value"] = e.value;
    d["error"] = e.error;
    return d;
  };
  auto matrix = [](const Matrix3& t) {
    py::list rows;
    for (const auto& row : t) rows.append(py::make_tuple(row[0], row[1], row[2]).cast<py::list>());
    return rows;
  };
  py::dict j;
  j["volume"] = est(m.volume);
  j["mass"] = est(m.mass);
  py::dict centroid;
  centroid["value"] =
      py::make_tuple(m.centroid[0].value, m.centroid[1].value, m.centroid[2].value).cast<py::list>();
  centroid["error"] =
      py::make_tuple(m.centroid[0].error, m.centroid[1].error, m.centroid[2].error).cast<py::list>();
  j["centroid"] = centroid;
  py::dict ic, io;
  ic["value"] = matrix(m.inertia_centroid);
  io["value"] = matrix(m.inertia_origin);
  j["inertia_centroid"] = ic;
  j["inertia_origin"] = io;
  py::list axes;
  for (const Vec3& a : m.principal_axes) axes.append(py::make_tuple(a.x, a.y, a.z).cast<py::list>());
  py::dict principal;
  principal["moments"] =
      py::make_tuple(m.principal_moments[0], m.principal_moments[1], m.principal_moments[2]).cast<py::list>();
  principal["axes"] = axes;
  j["principal"] = principal;
  py::list regions;
  for (const RegionMass& r : m.regions) {
    py::dict d;
    d["name"] = r.name;
    d["volume"] = r.volume.value;
    d["mass"] = r.mass.value;
    regions.append(d);
  }
  j["regions"] = regions;
  py::list overlaps;
  for (const Overlap& o : m.overlaps) {
    py::dict d;
    d["a"] = o.a;
    d["b"] = o.b;
    d["volume"] = o.volume;
    overlaps.append(d);
  }
  j["overlaps"] = overlaps;
  j["rays"] = m.rays;
  j["seconds"] = m.seconds;
  return j;
}

Facets parse_facets(const std::string& f) {
  if (f == "auto") return Facets::kAuto;
  if (f == "exact") return Facets::kExact;
  if (f == "openscad") return Facets::kOpenscad;
  throw py::value_error("facets must be 'auto', 'exact' or 'openscad', got '" + f + "'");
}

// ---- 2-D ----

using geom2d::Point2;
using geom2d::Segment2;

std::vector<Point2> as_points2(const py::handle& obj, const char* name) {
  const Array a = as_matrix(obj, name, 2, "(x, y)");
  std::vector<Point2> v(static_cast<size_t>(a.shape(0)));
  const double* p = a.data();
  for (size_t i = 0; i < v.size(); ++i) v[i] = {p[2 * i], p[2 * i + 1]};
  return v;
}

std::vector<std::vector<Point2>> as_contours(const py::handle& obj) {
  std::vector<std::vector<Point2>> contours;
  // One (K, 2) array is one contour; a list of them is a multi-contour polygon.
  py::array one = py::array::ensure(obj);
  if (one && one.dtype().kind() != 'O' && one.ndim() == 2) {
    contours.push_back(as_points2(obj, "polygon"));
    return contours;
  }
  if (!py::isinstance<py::sequence>(obj) || py::isinstance<py::str>(obj))
    throw py::type_error("polygon: expected a (K, 2) array or a list of them (one per contour)");
  PyErr_Clear();
  for (const py::handle c : obj) contours.push_back(as_points2(c, "polygon contour"));
  return contours;
}

geom2d::FillRule parse_rule(const std::string& rule) {
  if (rule == "evenodd" || rule == "even-odd") return geom2d::FillRule::kEvenOdd;
  if (rule == "nonzero" || rule == "non-zero") return geom2d::FillRule::kNonZero;
  throw py::value_error("rule must be 'evenodd' or 'nonzero', got '" + rule + "'");
}

std::vector<Segment2> as_segments2(const py::handle& obj) {
  const Array a = as_matrix(obj, "segments", 4, "(x0, y0, x1, y1)");
  std::vector<Segment2> v(static_cast<size_t>(a.shape(0)));
  const double* p = a.data();
  for (size_t i = 0; i < v.size(); ++i) v[i] = {{p[4 * i], p[4 * i + 1]}, {p[4 * i + 2], p[4 * i + 3]}};
  return v;
}

}  // namespace

}  // namespace raycast::python

PYBIND11_MODULE(_raycast, m) {
  using namespace raycast;
  using namespace raycast::python;
  m.doc() = "raycast: CSG ray casting (Roth 1982) from Python; see docs/python.md";
  py::register_exception<raycast::Error>(m, "Error", PyExc_ValueError);

  py::class_<Scene>(m, "Scene", "An immutable CSG scene; every query is a batch on numpy arrays")
      .def_static(
          "load",
          [](const std::string& path, const std::string& facets) {
            LoadOptions o;
            o.facets = parse_facets(facets);
            py::gil_scoped_release release;
            return Scene::load_file(path, o);
          },
          py::arg("path"), py::arg("facets") = "auto", "Loads a scene file (.csg, .scad, .nff, .stl, ...)")
      .def_static(
          "from_string",
          [](const std::string& text, const std::string& name, const std::string& facets) {
            LoadOptions o;
            o.facets = parse_facets(facets);
            py::gil_scoped_release release;
            return Scene::from_string(text, name, o);
          },
          py::arg("text"), py::arg("name") = "<string>", py::arg("facets") = "auto",
          "Loads a scene from scene-language text")
      .def("first_hit", &first_hit, py::arg("rays"), py::arg("uv") = true,
           "rays (N, 6) -> dict t, point, normal, primitive, face, region, material, uv (misses: t = inf, "
           "-1); "
           "uv=False leaves the texture coordinates NaN (faster)")
      .def("segments", &segments, py::arg("rays"),
           "rays (N, 6) -> CSR dict offsets (N+1), t_in, t_out, in_primitive, in_face, out_primitive, "
           "out_face, "
           "region, material")
      .def("count_crossings", &count_crossings, py::arg("rays"),
           "rays (N, 6) -> int32 (N,): surface crossings along each ray (t >= 0)")
      .def("contains", &contains, py::arg("points"), py::arg("tolerance") = 1e-9, py::arg("rule") = "auto",
           py::arg("return_rule") = false,
           "points (N, 3) -> int8 (N,): 1 inside, 0 outside, 2 on (within tolerance along an axis); rule "
           "'ray' "
           "(parity along +x), 'winding' (generalized winding number, meshes only) or 'auto'; with "
           "return_rule=True, (result, rule that answered)")
      .def(
          "winding_number",
          [](const Scene& scene, const py::handle& points) {
            if (!meshes_only(scene))
              throw py::value_error("winding_number: the scene must be meshes only (a union of polyhedra)");
            const Array a = as_matrix(points, "points", 3, "(x, y, z)");
            const auto n = static_cast<size_t>(a.shape(0));
            std::vector<double> w;
            {
              py::gil_scoped_release release;
              w = winding_numbers(scene, a.data(), n);
            }
            auto out = vector_array<double>(n);
            std::copy(w.begin(), w.end(), out.mutable_data());
            return out;
          },
          py::arg("points"), "The generalized winding number of the scene's meshes at each point (N,)")
      .def("render", &render_picture, py::kw_only(), py::arg("width") = 800, py::arg("height") = 600,
           py::arg("eye") = py::none(), py::arg("center") = py::none(), py::arg("up") = py::none(),
           py::arg("fov") = 0.0, py::arg("orthographic") = false, py::arg("shadows") = true,
           py::arg("max_depth") = 3, py::arg("aa") = "none", py::arg("samples") = 4, py::arg("threads") = 0,
           py::arg("seed") = 0, "A shaded picture: uint8 (H, W, 3), the bytes `raycast render` writes as PNG")
      .def("mass", &mass, py::kw_only(), py::arg("tolerance") = 1e-6, py::arg("resolution") = 0,
           py::arg("threads") = 0, "Mass properties: the dict `raycast mass --json` prints")
      .def_property_readonly("primitive_count", &Scene::primitive_count)
      .def_property_readonly("regions", &Scene::regions)
      .def("face_name", &Scene::face_name, py::arg("primitive"), py::arg("face"))
      .def(
          "primitive",
          [](const Scene& s, int i) {
            if (i < 0 || i >= s.primitive_count()) throw py::index_error("primitive index out of range");
            const PrimitiveInfo& p = s.primitive(i);
            py::dict d;
            d["type"] = p.type;
            d["path"] = p.path;
            d["line"] = p.loc.line;
            d["material"] = p.material;
            d["region"] = p.region;
            return d;
          },
          py::arg("index"))
      .def(
          "mesh_polygons",
          [](const Scene& s, int i) {
            if (i < 0 || i >= s.primitive_count()) throw py::index_error("primitive index out of range");
            const CsgTree& tree = s.impl().tree;
            const Primitive& p = tree.primitives[static_cast<size_t>(i)];
            if (p.type != PrimitiveType::kMesh)
              throw py::value_error("mesh_polygons: primitive " + std::to_string(i) + " is not a mesh");
            const Mesh& mesh = tree.meshes[p.mesh];
            auto out = vector_array<uint32_t>(mesh.triangles().size());
            uint32_t* po = out.mutable_data();
            for (size_t t = 0; t < mesh.triangles().size(); ++t)
              po[t] = mesh.face_of(static_cast<uint32_t>(t));
            return out;
          },
          py::arg("primitive"),
          "For a mesh primitive: the input polygon (face) of each of its triangles, indexed by the `face` "
          "numbers the queries give")
      .def_property_readonly("material_names",
                             [](const Scene& s) {
                               std::vector<std::string> names;
                               for (const Material& mat : s.materials())
                                 names.push_back(mat.name.empty() ? "default" : mat.name);
                               return names;
                             })
      .def_property_readonly("bounds", [](const Scene& s) {
        const Bounds b = s.bounds();
        py::dict d;
        d["lo"] = py::make_tuple(b.lo.x, b.lo.y, b.lo.z);
        d["hi"] = py::make_tuple(b.hi.x, b.hi.y, b.hi.z);
        d["empty"] = b.empty;
        d["bounded"] = b.bounded;
        return d;
      });

  py::module_ g = m.def_submodule("geom2d", "2-D queries: point in polygon, rays among segments, visibility");
  g.def(
      "winding_number",
      [](const py::handle& polygon, const py::handle& points) {
        const auto contours = as_contours(polygon);
        const auto pts = as_points2(points, "points");
        auto out = py::array_t<int32_t>(static_cast<py::ssize_t>(pts.size()));
        int32_t* po = out.mutable_data();
        py::gil_scoped_release release;
        for (size_t i = 0; i < pts.size(); ++i) po[i] = geom2d::winding_number(contours, pts[i]);
        return out;
      },
      py::arg("polygon"), py::arg("points"));
  g.def(
      "crossing_count",
      [](const py::handle& polygon, const py::handle& points) {
        const auto contours = as_contours(polygon);
        const auto pts = as_points2(points, "points");
        auto out = py::array_t<int32_t>(static_cast<py::ssize_t>(pts.size()));
        int32_t* po = out.mutable_data();
        py::gil_scoped_release release;
        for (size_t i = 0; i < pts.size(); ++i) po[i] = geom2d::crossing_count(contours, pts[i]);
        return out;
      },
      py::arg("polygon"), py::arg("points"));
  g.def(
      "contains",
      [](const py::handle& polygon, const py::handle& points, const std::string& rule) {
        const auto contours = as_contours(polygon);
        const auto pts = as_points2(points, "points");
        const geom2d::FillRule r = parse_rule(rule);
        auto out = py::array_t<bool>(static_cast<py::ssize_t>(pts.size()));
        bool* po = out.mutable_data();
        py::gil_scoped_release release;
        for (size_t i = 0; i < pts.size(); ++i) po[i] = geom2d::contains(contours, pts[i], r);
        return out;
      },
      py::arg("polygon"), py::arg("points"), py::arg("rule") = "evenodd");
  py::class_<geom2d::SegmentBvh>(g, "SegmentBvh", "A BVH over 2-D segments, (N, 4) rows x0, y0, x1, y1")
      .def(py::init([](const py::handle& segs) { return geom2d::SegmentBvh(as_segments2(segs)); }),
           py::arg("segments"))
      .def(
          "first_hit",
          [](const geom2d::SegmentBvh& bvh, const py::handle& origins, const py::handle& dirs) {
            const auto o = as_points2(origins, "origins");
            const auto d = as_points2(dirs, "dirs");
            if (o.size() != d.size())
              throw py::value_error("origins and dirs must have the same number of rows");
            for (size_t i = 0; i < d.size(); ++i)
              if (d[i].x == 0 && d[i].y == 0)
                throw py::value_error("dirs: row " + std::to_string(i) + " is zero");
            std::vector<geom2d::SegmentHit> hits(o.size());
            {
              py::gil_scoped_release release;
              bvh.first_hits(o, d, hits);
            }
            auto t = py::array_t<double>(static_cast<py::ssize_t>(o.size()));
            auto seg = py::array_t<int32_t>(static_cast<py::ssize_t>(o.size()));
            auto pt = matrix_array(o.size(), 2);
            double* pt_t = t.mutable_data();
            int32_t* ps = seg.mutable_data();
            double* pp = pt.mutable_data();
            for (size_t i = 0; i < hits.size(); ++i) {
              pt_t[i] = hits[i].t;
              ps[i] = hits[i].segment;
              pp[2 * i] = hits[i].segment >= 0 ? hits[i].point.x : kNaN;
              pp[2 * i + 1] = hits[i].segment >= 0 ? hits[i].point.y : kNaN;
            }
            py::dict out;
            out["t"] = t;
            out["segment"] = seg;
            out["point"] = pt;
            return out;
          },
          py::arg("origins"), py::arg("dirs"), "-> dict t (inf: miss), segment (-1: miss), point")
      .def_property_readonly("size", [](const geom2d::SegmentBvh& b) { return b.segments().size(); });
  g.def(
      "visibility_polygon",
      [](const py::handle& segs, const py::handle& eye, double margin) {
        const auto s = as_segments2(segs);
        const auto e =
            as_points2(py::module_::import("numpy").attr("reshape")(eye, py::make_tuple(1, 2)), "eye");
        std::vector<Point2> poly;
        {
          py::gil_scoped_release release;
          poly = geom2d::visibility_polygon(s, e[0], margin);
        }
        auto out = matrix_array(poly.size(), 2);
        double* po = out.mutable_data();
        for (size_t i = 0; i < poly.size(); ++i) po[2 * i] = poly[i].x, po[2 * i + 1] = poly[i].y;
        return out;
      },
      py::arg("segments"), py::arg("eye"), py::arg("margin") = 1.0,
      "The polygon visible from eye among non-crossing segments (N, 4), counter-clockwise (M, 2)");
}
