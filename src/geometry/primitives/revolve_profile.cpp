#include "geometry/primitives/revolve_profile.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "core/tolerances.hpp"
#include "math/polynomial.hpp"

namespace raycast {

namespace {

// Beyond this many (slab, edge) entries (a comb of thousands of teeth) the
// point test goes without the slab index.
constexpr size_t kMaxSlabEntries = size_t{1} << 22;

// r on a frustum edge at height z in [zlo, zhi], computed from the nearer
// end so that both ends give their vertex's r exactly (two edges meeting at
// a vertex then agree there to the bit).
double r_at(const RevolveEdge& e, double z) {
  return (z - e.zlo) <= (e.zhi - z) ? e.rlo + e.slope * (z - e.zlo) : e.rhi - e.slope * (e.zhi - z);
}

// z on a non-vertical edge at radius r in [rmin, rmax], from the nearer end.
double z_at(const RevolveEdge& e, double r) {
  const bool r0_low = e.r0 <= e.r1;
  const double ra = r0_low ? e.r0 : e.r1, za = r0_low ? e.z0 : e.z1;
  const double rb = r0_low ? e.r1 : e.r0, zb = r0_low ? e.z1 : e.z0;
  const double dzdr = (zb - za) / (rb - ra);
  return (r - ra) <= (rb - r) ? za + dzdr * (r - ra) : zb - dzdr * (rb - r);
}

// Whether the point (r, z) is inside by crossings of the ray towards +r,
// leaving out edge `skip` (half-open in z from below, an edge at exactly r
// not counted).
bool parity_right(const std::vector<RevolveEdge>& edges, size_t skip, double r, double z) {
  bool in = false;
  for (size_t i = 0; i < edges.size(); ++i) {
    const RevolveEdge& e = edges[i];
    if (i == skip || e.kind != RevolveEdge::Kind::kFrustum || z < e.zlo || z >= e.zhi) continue;
    if (r_at(e, z) > r) in = !in;
  }
  return in;
}

// The same by crossings of the ray towards +z (half-open in r from below).
bool parity_up(const std::vector<RevolveEdge>& edges, size_t skip, double r, double z) {
  bool in = false;
  for (size_t i = 0; i < edges.size(); ++i) {
    const RevolveEdge& e = edges[i];
    if (i == skip || e.kind == RevolveEdge::Kind::kAxis || r < e.rmin || r >= e.rmax) continue;
    const double zx = e.kind == RevolveEdge::Kind::kAnnulus ? e.z0 : z_at(e, r);
    if (zx > z) in = !in;
  }
  return in;
}

std::string build(const std::vector<std::vector<ProfilePoint>>& loops, RevolveProfile* out) {
  if (loops.empty()) return "a profile needs at least one loop";
  RevolveProfile p;
  size_t total = 0;
  for (size_t l = 0; l < loops.size(); ++l) {
    const auto& loop = loops[l];
    if (loop.size() < 3)
      return fmt::format("profile loop {} has {} point{}; a loop needs at least 3", l, loop.size(),
                         loop.size() == 1 ? "" : "s");
    for (size_t i = 0; i < loop.size(); ++i) {
      if (!std::isfinite(loop[i].r) || !std::isfinite(loop[i].z))
        return fmt::format("profile loop {} point {} is not a finite number", l, i);
      if (loop[i].r < 0)
        return fmt::format("profile loop {} point {} has r = {} < 0 (the profile must lie in r >= 0)", l, i,
                           loop[i].r);
    }
    total += loop.size();
  }
  if (total > kMaxRevolveEdges)
    return fmt::format("the profile has {} edges; at most {} are allowed", total, kMaxRevolveEdges);

  std::vector<ProfilePoint> pts;
  for (size_t l = 0; l < loops.size(); ++l) {
    pts.clear();
    for (const ProfilePoint& q : loops[l]) {
      const ProfilePoint v{q.r + 0.0, q.z + 0.0};  // -0 becomes +0
      if (pts.empty() || v.r != pts.back().r || v.z != pts.back().z) pts.push_back(v);
    }
    while (pts.size() > 1 && pts.front().r == pts.back().r && pts.front().z == pts.back().z) pts.pop_back();
    if (pts.size() < 3) continue;  // bounds no area
    p.loop_first_edge.push_back(static_cast<uint32_t>(p.edges.size()));
    for (size_t i = 0; i < pts.size(); ++i) {
      const ProfilePoint a = pts[i], b = pts[(i + 1) % pts.size()];
      RevolveEdge e;
      e.loop = static_cast<uint32_t>(p.loop_first_edge.size() - 1);
      e.r0 = a.r;
      e.z0 = a.z;
      e.r1 = b.r;
      e.z1 = b.z;
      const double dr = b.r - a.r, dz = b.z - a.z;
      e.length = std::hypot(dr, dz);
      e.er = dr / e.length;
      e.ez = dz / e.length;
      e.kind = (a.r == 0 && b.r == 0) ? RevolveEdge::Kind::kAxis
                                      : (dz == 0 ? RevolveEdge::Kind::kAnnulus : RevolveEdge::Kind::kFrustum);
      e.zlo = std::min(a.z, b.z);
      e.zhi = std::max(a.z, b.z);
      e.rlo = a.z <= b.z ? a.r : b.r;
      e.rhi = a.z <= b.z ? b.r : a.r;
      e.rmin = std::min(a.r, b.r);
      e.rmax = std::max(a.r, b.r);
      e.slope = dz != 0 ? (e.rhi - e.rlo) / (e.zhi - e.zlo) : 0;
      e.apex = e.kind == RevolveEdge::Kind::kFrustum && (a.r == 0 || b.r == 0);
      p.edges.push_back(e);
    }
  }
  if (p.edges.empty()) return "the profile has no area";

  p.zmin = kInf;
  p.zmax = -kInf;
  for (const RevolveEdge& e : p.edges) {
    p.rmax = std::max(p.rmax, e.rmax);
    p.zmin = std::min(p.zmin, e.zlo);
    p.zmax = std::max(p.zmax, e.zhi);
  }
  p.local_box = {{-p.rmax, -p.rmax, p.zmin}, {p.rmax, p.rmax, p.zmax}};
  p.scale = std::max({p.rmax, std::fabs(p.zmin), std::fabs(p.zmax)});

  // Area and volume, slab by slab between the distinct vertex heights: in
  // a slab the same edges cross every height, so the inside width at z
  // (even-odd along r from the axis) is piecewise linear, exactly linear
  // when no two edges cross there; 3-point Gauss–Legendre integrates the
  // width and the moment ∫ r dr (quadratic) exactly.
  std::vector<double> zs;
  for (const RevolveEdge& e : p.edges) zs.push_back(e.zlo), zs.push_back(e.zhi);
  std::sort(zs.begin(), zs.end());
  zs.erase(std::unique(zs.begin(), zs.end()), zs.end());
  static constexpr double kNode[3] = {-0.7745966692414834, 0, 0.7745966692414834};
  static constexpr double kWeight[3] = {5.0 / 9, 8.0 / 9, 5.0 / 9};
  std::vector<const RevolveEdge*> active;
  std::vector<double> rs;
  double area = 0, moment = 0;
  p.slab_z = zs;
  p.slab_first.push_back(0);
  for (size_t k = 0; k + 1 < zs.size(); ++k) {
    const double za = zs[k], zb = zs[k + 1], half = 0.5 * (zb - za), mid = 0.5 * (za + zb);
    active.clear();
    for (size_t i = 0; i < p.edges.size(); ++i) {
      const RevolveEdge& e = p.edges[i];
      if (e.kind != RevolveEdge::Kind::kFrustum || e.zlo > za || e.zhi < zb) continue;
      active.push_back(&e);
      if (p.slab_edges.size() < kMaxSlabEntries) p.slab_edges.push_back(static_cast<uint32_t>(i));
    }
    p.slab_first.push_back(static_cast<uint32_t>(p.slab_edges.size()));
    for (int g = 0; g < 3; ++g) {
      const double z = mid + half * kNode[g];
      rs.clear();
      for (const RevolveEdge* e : active) rs.push_back(r_at(*e, z));
      std::sort(rs.begin(), rs.end());
      const size_t m = rs.size();
      double width = 0, mom = 0, prev = 0;
      // Between rs[j - 1] and rs[j] (rs[-1] = the axis) m - j edges lie to the right.
      for (size_t j = 0; j < m; ++j) {
        if (((m - j) & 1) != 0) {
          width += rs[j] - prev;
          mom += 0.5 * (rs[j] * rs[j] - prev * prev);
        }
        prev = rs[j];
      }
      area += kWeight[g] * half * width;
      moment += kWeight[g] * half * mom;
    }
  }
  if (p.slab_edges.size() >= kMaxSlabEntries) {  // a pathological comb: the point test scans every edge
    p.slab_z.clear();
    p.slab_first.clear();
    p.slab_edges.clear();
  }
  p.area = area;
  p.volume = 2 * std::numbers::pi * moment;
  if (!(area > 1e-12 * p.rmax * (p.zmax - p.zmin))) return "the profile has no area";

  // Outward normals: which side of each edge is inside, by the even-odd
  // test of a point just beside the edge's midpoint (the other edges'
  // crossings, plus the edge itself on one side).
  for (size_t i = 0; i < p.edges.size(); ++i) {
    RevolveEdge& e = p.edges[i];
    const double mr = 0.5 * (e.r0 + e.r1), mz = 0.5 * (e.z0 + e.z1);
    if (e.kind == RevolveEdge::Kind::kAnnulus) {
      // Inside just above when the others alone say inside.
      const bool inside_above = parity_up(p.edges, i, mr, mz);
      e.nr = 0;
      e.nz = inside_above ? -1 : 1;
    } else {
      // (ez, -er) is perpendicular; inside on the +r side when the others alone say inside.
      const bool inside_right = parity_right(p.edges, i, mr, mz);
      const bool flip = (e.ez > 0) == inside_right;  // (ez, -er) points to +r iff ez > 0
      e.nr = flip ? -e.ez : e.ez;
      e.nz = flip ? e.er : -e.er;
    }
  }

  uint32_t bps = 0;
  for (const RevolveEdge& e : p.edges)
    bps += e.kind == RevolveEdge::Kind::kFrustum ? (e.apex ? 3 : 2) : (e.kind == RevolveEdge::Kind::kAnnulus);
  p.max_breakpoints = bps;
  *out = std::move(p);
  return "";
}

struct Breakpoint {
  double t;
  uint32_t face;
};

bool before(const Breakpoint& a, const Breakpoint& b) { return a.t < b.t || (a.t == b.t && a.face < b.face); }

}  // namespace

std::string RevolveProfile::check(const std::vector<std::vector<ProfilePoint>>& loops) {
  RevolveProfile p;
  return build(loops, &p);
}

RevolveProfile RevolveProfile::from_loops(const std::vector<std::vector<ProfilePoint>>& loops) {
  RevolveProfile p;
  const std::string err = build(loops, &p);
  if (!err.empty()) throw std::invalid_argument(err);
  return p;
}

bool RevolveProfile::contains(double r, double z, int sigma_r, int sigma_z) const {
  // The even-odd rule along the ray from (r, z) towards +r. Edges on the
  // axis are never to the right (r >= 0, and at r = 0 the point is taken
  // as just off the axis) and horizontal edges are never crossed (half-open
  // in z), so only frusta count.
  bool in = false;
  if (!slab_z.empty()) {
    // The slab holding z moved by σ_z: [z_k, z_k+1) upwards, (z_k, z_k+1] downwards.
    // Its frusta are exactly those the half-open test below would keep.
    const auto it = sigma_z > 0 ? std::upper_bound(slab_z.begin(), slab_z.end(), z)
                                : std::lower_bound(slab_z.begin(), slab_z.end(), z);
    if (it == slab_z.begin() || it == slab_z.end()) return false;
    const size_t k = static_cast<size_t>(it - slab_z.begin()) - 1;
    for (uint32_t j = slab_first[k]; j < slab_first[k + 1]; ++j) {
      const double rx = r_at(edges[slab_edges[j]], z);
      if (rx > r || (rx == r && sigma_r < 0)) in = !in;
    }
    return in;
  }
  for (const RevolveEdge& e : edges) {
    if (e.kind != RevolveEdge::Kind::kFrustum) continue;
    if (sigma_z > 0 ? (z < e.zlo || z >= e.zhi) : (z <= e.zlo || z > e.zhi)) continue;
    const double rx = r_at(e, z);
    if (rx > r || (rx == r && sigma_r < 0)) in = !in;
  }
  return in;
}

void intersect_revolve(const RevolveProfile& prof, uint32_t id, const Vec3& o, const Vec3& d,
                       const Vec3& nudge, double t0, double t1, const SpanTolerance& tol, SpanList& out) {
  // The whole line's range in the box, not [t0, t1]'s, fixes the parameter
  // origin the quadratics are solved about: the crossings then do not depend
  // on the query's range (a first-hit query with a shrinking t1 sees the
  // very same t). The range is widened a little, as for the cylinder, so
  // that a face lying on the box still gives a breakpoint inside it.
  double a = -kInf, b = kInf;
  if (!clip_to_box(prof.local_box, o, d, a, b) || !std::isfinite(a) || !std::isfinite(b)) return;
  const double shift = 0.5 * (a + b);
  const double margin =
      tolerance::kClassificationMargin * (std::fabs(a) + std::fabs(b) + (b - a)) + tolerance::kMarginFloor;
  const double lo = a - margin, hi = b + margin;
  if (!(std::max(t0, lo) <= std::min(t1, hi))) return;
  const Vec3 q = o + shift * d;

  // How far a computed crossing may lie beyond its edge and still count: a
  // breakpoint too many only splits a piece that classifies the same on
  // both sides; one too few merges two pieces. So generous, relative to the
  // profile's and the ray's coordinates.
  const double size = prof.scale + std::max({std::fabs(o.x), std::fabs(o.y), std::fabs(o.z)});
  const double slack = 1e-7 * size;
  const double apex_slack = 1e-6 * size;

  // The line's least distance from the axis: edges wholly nearer the axis
  // than that are never met.
  const double dxy2 = d.x * d.x + d.y * d.y, bxy = q.x * d.x + q.y * d.y, cxy = q.x * q.x + q.y * q.y;
  double r_line, s_near = 0;
  if (dxy2 > 0) {
    const double s = -bxy / dxy2;
    s_near = s;
    const double x = q.x + s * d.x, y = q.y + s * d.y;
    r_line = std::sqrt(x * x + y * y);
  } else {
    r_line = std::sqrt(q.x * q.x + q.y * q.y);
  }

  // Small profiles use the stack; larger ones a per-thread buffer that only
  // grows (sized by the profile's bound, so no allocation once warm).
  constexpr uint32_t kLocal = 64;
  Breakpoint local[kLocal];
  Breakpoint* bp = local;
  if (prof.max_breakpoints > kLocal) {
    thread_local std::vector<Breakpoint> big;
    if (big.size() < prof.max_breakpoints) big.resize(prof.max_breakpoints);
    bp = big.data();
  }
  uint32_t n = 0;

  for (uint32_t f = 0; f < prof.edges.size(); ++f) {
    const RevolveEdge& e = prof.edges[f];
    if (e.kind == RevolveEdge::Kind::kAxis || e.rmax < r_line - slack) continue;
    if (e.kind == RevolveEdge::Kind::kAnnulus) {
      // The plane z = z0, as a cylinder's cap: t straight from o.
      if (d.z == 0) continue;
      const double t = (e.z0 - o.z) / d.z;
      const Vec3 p = q + (t - shift) * d;
      const double r = std::sqrt(p.x * p.x + p.y * p.y);
      if (r >= e.rmin - slack && r <= e.rmax + slack) bp[n++] = {t, f};
      continue;
    }
    if (d.z == 0) {
      if (q.z < e.zlo - slack || q.z > e.zhi + slack) continue;
    } else {
      // The frustum lies in the ring zlo <= z <= zhi, rmin <= r <= rmax:
      // skip it when the line's r over that slab misses [rmin, rmax].
      // r² along q + s·d is the convex rxy2(s) = dxy2·s² + 2·bxy·s + cxy.
      // The slab widened by the slack: q.z is rounded, and for a ray
      // nearly parallel to the slab an ulp of z is a long way along it.
      const double widen = apex_slack / std::fabs(d.z);
      double sa = (e.zlo - q.z) / d.z, sb = (e.zhi - q.z) / d.z;
      if (sa > sb) std::swap(sa, sb);
      sa -= widen;
      sb += widen;
      const double ra = (dxy2 * sa + 2 * bxy) * sa + cxy, rb = (dxy2 * sb + 2 * bxy) * sb + cxy;
      const double hi2 = std::max(ra, rb);
      const double lo2 = s_near >= sa && s_near <= sb ? r_line * r_line : std::min(ra, rb);
      const double outer = e.rmax + apex_slack, inner = std::max(0.0, e.rmin - apex_slack);
      if (lo2 > outer * outer || hi2 < inner * inner) continue;
    }
    // The swept line r·ez = w(z), w(z) = r0·ez + (z − z0)·er, squared:
    // ez²(x² + y²) − w(z)² = 0 — the cylinder/cone quadratic of
    // intersect_cylinder multiplied by ez², so a nearly flat frustum has
    // no large slope in it. Along q + s·d:
    const double ez2 = e.ez * e.ez;
    const double wq = e.r0 * e.ez + (q.z - e.z0) * e.er;
    const double g = e.er * d.z;
    const double qa = ez2 * dxy2 - g * g;
    const double qb = 2 * (ez2 * (q.x * d.x + q.y * d.y) - wq * g);
    const double qc = ez2 * (q.x * q.x + q.y * q.y) - wq * wq;
    double roots[2];
    const int k = solve_quadratic(qa, qb, qc, roots);
    for (int i = 0; i < k; ++i) {
      const Vec3 p = q + roots[i] * d;
      const double dr = std::sqrt(p.x * p.x + p.y * p.y) - e.r0, dz = p.z - e.z0;
      // On the edge's own line (not its mirror image across the axis) and
      // between its ends.
      const double along = dr * e.er + dz * e.ez, across = dr * e.ez - dz * e.er;
      if (along >= -slack && along <= e.length + slack && std::fabs(across) <= slack)
        bp[n++] = {roots[i] + shift, f};
    }
    if (e.apex && d.z != 0) {
      // Through a cone's tip the line meets the double cone in a double
      // root, which rounding may lose, yet the line goes from inside to
      // outside there: the tip's plane is a breakpoint when the line passes
      // near the tip.
      const double t = ((e.r0 == 0 ? e.z0 : e.z1) - o.z) / d.z;
      const Vec3 p = q + (t - shift) * d;
      if (p.x * p.x + p.y * p.y <= apex_slack * apex_slack) bp[n++] = {t, f};
    }
  }

  if (n <= 16) {
    for (uint32_t i = 1; i < n; ++i)
      for (uint32_t j = i; j > 0 && before(bp[j], bp[j - 1]); --j) std::swap(bp[j], bp[j - 1]);
  } else {
    std::sort(bp, bp + n, before);
  }

  // The point test sees the rounded point; where its z lands exactly on a
  // vertex height (an annulus plane), σ_z says on which side the point
  // really is: the sign of the rounding error of z = o.z + t·d.z, exact by
  // an fma and Knuth's two-sum. A ray nearly in the plane (d.z an ulp
  // from 0) then leaves it on the right side, although every computed
  // point of a long stretch has that very z. A ray lying in the plane
  // (d.z = 0, no error) is decided as if moved along the nudge, and so is
  // one on a cylinder: σ_r is the sign of the nudge's radial part at the
  // point (at the axis, or with no radial part, the move goes outwards).
  const int sigma_nudge_z = nudge.z < 0 ? -1 : 1;
  auto inside = [&](double t) {
    const double prod = t * d.z, prod_err = std::fma(t, d.z, -prod);
    const double z = o.z + prod, bz = z - o.z, sum_err = (o.z - (z - bz)) + (prod - bz);
    const double err = sum_err + prod_err;
    const int sigma_z = err > 0 ? 1 : (err < 0 ? -1 : sigma_nudge_z);
    const double x = o.x + t * d.x, y = o.y + t * d.y;
    const double r = std::sqrt(x * x + y * y);
    const int sigma_r = (r > 0 && x * nudge.x + y * nudge.y < 0) ? -1 : 1;
    return prof.contains(r, z, sigma_r, sigma_z);
  };

  // The pieces between distinct breakpoints over the box's whole range
  // [lo, hi], each classified at its golden-section point (not the
  // midpoint: a symmetric setting can put a tangency there). The pieces,
  // and so the points they are classified at, do not depend on [t0, t1]:
  // the spans are cut to the query's range afterwards, an end cut off
  // naming no surface. That matters where the classification is decided
  // by rounding (a ray within an ulp of a wall), which a moved point could
  // decide the other way. Runs of inside pieces become spans; where
  // several crossings share one t the end names the lowest edge.
  //
  // The solid lies in its box, so a span cannot really begin or end where
  // the box cuts the ray. Only a ray grazing a wall, nearly parallel to it,
  // gets there: its crossing is ill-conditioned (an ulp sideways is a long
  // way along) and rounding may put the root off the wall's end. Such an
  // end is named after the crossing nearest to it inside the span, and a
  // span with no crossing at all is dropped.
  auto emit = [&](double s_in, SurfaceRef in, double s_out, SurfaceRef outr) {
    if (s_in < t0) {
      s_in = t0;
      in = {};
    }
    if (s_out > t1) {
      s_out = t1;
      outr = {};
    }
    if ((!in.is_surface() && s_in != t0) || (!outr.is_surface() && s_out != t1)) return;
    if (s_in < s_out) out.append({s_in, s_out, in, outr}, tol);
  };
  double u = lo;
  SurfaceRef uref{};
  bool run = false;
  double run_t = 0;
  SurfaceRef run_ref{}, last{};
  auto piece = [&](double v, SurfaceRef vref) {
    if (v > u) {
      // Only pieces touching [t0, t1] matter (one ending exactly at t0
      // tells whether a span starting there is cut or begins at a face).
      if (v >= t0 && u <= t1) {
        const bool in = inside(u + 0.381966011250105 * (v - u));
        if (in && !run) {
          run = true;
          run_t = u;
          run_ref = uref.is_surface() ? uref : vref;  // at lo: the crossing that ends this piece
          last = {};
        } else if (!in && run) {
          emit(run_t, run_ref, u, uref);
          run = false;
        }
        if (run && vref.is_surface()) last = vref;
      }
      u = v;
      uref = vref;
    } else if (!uref.is_surface()) {
      uref = vref;  // a crossing exactly at lo
    }
  };
  for (uint32_t i = 0; i < n && u <= t1; ++i)
    if (bp[i].t >= lo && bp[i].t <= hi) piece(bp[i].t, SurfaceRef{id, bp[i].face});
  if (u <= t1) piece(hi, SurfaceRef{});
  if (run) {
    // Past t1 the spans are cut anyway; at hi, the box's end, the nearest crossing inside.
    const bool at_box_end = u == hi && !uref.is_surface();
    emit(run_t, run_ref, u, at_box_end ? (last.is_surface() ? last : run_ref) : uref);
  }
}

Vec3 revolve_normal(const RevolveProfile& prof, uint32_t face, const Vec3& p) {
  if (face >= prof.edges.size()) return {0, 0, 1};
  const RevolveEdge& e = prof.edges[face];
  const double rho = std::hypot(p.x, p.y);
  // ∇(x² + y² − r(z)²) ∝ (x/ρ, y/ρ, −dr/dz): the edge's (r, z) normal swept round.
  if (rho > 0) return {e.nr * p.x / rho, e.nr * p.y / rho, e.nz};
  // On the axis (a cone's tip, a disc's centre) the surface has no radial
  // direction: the normal's axial part.
  return {0, 0, e.nz < 0 ? -1.0 : 1.0};
}

bool revolve_contains(const RevolveProfile& prof, const Vec3& p) {
  return prof.contains(std::sqrt(p.x * p.x + p.y * p.y), p.z, 1, 1);
}

}  // namespace raycast
