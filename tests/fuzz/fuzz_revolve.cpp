// libFuzzer target: the solid of revolution (PrimitiveType::kRevolve,
// src/geometry/revolve) against brute force. The bytes decode into a
// profile of 1-3 loops of 3-12 points on a coarse grid (so that vertices
// share heights and radii, sit on the axis, loops overlap and edges
// coincide) and a transform, then into rays (axis-aligned, along the
// axis, in vertex planes, or general). A profile must build or be refused
// with std::invalid_argument; every ray's spans must be well-formed
// (sorted, disjoint, in range, a surface at every end not cut by the range,
// unit normals), agree with the point test at samples along the ray away
// from span ends and from the surface, and keep their crossings whatever
// the range asked. Any disagreement aborts with the case printed.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

#include "csg/csg_tree.hpp"
#include "geometry/primitive.hpp"
#include "geometry/primitives/revolve_profile.hpp"

namespace raycast::fuzz {
namespace {

class Bytes {
 public:
  Bytes(const uint8_t* data, size_t size) : data_(data), size_(size) {}
  uint8_t byte() { return pos_ < size_ ? data_[pos_++] : 0; }
  int pick(int n) { return byte() % n; }
  // [0, 4] in steps of 1/4: coarse, so degeneracies are common.
  double grid() { return (byte() % 17) / 4.0; }
  double coord() { return (byte() - 128) / 16.0; }

 private:
  const uint8_t* data_;
  size_t size_;
  size_t pos_ = 0;
};

std::string describe(const std::vector<std::vector<ProfilePoint>>& loops, const Mat4& m, const Vec3& o,
                     const Vec3& d, double t0, double t1, const SpanList& spans) {
  std::string s = "profile:";
  for (const auto& loop : loops) {
    s += "\n ";
    for (const ProfilePoint& p : loop) s += " (" + std::to_string(p.r) + ", " + std::to_string(p.z) + ")";
  }
  char buf[256];
  std::snprintf(buf, sizeof buf, "\nray o (%.17g, %.17g, %.17g) d (%.17g, %.17g, %.17g) t [%.17g, %.17g]",
                o.x, o.y, o.z, d.x, d.y, d.z, t0, t1);
  s += buf;
  s += "\nworld_from_local:";
  for (const auto& row : m.m) {
    std::snprintf(buf, sizeof buf, " [%.17g, %.17g, %.17g, %.17g]", row[0], row[1], row[2], row[3]);
    s += buf;
  }
  s += "\nspans:";
  for (const Span& sp : spans) {
    std::snprintf(buf, sizeof buf, " [%.17g (%s), %.17g (%s)]", sp.t_in,
                  sp.in.is_surface() ? "surface" : "none", sp.t_out,
                  sp.out.is_surface() ? "surface" : "none");
    s += buf;
  }
  return s;
}

[[noreturn]] void fail(const std::string& what, const std::string& where) {
  std::fprintf(stderr, "\n==== raycast fuzz: %s\n%s\n", what.c_str(), where.c_str());
  std::abort();
}

}  // namespace
}  // namespace raycast::fuzz

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace raycast;
  using namespace raycast::fuzz;
  Bytes in(data, size);
  std::vector<std::vector<ProfilePoint>> loops(1 + in.pick(3));
  for (auto& loop : loops) {
    loop.resize(3 + in.pick(10));
    for (ProfilePoint& p : loop) {
      p.r = in.grid();
      p.z = in.grid() - 2;
    }
  }
  CsgTree tree;
  try {
    tree.primitives.push_back(make_revolve_primitive(tree, RevolveProfile::from_loops(loops)));
  } catch (const std::invalid_argument&) {
    return 0;
  }
  Primitive& prim = tree.primitives[0];
  const int xf = in.pick(4);
  Mat4 m = Mat4::identity();
  if (xf == 1) m = Mat4::rotate_xyz({15.0 * in.pick(24), 15.0 * in.pick(24), 15.0 * in.pick(24)});
  if (xf == 2) m = Mat4::translate({in.coord(), in.coord(), in.coord()}) * Mat4::scale({1, 1, -1});
  if (xf == 3) m = Mat4::rotate_xyz({in.byte() * 1.41421356, in.byte() * 0.7071, 0});
  prim.xf.world_from_local = m;
  prim.xf.local_from_world = *m.inverse();
  prim.nudge = prim.xf.local_from_world.direction(kWorldNudge);
  prim.world_box = transform_box(m, prim.local_box);
  const RevolveProfile& prof = tree.profiles[0];
  const PrimitiveShapes shapes = tree.shapes();
  const double extent = length(prim.world_box.hi - prim.world_box.lo);

  const Mat4 inv = prim.xf.local_from_world;
  auto contains = [&](const Vec3& w) { return primitive_contains_local(prim, shapes, inv.point(w)); };

  SpanList spans, part, scratch;
  const int rays = 4 + in.pick(5);
  for (int k = 0; k < rays; ++k) {
    // Rays in the local frame, then mapped to the world.
    Vec3 lo{in.coord(), in.coord(), in.coord()}, ld;
    const int mode = in.pick(6);
    if (mode == 0) {  // along an axis
      ld[in.pick(3)] = in.pick(2) ? 1 : -1;
    } else if (mode == 1) {  // along the axis of revolution
      lo.x = lo.y = 0;
      ld = {0, 0, in.pick(2) ? 1.0 : -1.0};
    } else if (mode == 2) {  // in a vertex's plane z = const
      const auto& loop = loops[static_cast<size_t>(in.pick(static_cast<int>(loops.size())))];
      lo.z = loop[static_cast<size_t>(in.pick(static_cast<int>(loop.size())))].z;
      ld = {in.coord(), in.coord(), 0};
    } else if (mode == 3) {  // vertical at a vertex's radius
      const auto& loop = loops[static_cast<size_t>(in.pick(static_cast<int>(loops.size())))];
      lo = {loop[static_cast<size_t>(in.pick(static_cast<int>(loop.size())))].r, 0, lo.z};
      ld = {0, 0, 1};
    } else {
      ld = Vec3{in.coord(), in.coord(), in.coord()} - lo;
    }
    if (!(length(ld) > 0)) continue;
    const Vec3 o = m.point(lo), d = m.direction(ld);
    double t0 = 0, t1 = kInf;
    if (in.pick(4) == 0) {
      t0 = (in.byte() % 32) / 16.0;
      t1 = t0 + (1 + in.byte() % 64) / 4.0;
    }
    const SpanTolerance tol = tolerance_for_ray(o, d);
    intersect_primitive(prim, 0, shapes, o, d, t0, t1, tol, spans);
    std::string where = describe(loops, m, o, d, t0, t1, spans);
    {
      char buf[200];
      std::snprintf(buf, sizeof buf, "\nlocal ray o (%.17g, %.17g, %.17g) d (%.17g, %.17g, %.17g)", lo.x,
                    lo.y, lo.z, ld.x, ld.y, ld.z);
      where += buf;
    }
    double prev = -kInf;
    for (const Span& s : spans) {
      if (!(s.t_in < s.t_out) || !(s.t_in >= t0) || !(s.t_out <= t1) || !(s.t_in >= prev))
        fail("spans not sorted, disjoint and in range", where);
      prev = s.t_out;
      for (const auto& [t, ref] : {std::pair{s.t_in, s.in}, std::pair{s.t_out, s.out}}) {
        if (!ref.is_surface()) {
          if (t != t0 && t != t1) fail("an end without a surface away from t0/t1", where);
          continue;
        }
        if (ref.face >= prof.edges.size()) fail("face out of range", where);
        const Vec3 n = primitive_normal(prim, shapes, ref.face, o + t * d);
        if (!(std::fabs(length(n) - 1) < 1e-9)) fail("normal not unit", where);
      }
    }
    // Range independence: the first span again through a range ending just
    // past its entry, and through first_span.
    if (!spans.empty()) {
      const Span f = spans.front();
      Span g;
      if (!first_span(prim, 0, shapes, o, d, t0, t1, tol, scratch, g) || g.t_in != f.t_in ||
          g.t_out != f.t_out)
        fail("first_span differs from the first span", where);
      if (f.in.is_surface() && f.t_out > f.t_in + 2 * tol.at(f.t_in) * 4) {
        const double cut = f.t_in + 0.5 * (f.t_out - f.t_in);
        intersect_primitive(prim, 0, shapes, o, d, t0, cut, tol, part);
        if (part.empty() || part.front().t_in != f.t_in) fail("the entry moved with the range", where);
      }
      if (f.out.is_surface() && f.t_out > f.t_in + 2 * tol.at(f.t_out) * 4) {
        const double cut = f.t_in + 0.5 * (f.t_out - f.t_in);
        intersect_primitive(prim, 0, shapes, o, d, cut, t1, tol, part);
        if (part.empty() || part.front().t_out != f.t_out || part.size() != spans.size())
          fail("the exit or a later span moved with the range", where);
        for (size_t i = 1; i < part.size(); ++i)
          if (part[i].t_in != spans[i].t_in || part[i].t_out != spans[i].t_out)
            fail("a later span moved with the range", where);
      }
    }
    // Brute force along the ray.
    const double dl = length(d);
    double a = t0, b = t1;
    if (!clip_to_box(prim.world_box, o, d, a, b)) continue;
    const double scale = (std::fmax(std::fabs(o.x), std::fmax(std::fabs(o.y), std::fabs(o.z))) + extent) / dl;
    for (int i = 0; i < 64; ++i) {
      const double t = a + (b - a) * (i + 0.5) / 64;
      bool near = false, inside = false;
      for (const Span& s : spans) {
        near |= std::fabs(t - s.t_in) < 1e-6 * scale || std::fabs(t - s.t_out) < 1e-6 * scale;
        inside |= t > s.t_in && t < s.t_out;
      }
      if (near) continue;
      const Vec3 p = o + t * d;
      const bool truth = contains(p);
      if (truth == inside) continue;
      // On (or a hair from) the surface: either answer is right.
      bool boundary = false;
      const double h = 1e-7 * (extent + scale * dl);
      for (int c = 0; c < 27 && !boundary; ++c) {
        if (c == 13) continue;
        const Vec3 e{h * (c % 3 - 1), h * (c / 3 % 3 - 1), h * (c / 9 - 1)};
        boundary = contains(p + e) != truth;
      }
      if (boundary) continue;
      fail(std::string("spans say ") + (inside ? "inside" : "outside") + " at t = " + std::to_string(t) +
               ", the point test says " + (truth ? "inside" : "outside"),
           where);
    }
  }
  return 0;
}
