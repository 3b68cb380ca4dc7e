// The volume of the region above an iso-value (inside an optional clipping
// solid), by rays parallel to z through raycast mass's adaptive quadrature
// (mass_properties(MassSource), issue 27's generic entry point): each ray's
// pieces inside the region are exact for the trilinear field up to the root
// refinement, and their ends carry ids (iso surface, box, clip surface) so
// that the quadrature places breakpoints where the footprint's edges are.
//
// The sampling error — how far the trilinear region may be from the object
// that was scanned — is estimated by measuring the same region in the
// volume averaged 2×2×2: |V(h) − V(2h)|, the first-order Richardson bound
// (the reconstruction converges at least linearly in the voxel size).
//
// Where raycast mass's quadrature runs over its ray budget, an own globally
// adaptive Gauss–Kronrod (7–15, tensor product over x and y, |K15 − G7| the
// error of a cell, the worst cell split first as QUADPACK's QAG does) with a
// cap of rays gives the answer, with converged = false if the cap is hit.
#include <fmt/format.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <queue>

#include "analysis/quadrature.hpp"
#include "volume/volume_io.hpp"

namespace raycast::volume {

namespace {

// The Gauss–Kronrod 15-point rule (analysis/quadrature.hpp).
using quadrature::kWg;
using quadrature::kWgk;
using quadrature::kXgk;

// Node n (0..14) on [-1, 1], its Kronrod weight and its Gauss weight (0 if not a Gauss node).
void node(int n, double& x, double& wk, double& wg) {
  if (n == 14) {
    x = 0;
    wk = kWgk[7];
    wg = kWg[3];
    return;
  }
  const int j = n / 2;
  x = (n % 2 == 0 ? -1 : 1) * kXgk[j];
  wk = kWgk[j];
  wg = j % 2 == 1 ? kWg[j / 2] : 0.0;
}

struct Field {
  const Volume& vol;
  Affine inv;
  double iso;
  const Scene* clip;
  Vec3 lo, hi;  // world box of the voxel centres

  // The length of the ray (x, y, ·) ∥ z inside {f > iso} ∩ clip.
  double length_at(double x, double y) const {
    std::vector<MassSegment> pieces;
    pieces_at(x, y, pieces);
    double total = 0;
    for (const MassSegment& p : pieces) total += p.z_out - p.z_in;
    return total;
  }

  // The same as pieces of the ray (world z; ids: 1 an iso crossing, 2 the
  // box, 3 a clip surface), for raycast mass's quadrature.
  void pieces_at(double x, double y, std::vector<MassSegment>& pieces) const {
    // Spans of the ray inside the box (and the clip), as world z.
    struct Span {
      double a, b;
      uint64_t ia, ib;
    };
    std::vector<Span> spans;
    const Vec3 origin{x, y, lo.z - 1};
    const Vec3 o = apply_affine(inv, origin);
    const Vec3 d{inv[0][2], inv[1][2], inv[2][2]};  // index change per mm of z
    double t0 = -1e300, t1 = 1e300;
    const double hx[3] = {vol.nx - 1.0, vol.ny - 1.0, vol.nz - 1.0};
    for (int a = 0; a < 3; ++a) {
      if (std::abs(d[a]) < 1e-300) {
        if (o[a] < 0 || o[a] > hx[a]) return;
        continue;
      }
      double ta = (0 - o[a]) / d[a], tb = (hx[a] - o[a]) / d[a];
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
    }
    if (!(t0 < t1)) return;
    if (clip != nullptr) {
      for (const Segment& s : clip->segments(Ray{origin, {0, 0, 1}, t0, t1}))
        spans.push_back(
            {std::max(t0, s.in.t), std::min(t1, s.out.t), s.in.t > t0 ? 3u : 2u, s.out.t < t1 ? 3u : 2u});
    } else {
      spans.push_back({t0, t1, 2, 2});
    }
    // March each span at half the smallest index step, refine sign changes.
    const double dlen = std::max({std::abs(d.x), std::abs(d.y), std::abs(d.z)});
    const double h = 0.5 / dlen;
    const double z0 = origin.z;
    auto f = [&](double t) { return static_cast<double>(trilinear(vol, o + d * t)) - iso; };
    auto root = [&](double a, double b, double fa, double fb) {
      for (int it = 0; it < 40 && b - a > 1e-9 * h; ++it) {
        double c = a - fa * (b - a) / (fb - fa);
        if (!(c > a && c < b) || it % 3 == 2) c = 0.5 * (a + b);
        const double fc = f(c);
        if ((fc > 0) == (fa > 0)) {
          a = c;
          fa = fc;
        } else {
          b = c;
          fb = fc;
        }
      }
      return fa != fb ? a - fa * (b - a) / (fb - fa) : 0.5 * (a + b);
    };
    for (const Span& sp : spans) {
      const double a0 = sp.a, b0 = sp.b;
      if (!(a0 < b0)) continue;
      double ta = a0, fa = f(ta);
      bool inside = fa > 0;
      double inside_from = a0;
      uint64_t from_id = sp.ia;
      const int n = std::max(1, static_cast<int>(std::ceil((b0 - a0) / h)));
      for (int s = 1; s <= n; ++s) {
        const double tb = s == n ? b0 : a0 + (b0 - a0) * s / n;
        const double fb = f(tb);
        if ((fa > 0) != (fb > 0)) {
          const double r = root(ta, tb, fa, fb);
          if (inside) {
            MassSegment piece;
            piece.z_in = z0 + inside_from;
            piece.z_out = z0 + r;
            piece.in_id = from_id;
            piece.out_id = 1;
            pieces.push_back(piece);
            inside = false;
          } else {
            inside = true;
            inside_from = r;
            from_id = 1;
          }
        }
        ta = tb;
        fa = fb;
      }
      if (inside) {
        MassSegment piece;
        piece.z_in = z0 + inside_from;
        piece.z_out = z0 + b0;
        piece.in_id = from_id;
        piece.out_id = sp.ib;
        pieces.push_back(piece);
      }
    }
  }
};

struct Cell {
  double x0, x1, y0, y1, value, error;
  bool operator<(const Cell& o) const { return error < o.error; }
};

// One cell by the 15×15 Kronrod rule, its error |K − G| with the 7×7 Gauss rule.
Cell integrate(const Field& field, double x0, double x1, double y0, double y1, uint64_t& rays) {
  double k = 0, g = 0;
  const double cx = 0.5 * (x0 + x1), hx = 0.5 * (x1 - x0), cy = 0.5 * (y0 + y1), hy = 0.5 * (y1 - y0);
  for (int b = 0; b < 15; ++b) {
    double yb, wkb, wgb;
    node(b, yb, wkb, wgb);
    for (int a = 0; a < 15; ++a) {
      double xa, wka, wga;
      node(a, xa, wka, wga);
      const double v = field.length_at(cx + hx * xa, cy + hy * yb);
      k += wka * wkb * v;
      g += wga * wgb * v;
    }
  }
  rays += 225;
  return {x0, x1, y0, y1, k * hx * hy, std::abs(k - g) * hx * hy};
}

struct Result {
  double value = 0, error = 0;
  bool converged = false;
  uint64_t rays = 0;
};

Result adaptive(const Field& field, double tolerance, const std::atomic<bool>* cancel) {
  // Start from 8 × 8 cells over the box, refine the worst 16 at a time.
  const int n0 = 8;
  if (!(field.hi.x > field.lo.x && field.hi.y > field.lo.y && field.hi.z > field.lo.z)) {
    Result none;
    none.converged = true;
    return none;
  }
  std::vector<Cell> start(n0 * n0);
  std::vector<uint64_t> rays(start.size(), 0);
  const double dx = (field.hi.x - field.lo.x) / n0, dy = (field.hi.y - field.lo.y) / n0;
  tbb::parallel_for(0, n0 * n0, [&](int c) {
    const int i = c % n0, j = c / n0;
    start[static_cast<size_t>(c)] =
        integrate(field, field.lo.x + i * dx, field.lo.x + (i + 1) * dx, field.lo.y + j * dy,
                  field.lo.y + (j + 1) * dy, rays[static_cast<size_t>(c)]);
  });
  std::priority_queue<Cell> heap(start.begin(), start.end());
  Result r;
  for (uint64_t x : rays) r.rays += x;
  const uint64_t kMaxRays = 1'000'000;  // then converged = false
  while (true) {
    double value = 0, error = 0;
    {
      auto copy = heap;
      while (!copy.empty()) {
        value += copy.top().value;
        error += copy.top().error;
        copy.pop();
      }
    }
    r.value = value;
    r.error = error;
    if (error <= tolerance * std::max(std::abs(value), 1e-300) || error == 0) {
      r.converged = true;
      return r;
    }
    if (r.rays > kMaxRays) return r;
    if (cancel != nullptr && cancel->load()) throw Error("interrupted");
    std::vector<Cell> worst;
    while (!heap.empty() && worst.size() < 16) {
      worst.push_back(heap.top());
      heap.pop();
    }
    std::vector<Cell> kids(worst.size() * 4);
    std::vector<uint64_t> kr(kids.size(), 0);
    tbb::parallel_for(size_t{0}, kids.size(), [&](size_t q) {
      const Cell& c = worst[q / 4];
      const double mx = 0.5 * (c.x0 + c.x1), my = 0.5 * (c.y0 + c.y1);
      const int part = static_cast<int>(q % 4);
      const double ax = part & 1 ? mx : c.x0, bx = part & 1 ? c.x1 : mx;
      const double ay = part & 2 ? my : c.y0, by = part & 2 ? c.y1 : my;
      kids[q] = integrate(field, ax, bx, ay, by, kr[q]);
    });
    for (size_t q = 0; q < kids.size(); ++q) {
      heap.push(kids[q]);
      r.rays += kr[q];
    }
  }
}

Volume halve(const Volume& v) {
  Volume h;
  h.nx = std::max(1, v.nx / 2);
  h.ny = std::max(1, v.ny / 2);
  h.nz = std::max(1, v.nz / 2);
  h.data.assign(h.voxel_count(), 0.0f);
  for (int k = 0; k < h.nz; ++k)
    for (int j = 0; j < h.ny; ++j)
      for (int i = 0; i < h.nx; ++i) {
        double s = 0;
        int n = 0;
        for (int c = 0; c < 8; ++c) {
          const int a = std::min(v.nx - 1, 2 * i + (c & 1)), b = std::min(v.ny - 1, 2 * j + ((c >> 1) & 1)),
                    e = std::min(v.nz - 1, 2 * k + ((c >> 2) & 1));
          s += v.at(a, b, e);
          ++n;
        }
        h.data[(static_cast<size_t>(k) * h.ny + static_cast<size_t>(j)) * h.nx + static_cast<size_t>(i)] =
            static_cast<float>(s / n);
      }
  // The new voxel centres: the old ones' mean, (2i + 0.5) in old indices.
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) h.affine[r][c] = 2 * v.affine[r][c];
    h.affine[r][3] = v.affine[r][3] + 0.5 * (v.affine[r][0] + v.affine[r][1] + v.affine[r][2]);
  }
  return h;
}

Field make_field(const Volume& v, const MeasureOptions& o, const Volume& box_of) {
  Field f{v, inverse_affine(v), o.iso, o.clip, {}, {}};
  Vec3 lo{1e300, 1e300, 1e300}, hi = -lo;
  for (int c = 0; c < 8; ++c) {
    const Vec3 w = box_of.to_world(
        {(c & 1) ? box_of.nx - 1.0 : 0.0, (c & 2) ? box_of.ny - 1.0 : 0.0, (c & 4) ? box_of.nz - 1.0 : 0.0});
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], w[a]);
      hi[a] = std::max(hi[a], w[a]);
    }
  }
  if (o.clip != nullptr) {
    const Bounds b = o.clip->bounds();
    if (b.empty) throw Error("measure: the clipping solid is empty");
    if (b.bounded)
      for (int a = 0; a < 3; ++a) {
        lo[a] = std::max(lo[a], b.lo[a]);
        hi[a] = std::min(hi[a], b.hi[a]);
      }
  }
  f.lo = lo;
  f.hi = hi;
  return f;
}

}  // namespace

Measurement measure(const Volume& vol, const MeasureOptions& opt) {
  if (vol.data.empty()) throw Error("measure: no voxels");
  if (!(opt.tolerance > 0)) throw Error("measure: the tolerance must be positive");
  const auto start = std::chrono::steady_clock::now();
  Measurement m;
  // raycast mass's adaptive quadrature (issue 27's generic entry point) over
  // the rays' pieces inside the region, within a budget of rays: on fields
  // whose footprint has many kinks (a thin shell: the trilinear surface
  // bends at every voxel face) it can take very long; then the own
  // quadrature below (the same globally adaptive Gauss–Kronrod, with a cap)
  // answers, converged or not.
  constexpr uint64_t kBudget = 1'000'000;
  std::atomic<uint64_t> spent{0};
  std::atomic<bool> stop{false};
  auto weigh = [&](const Volume& v, uint64_t& rays) {
    const Field field = make_field(v, opt, vol);
    MassSource src;
    src.lo = field.lo;
    src.hi = field.hi;
    if (!(src.hi.x > src.lo.x && src.hi.y > src.lo.y && src.hi.z > src.lo.z)) return Estimate{};
    src.lo.z -= 1e-6 * (src.hi.z - src.lo.z);
    src.hi.z += 1e-6 * (src.hi.z - src.lo.z);
    src.feature_x = 4 * v.spacing(0);
    src.feature_y = 4 * v.spacing(1);
    spent = 0;
    src.segments = [&](double x, double y, bool, std::vector<MassSegment>& out) {
      if (spent.fetch_add(1, std::memory_order_relaxed) > kBudget ||
          (opt.cancel != nullptr && opt.cancel->load(std::memory_order_relaxed)))
        stop = true;
      if (!stop.load(std::memory_order_relaxed)) field.pieces_at(x, y, out);
      return 1;
    };
    MassOptions mo;
    mo.tolerance = opt.tolerance;
    mo.threads = opt.threads;
    mo.cancel = &stop;
    const MassProperties mp = mass_properties(src, mo);
    rays += mp.rays;
    return mp.volume;
  };
  try {
    const Estimate fine = weigh(vol, m.rays);
    m.volume.value = fine.value;
    m.quadrature_error = fine.error;
    m.converged = fine.error <= opt.tolerance * std::abs(fine.value) || fine.value == 0;
    if (vol.nx >= 4 && vol.ny >= 4 && vol.nz >= 4) {
      const Volume coarse = halve(vol);
      m.sampling_error = std::abs(fine.value - weigh(coarse, m.rays).value);
    }
  } catch (const Error&) {
    if (!stop || (opt.cancel != nullptr && opt.cancel->load())) throw;
    // Over budget: the own quadrature, capped.
    m = Measurement{};
    stop = false;
    auto body = [&] {
      const Result fine = adaptive(make_field(vol, opt, vol), opt.tolerance, opt.cancel);
      m.volume.value = fine.value;
      m.quadrature_error = fine.error;
      m.converged = fine.converged;
      m.rays = fine.rays;
      if (vol.nx >= 4 && vol.ny >= 4 && vol.nz >= 4) {
        const Volume coarse = halve(vol);
        const Result c = adaptive(make_field(coarse, opt, vol), opt.tolerance, opt.cancel);
        m.sampling_error = std::abs(fine.value - c.value);
        m.rays += c.rays;
      }
    };
    if (opt.threads > 0) {
      tbb::task_arena arena(opt.threads);
      arena.execute(body);
    } else {
      body();
    }
  }
  m.volume.error = m.quadrature_error + m.sampling_error;
  m.tolerance = opt.tolerance;
  if (opt.density > 0) {
    // g/cm³ × mm³ / 1000 = g.
    m.mass.value = opt.density * m.volume.value / 1000;
    m.mass.error = opt.density * m.volume.error / 1000;
  }
  m.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return m;
}

}  // namespace raycast::volume
