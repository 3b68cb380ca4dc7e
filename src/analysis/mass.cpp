// Mass properties by ray casting (Roth 1982, section "Mass properties"):
// along each ray parallel to z the moments of a span have closed forms, so
// the only error is the 2-D quadrature over the (x, y) screen. That is done
// with adaptive Gauss–Kronrod (7–15) rules — globally adaptive, always
// splitting the interval with the largest estimated error, as QUADPACK's
// QAG does (Piessens et al. 1983) — nested: an integral over x for each y,
// integrated over y. The rule's |K15 − G7| difference is the error estimate.
#include "raycast/mass.hpp"

#include <fmt/format.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>

#include "analysis/planar_faces.hpp"
#include "analysis/quadrature.hpp"
#include "scene/scene_impl.hpp"

namespace raycast {

namespace {

// The Gauss–Kronrod 15-point rule (analysis/quadrature.hpp).
using quadrature::kWg;
using quadrature::kWgk;
using quadrature::kXgk;

// The 15 abscissae of the rule on [a, b], in a fixed order.
void gk_nodes(double a, double b, double x[15]) {
  const double c = 0.5 * (a + b), h = 0.5 * (b - a);
  for (int j = 0; j < 7; ++j) {
    x[2 * j] = c - h * kXgk[j];
    x[2 * j + 1] = c + h * kXgk[j];
  }
  x[14] = c;
}

// Combines the 15 sample vectors f[node * k ... ] into the Kronrod value and
// the |Kronrod − Gauss| error estimate per component; `inner` holds each
// sample's own error (a nested integral's), integrated with the same rule.
void gk_combine(double a, double b, int k, const double* f, const double* inner, double* value,
                double* error) {
  const double h = 0.5 * (b - a);
  for (int c = 0; c < k; ++c) {
    double kr = kWgk[7] * f[14 * k + c], g = kWg[3] * f[14 * k + c], in = kWgk[7] * inner[14 * k + c];
    for (int j = 0; j < 7; ++j) {
      const double pair = f[(2 * j) * k + c] + f[(2 * j + 1) * k + c];
      kr += kWgk[j] * pair;
      in += kWgk[j] * (inner[(2 * j) * k + c] + inner[(2 * j + 1) * k + c]);
      if (j % 2 == 1) g += kWg[j / 2] * pair;
    }
    value[c] = kr * h;
    error[c] = std::fabs((kr - g) * h) + std::fabs(in * h);
  }
}

// Components of the integrand, all relative to the bounds' centre for
// precision: volume, mass, ∫ρx, ∫ρy, ∫ρz, ∫ρx², ∫ρy², ∫ρz², ∫ρxy, ∫ρxz, ∫ρyz;
// then a volume and a mass per region, then an overlap volume per pair,
// then the number of segments per ray (for the rounding floor).
constexpr int kMain = 11;

struct Layout {
  int regions = 0;
  std::vector<std::pair<int, int>> pairs;  // region pairs whose boxes overlap
  int segments() const { return kMain + 2 * regions + static_cast<int>(pairs.size()); }
  int size() const { return segments() + 1; }
};

// Per-thread working memory: the pieces of one ray, and its ray count.
struct Caster {
  double density = 0;  // the largest seen
  int most_segments = 0;  // the most pieces of the whole solid on one ray
  bool signed_pieces = false;  // pieces that count negatively seen (MassSource::exact)
  std::vector<MassSegment> segments;
  std::vector<std::vector<const MassSegment*>> by_region;
  uint64_t rays = 0;
};

// The whole length of the overlap of two lists of intervals, each in order
// along z.
double overlap_length(const std::vector<const MassSegment*>& a, const std::vector<const MassSegment*>& b) {
  double sum = 0;
  size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    const double lo = std::max(a[i]->z_in, b[j]->z_in), hi = std::min(a[i]->z_out, b[j]->z_out);
    if (hi > lo) sum += hi - lo;
    if (a[i]->z_out < b[j]->z_out)
      ++i;
    else
      ++j;
  }
  return sum;
}

constexpr uint64_t kFnvBasis = 1469598103934665603ull, kFnvPrime = 1099511628211ull;
constexpr double kEpsilon = std::numeric_limits<double>::epsilon();

// The integral is nested: over y of the integral over x of the moments of
// each ray along z. Both levels are quadrature::PiecewiseIntegral over the
// pieces between the edges that Roth's binary search finds: along a row the
// edges of the footprint, across rows the y where a row's sequence of
// pieces changes (where the footprint's outline has a horizontal tangent,
// a corner or a cusp, or two edges cross). Every sample of either level is
// checked against its piece (a ray's surfaces, a row's sequence of pieces),
// so an edge the first samples stepped over is found from the samples.
class MassIntegrator {
 public:
  MassIntegrator(const MassSource& src, const MassOptions& o) : src_(src), options_(o), box_{src.lo, src.hi} {
    for (int a = 0; a < 3; ++a)
      if (!(std::isfinite(src.lo[a]) && std::isfinite(src.hi[a]) && src.lo[a] < src.hi[a]))
        throw Error("the solid's box is empty or not finite: nothing to weigh");
    if (!src.segments) throw Error("no segment source to weigh");
    center_ = box_.center();
    size_ = std::max({box_.size().x, box_.size().y, box_.size().z});
    if (src.has_exact) shift_exact(src);
    magnitude_ = size_;
    for (int a = 0; a < 3; ++a)
      magnitude_ = std::max({magnitude_, std::fabs(src.lo[a]), std::fabs(src.hi[a])});
    const int regions = static_cast<int>(src.regions.size());
    if (regions > 0) {
      layout_.regions = regions;
      for (const auto& [a, b] : src.overlap_pairs)
        if (a >= 0 && b >= 0 && a < regions && b < regions && a != b) layout_.pairs.push_back({a, b});
    }
    // The first samples must not step over a part: no wider than half the
    // narrowest one along each axis.
    const double min_x = src.feature_x > 0 ? std::min(src.feature_x, box_.size().x) : box_.size().x;
    const double min_y = src.feature_y > 0 ? std::min(src.feature_y, box_.size().y) : box_.size().y;
    pieces_x_ = std::clamp(static_cast<int>(std::ceil(2 * box_.size().x / std::max(min_x, 1e-300))), 4, 512);
    pieces_y_ = std::clamp(static_cast<int>(std::ceil(2 * box_.size().y / std::max(min_y, 1e-300))), 8, 512);
  }

  // The closed-form part's moments about the box centre (parallel axes).
  void shift_exact(const MassSource& src) {
    const Vec3 d = center_ - src.exact_about;
    std::vector<double> m = src.exact, e = src.exact_error;
    m.resize(std::max<size_t>(m.size(), kMain), 0.0);
    e.resize(m.size(), 0.0);
    exact_ = m;
    exact_error_ = e;
    for (int c = 0; c < 2; ++c) {
      exact_[c] = m[c];
      exact_error_[c] = e[c];
    }
    for (int i = 0; i < 3; ++i) {
      exact_[2 + i] = m[2 + i] - d[i] * m[1];
      exact_error_[2 + i] = e[2 + i] + std::fabs(d[i]) * e[1];
    }
    const int second[3][3] = {{5, 8, 9}, {8, 6, 10}, {9, 10, 7}};
    for (int i = 0; i < 3; ++i)
      for (int j = i; j < 3; ++j) {
        const int c = second[i][j];
        exact_[c] = m[c] - d[i] * m[2 + j] - d[j] * m[2 + i] + d[i] * d[j] * m[1];
        exact_error_[c] = e[c] + std::fabs(d[i]) * e[2 + j] + std::fabs(d[j]) * e[2 + i] +
                          std::fabs(d[i] * d[j]) * e[1];
      }
  }

  // Adds the closed-form part (if any) to a vector of the integrand's components.
  void add_exact(double* v, double* e) const {
    for (size_t c = 0; c < exact_.size() && static_cast<int>(c) < layout_.segments(); ++c) {
      v[c] += exact_[c];
      if (e) e[c] += exact_error_[c];
    }
  }

  MassProperties run() {
    start_ = std::chrono::steady_clock::now();
    const int threads = options_.threads > 0 ? options_.threads : tbb::info::default_concurrency();
    tbb::task_arena arena(threads);
    const int k = layout_.size();
    std::vector<double> value(k), error(k);
    double floor_rel = 0;
    arena.execute([&] {
      if (options_.resolution > 0) {
        fixed_grid(options_.resolution, value.data(), error.data());
        add_exact(value.data(), error.data());
      } else {
        // Scales from a coarse pass, then the adaptive integral to tolerance.
        std::vector<double> allowance(k, 0.0);
        floor_rel = coarse_scales(allowance.data());
        outer(allowance.data(), value.data(), error.data());
        add_exact(value.data(), error.data());
      }
    });
    if (options_.resolution == 0) floor_rel = rounding_floor(value);
    MassProperties r = assemble(value, error, floor_rel);
    for (const Caster& c : casters_) r.rays += c.rays;
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    return r;
  }

 private:
  // The integrand at (x, y): moments of everything inside along the ray;
  // returns what the ray sees (its signature).
  uint64_t cast(Caster& c, double x, double y, double* v) {
    const int k = layout_.size();
    std::fill(v, v + k, 0.0);
    const double dx = x - center_.x, dy = y - center_.y;
    c.segments.clear();
    c.rays += static_cast<uint64_t>(src_.segments(x, y, false, c.segments));
    if (layout_.regions > 0) {
      c.by_region.resize(layout_.regions);
      for (auto& list : c.by_region) list.clear();
    }
    uint64_t h = kFnvBasis, n = 0;
    for (const MassSegment& seg : c.segments) {
      const double len = seg.sign < 0 ? seg.z_in - seg.z_out : seg.z_out - seg.z_in, rho = seg.density;
      if (seg.sign < 0) c.signed_pieces = true;
      c.density = std::max(c.density, std::fabs(rho));
      if (seg.region >= 0) {
        if (seg.region >= layout_.regions) continue;
        if (seg.sign < 0) {  // a piece counted negatively (MassSource::exact)
          v[kMain + 2 * seg.region] -= seg.z_out - seg.z_in;
          v[kMain + 2 * seg.region + 1] -= rho * (seg.z_out - seg.z_in);
          continue;
        }
        v[kMain + 2 * seg.region] += len;
        v[kMain + 2 * seg.region + 1] += rho * len;
        c.by_region[seg.region].push_back(&seg);
        continue;
      }
      ++n;
      h = ((h ^ seg.in_id) * kFnvPrime ^ seg.out_id) * kFnvPrime;
      const double z0 = seg.z_in - center_.z, z1 = seg.z_out - center_.z;
      const double m = rho * len;
      const double z1m = 0.5 * (z0 + z1) * m;                    // ∫ρz: len·(z0 + z1)/2
      const double z2m = (z1 * z1 + z1 * z0 + z0 * z0) / 3 * m;  // ∫ρz²: no cancellation
      v[0] += len;
      v[1] += m;
      v[2] += dx * m;
      v[3] += dy * m;
      v[4] += z1m;
      v[5] += dx * dx * m;
      v[6] += dy * dy * m;
      v[7] += z2m;
      v[8] += dx * dy * m;
      v[9] += dx * z1m;
      v[10] += dy * z1m;
    }
    v[layout_.segments()] = static_cast<double>(n);
    c.most_segments = std::max(c.most_segments, static_cast<int>(n));
    for (size_t p = 0; p < layout_.pairs.size(); ++p) {
      const auto [a, b] = layout_.pairs[p];
      if (c.by_region[a].empty() || c.by_region[b].empty()) continue;
      v[kMain + 2 * layout_.regions + p] += overlap_length(c.by_region[a], c.by_region[b]);
    }
    return h ^ n;
  }

  // What a ray sees, as a number: the surfaces of the solid's pieces. Where
  // it changes between two samples, an edge of the solid's silhouette lies
  // between them and the integrand jumps or kinks there.
  uint64_t signature(Caster& c, double x, double y) {
    c.segments.clear();
    c.rays += static_cast<uint64_t>(src_.segments(x, y, true, c.segments));
    uint64_t h = kFnvBasis, n = 0;
    for (const MassSegment& seg : c.segments) {
      if (seg.region >= 0) continue;
      ++n;
      h = ((h ^ seg.in_id) * kFnvPrime ^ seg.out_id) * kFnvPrime;
    }
    return h ^ n;
  }

  uint64_t rays_so_far() const {
    uint64_t n = 0;
    for (const Caster& c : casters_) n += c.rays;
    return n;
  }

  // Between rounds of refinement: whether a budget is spent (or the user
  // interrupted). The first reason stays.
  quadrature::Stop budget() {
    if (options_.cancel && options_.cancel->load(std::memory_order_relaxed)) throw Error("interrupted");
    int why = stop_.load(std::memory_order_relaxed);
    if (why == 0 && options_.max_seconds > 0 &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count() >
            options_.max_seconds)
      why = static_cast<int>(quadrature::Stop::kTimeBudget);
    if (why == 0 && options_.max_rays > 0 && rays_so_far() > options_.max_rays)
      why = static_cast<int>(quadrature::Stop::kRayBudget);
    if (why != 0) {
      int none = 0;
      stop_.compare_exchange_strong(none, why);
    }
    return static_cast<quadrature::Stop>(why);
  }

  void note(quadrature::Stop why) {
    if (why == quadrature::Stop::kPrecisionFloor) floor_hit_.store(true, std::memory_order_relaxed);
  }

  // The pieces of the row at y between the edges of the footprint, found
  // from equally spaced samples, the corners' x near the row, and `hints`
  // (where neighbouring rows had edges and pieces).
  std::vector<quadrature::Piece> row_pieces(Caster& c, double y, const std::vector<double>& hints,
                                            std::vector<quadrature::Edge>* edges) {
    const int samples = 4 * pieces_x_;
    std::vector<double> xs(samples + 1);
    for (int i = 0; i <= samples; ++i) xs[i] = box_.lo.x + box_.size().x * i / samples;
    xs.back() = box_.hi.x;
    // Near a corner of a polyhedron's footprint the row's chord of it is
    // shorter than the sample spacing, but contains the corner's x.
    std::vector<double> extra;
    if (!corners_.empty()) {
      const double window = 8 * std::max(box_.size().x / (4 * pieces_x_), box_.size().y / (4 * pieces_y_));
      auto it = std::lower_bound(corners_.begin(), corners_.end(), Vec3{-kInf, y - window, 0},
                                 [](const Vec3& a, const Vec3& b) { return a.y < b.y; });
      for (; it != corners_.end() && it->y <= y + window; ++it) extra.push_back(it->x);
    }
    for (const double x : extra)
      if (x > box_.lo.x && x < box_.hi.x) xs.push_back(x);
    for (const double x : hints)
      if (x > box_.lo.x && x < box_.hi.x) xs.push_back(x);
    if (xs.size() > static_cast<size_t>(samples) + 1) {
      std::sort(xs.begin(), xs.end());
      xs.erase(std::unique(xs.begin(), xs.end()), xs.end());
    }
    std::vector<uint64_t> sigs(xs.size());
    for (size_t i = 0; i < xs.size(); ++i) sigs[i] = signature(c, xs[i], y);
    const quadrature::Probe probe = [&](double x) { return signature(c, x, y); };
    std::vector<quadrature::Piece> pieces = pieces_between(xs, sigs, eps_x_, probe, edges);
    // An edge found within 1e-9 of a corner's x is a face through it: exact there.
    const double near = 1e-9 * box_.size().x;
    for (const double x0 : extra)
      for (size_t p = 0; p + 1 < pieces.size(); ++p)
        if (std::fabs(pieces[p].b - x0) <= near && x0 > pieces[p].a && x0 < pieces[p + 1].b)
          pieces[p].b = pieces[p + 1].a = x0;
    return pieces;
  }

  // A row's signature: its sequence of pieces' signatures.
  static uint64_t topology(const std::vector<quadrature::Piece>& pieces) {
    uint64_t h = kFnvBasis, last = 0;
    for (const quadrature::Piece& p : pieces)
      if (p.sig != last || &p == pieces.data()) {
        h = (h ^ p.sig) * kFnvPrime;
        last = p.sig;
      }
    return h;
  }

  // Where to look in the rows near one: its pieces' ends and middles (a
  // feature that vanishes between rows shrinks towards a point inside it).
  std::vector<double> hints_of(const std::vector<quadrature::Piece>& pieces) const {
    std::vector<double> h;
    for (const quadrature::Piece& p : pieces) {
      if (p.a > box_.lo.x) h.push_back(p.a);
      h.push_back(0.5 * (p.a + p.b));
    }
    return h;
  }

  struct Row {
    double y;
    uint64_t sig;
    std::vector<double> hints;
  };

  // The integral over x of the integrand at one y, adaptive to `allowance`
  // (per unit of y, so that the outer integral's share adds up). Returns
  // the row's signature: its pieces after the first round of samples.
  // With `structure_only` (the allowance ignored) that first round is all
  // it does: what the search for the rows' edges asks.
  Row inner(Caster& c, double y, const std::vector<double>& hints, const double* allowance, double* value,
            double* error, bool structure_only = false) {
    const int k = layout_.size();
    const uint64_t rays_before = c.rays;
    std::vector<quadrature::Edge> edges;
    std::vector<quadrature::Piece> pieces = row_pieces(c, y, hints, &edges);
    std::vector<double> biggest(k, 0.0), none(k, -1.0);
    quadrature::PiecewiseIntegral integral(k, structure_only ? none.data() : allowance, 4000);
    integral.set_negligible(eps_x_, bound_.data());
    const quadrature::Stop why = integral.run(
        std::move(pieces), eps_x_,
        [&](const double* xs, int n, double* values, double* errors, uint64_t* sigs) {
          for (int i = 0; i < n; ++i) {
            double* v = values + static_cast<size_t>(i) * k;
            sigs[i] = cast(c, xs[i], y, v);
            for (int q = 0; q < k; ++q) biggest[q] = std::max(biggest[q], std::fabs(v[q]));
            std::fill(errors + static_cast<size_t>(i) * k, errors + static_cast<size_t>(i + 1) * k, 0.0);
          }
        },
        [&](double x) { return signature(c, x, y); }, [&] { return budget(); }, value, error);
    Row row{y, topology(integral.first_pieces()), hints_of(integral.first_pieces())};
    if (structure_only) {
      return row;
    }
    note(why);
    // Where an edge lies within its bracket is not known: the integrand
    // may take either side's value there.
    for (const quadrature::Edge& e : edges)
      for (int q = 0; q < k; ++q) error[q] += (e.hi - e.lo) * biggest[q];
    report(c.rays - rays_before);
    return row;
  }

  Row row_structure(Caster& c, double y, const std::vector<double>& hints) {
    const int k = layout_.size();
    std::vector<double> v(k), e(k);
    return inner(c, y, hints, nullptr, v.data(), e.data(), true);
  }

  // Where `row`'s pieces would be at y, carried on from `before` (a row of
  // the same structure farther away) in proportion: exact for straight
  // edges and for the chords' middles of an ellipse, close for any smooth
  // outline. Nothing when the two rows do not pair up.
  static void extrapolate(const Row* before, const Row& row, double y, std::vector<double>& out) {
    if (!before || before->hints.size() != row.hints.size() || before->y == row.y) return;
    const double t = (y - row.y) / (row.y - before->y);
    for (size_t i = 0; i < row.hints.size(); ++i)
      out.push_back(row.hints[i] + t * (row.hints[i] - before->hints[i]));
  }

  // Roth's binary search across rows: narrows [lo, hi] (rows of different
  // structure) down to eps. Each row between is sampled where both ends
  // had their edges and pieces, and where those would be, carried on from
  // the rows before them (lo_before, hi_before: the same structure as lo,
  // hi, farther out), so that a feature shrinking to nothing at the edge is
  // followed there even as it drifts sideways.
  void find_row_edges(const Row& lo, const Row& hi, const Row* lo_before, const Row* hi_before, double eps,
                      std::vector<std::pair<Row, Row>>& out) {
    const double mid = 0.5 * (lo.y + hi.y);
    if (hi.y - lo.y <= eps || !(mid > lo.y && mid < hi.y)) {
      out.push_back({lo, hi});
      return;
    }
    std::vector<double> hints = lo.hints;
    hints.insert(hints.end(), hi.hints.begin(), hi.hints.end());
    extrapolate(lo_before, lo, mid, hints);
    extrapolate(hi_before, hi, mid, hints);
    const Row m = row_structure(casters_.local(), mid, hints);
    if (m.sig != lo.sig) find_row_edges(lo, m, lo_before, m.sig == hi.sig ? &hi : nullptr, eps, out);
    if (m.sig != hi.sig) find_row_edges(m, hi, m.sig == lo.sig ? &lo : nullptr, hi_before, eps, out);
  }

  void outer(const double* allowance, double* value, double* error) {
    const int k = layout_.size();
    // The inner integrals get a tenth of the allowance, spread over y.
    std::vector<double> inner_allowance(k);
    for (int c = 0; c < k; ++c)
      inner_allowance[c] = allowance[c] < 0 ? -1 : 0.1 * allowance[c] / box_.size().y;
    corners_ = corners();
    // How closely to locate edges: a bracket costs its width times the
    // largest integrand (the ray's length through the box, the row's
    // width times that) in the error; a thousandth of the allowance each,
    // and no closer than 1e-13 of the line.
    eps_x_ = std::max(1e-13 * box_.size().x, 1e-3 * inner_allowance[0] / box_.size().z);
    // A bound on each component of a ray's integrand: the box's height
    // times the densest material seen times the moment's lever arms.
    const double half = 0.5 * std::sqrt(dot(box_.size(), box_.size()));
    const double l = box_.size().z * std::max(density_, 1e-300) * overlap_;
    bound_.assign(k, 0);
    bound_[0] = box_.size().z * overlap_;
    bound_[1] = l;
    for (int c = 2; c <= 4; ++c) bound_[c] = l * half;
    for (int c = 5; c <= 10; ++c) bound_[c] = l * half * half;
    for (int c = kMain; c < layout_.segments(); ++c) bound_[c] = l + box_.size().z;
    eps_y_ = std::max(1e-13 * box_.size().y, 1e-3 * allowance[0] / (box_.size().x * box_.size().z));
    // Rows equally spaced, and a row through every corner: the rows'
    // integral kinks where a polyhedron's corner lies (a rotated block's
    // footprint narrows there), which the rays along z do not see as a change.
    const int samples = 4 * pieces_y_;
    std::vector<double> ys(samples + 1);
    for (int i = 0; i <= samples; ++i) ys[i] = box_.lo.y + box_.size().y * i / samples;
    ys.back() = box_.hi.y;
    for (const Vec3& q : corners_) ys.push_back(q.y);
    std::sort(ys.begin(), ys.end());
    ys.erase(std::unique(ys.begin(), ys.end()), ys.end());
    const int n_rows = static_cast<int>(ys.size());
    std::vector<Row> rows(n_rows);
    tbb::parallel_for(0, n_rows, [&](int i) { rows[i] = row_structure(casters_.local(), ys[i], {}); });
    // A piece narrower than the samples' spacing (near the end of the
    // footprint, where a chord shrinks to a point) is missed by a row on
    // its own: a row next to one of another structure is sampled again
    // where its neighbours had pieces, and where those would be, carried on
    // from the rows beyond, until nothing changes.
    for (int pass = 0; pass < 16; ++pass) {
      const std::vector<Row> before = rows;
      std::atomic<bool> changed{false};
      tbb::parallel_for(0, n_rows, [&](int i) {
        const bool left = i > 0 && before[i - 1].sig != before[i].sig;
        const bool right = i + 1 < n_rows && before[i + 1].sig != before[i].sig;
        if (!left && !right) return;
        std::vector<double> hints = before[i].hints;
        if (i > 0) {
          hints.insert(hints.end(), before[i - 1].hints.begin(), before[i - 1].hints.end());
          if (i > 1 && before[i - 2].sig == before[i - 1].sig)
            extrapolate(&before[i - 2], before[i - 1], ys[i], hints);
        }
        if (i + 1 < n_rows) {
          hints.insert(hints.end(), before[i + 1].hints.begin(), before[i + 1].hints.end());
          if (i + 2 < n_rows && before[i + 2].sig == before[i + 1].sig)
            extrapolate(&before[i + 2], before[i + 1], ys[i], hints);
        }
        Row again = row_structure(casters_.local(), ys[i], hints);
        if (again.sig != before[i].sig) {
          rows[i] = std::move(again);
          changed = true;
        }
      });
      if (!changed) break;
    }
    // The edges between rows of different structure, each pair searched on its own.
    const double eps = eps_y_;
    std::vector<std::vector<std::pair<Row, Row>>> found(n_rows);
    tbb::parallel_for(0, n_rows - 1, [&](int i) {
      if (rows[i].sig == rows[i + 1].sig) return;
      const Row* before = i > 0 && rows[i - 1].sig == rows[i].sig ? &rows[i - 1] : nullptr;
      const Row* after = i + 2 < n_rows && rows[i + 2].sig == rows[i + 1].sig ? &rows[i + 2] : nullptr;
      find_row_edges(rows[i], rows[i + 1], before, after, eps, found[i]);
    });
    // The pieces between them, each with the rows known in it: the rows at
    // its two ends (within eps of its edges) and the sample rows inside.
    struct Hinted {
      quadrature::Piece piece;
      std::vector<const Row*> rows;  // by y
    };
    std::vector<Hinted> table;
    std::vector<quadrature::Edge> edges;
    {
      double at = box_.lo.y;
      std::vector<const Row*> known{&rows[0]};
      auto close = [&](double b, const Row& right) {
        if (right.y != known.back()->y) known.push_back(&right);
        if (b > at) table.push_back({{at, b, known.front()->sig}, known});
        at = b;
      };
      for (int i = 0; i < n_rows; ++i) {
        if (i > 0 && rows[i].sig == known.back()->sig && rows[i].y > known.back()->y)
          known.push_back(&rows[i]);
        for (const auto& [lo, hi] : found[i]) {
          close(0.5 * (lo.y + hi.y), lo);
          known = {&hi};
          edges.push_back({lo.y, hi.y, lo.sig, hi.sig});
        }
      }
      close(box_.hi.y, rows.back());
    }
    // Where a row at y should look: the known rows' pieces on either side,
    // and, where those rows have as many pieces, their ends and middles
    // moved in proportion to y (exact for a polygon's edges, and close to
    // a curved outline's), so that a piece that narrows towards an end of
    // the y piece is still sampled.
    auto hints_at = [&](double y) {
      auto it = std::upper_bound(table.begin(), table.end(), y,
                                 [](double v, const Hinted& h) { return v < h.piece.a; });
      const Hinted& h = *(it == table.begin() ? it : it - 1);
      auto r = std::upper_bound(h.rows.begin(), h.rows.end(), y,
                                [](double v, const Row* row) { return v < row->y; });
      const Row* lo = r == h.rows.begin() ? *r : *(r - 1);
      const Row* hi = r == h.rows.end() ? *(r - 1) : *r;
      std::vector<double> out = lo->hints;
      out.insert(out.end(), hi->hints.begin(), hi->hints.end());
      if (lo != hi && lo->hints.size() == hi->hints.size()) {
        const double t = (y - lo->y) / (hi->y - lo->y);
        for (size_t i = 0; i < lo->hints.size(); ++i)
          out.push_back(lo->hints[i] + t * (hi->hints[i] - lo->hints[i]));
      }
      std::sort(out.begin(), out.end());
      out.erase(std::unique(out.begin(), out.end()), out.end());
      return out;
    };
    std::vector<quadrature::Piece> pieces;
    pieces.reserve(table.size());
    for (const Hinted& h : table) pieces.push_back(h.piece);
    // A corner's y is a breakpoint: an edge found within 1e-9 of it is that
    // corner's face, and the corner's exact y replaces it (no sliver between).
    const double near = 1e-9 * box_.size().y;
    for (const Vec3& q : corners_) {
      auto it =
          std::find_if(pieces.begin(), pieces.end(), [&](const quadrature::Piece& p) { return q.y < p.b; });
      if (it == pieces.end()) continue;
      if (it->b - q.y <= near && it + 1 != pieces.end()) {
        it->b = (it + 1)->a = q.y;
      } else if (q.y - it->a <= near && it != pieces.begin()) {
        it->a = (it - 1)->b = q.y;
      } else if (q.y > it->a) {
        const quadrature::Piece right{q.y, it->b, it->sig};
        it->b = q.y;
        pieces.insert(it + 1, right);
      }
    }
    std::vector<double> biggest(k, 0.0);
    quadrature::PiecewiseIntegral integral(k, allowance, 1 << 20);
    std::vector<double> row_bound(k);
    for (int c = 0; c < k; ++c) row_bound[c] = bound_[c] * box_.size().x;
    integral.set_negligible(eps_y_, row_bound.data());
    const quadrature::Stop why = integral.run(
        std::move(pieces), eps,
        [&](const double* ys_, int n, double* values, double* errors, uint64_t* row_sigs) {
          tbb::parallel_for(0, n, [&](int i) {
            row_sigs[i] = inner(casters_.local(), ys_[i], hints_at(ys_[i]), inner_allowance.data(),
                                values + static_cast<size_t>(i) * k, errors + static_cast<size_t>(i) * k)
                              .sig;
          });
          for (int i = 0; i < n; ++i)
            for (int q = 0; q < k; ++q)
              biggest[q] = std::max(biggest[q], std::fabs(values[static_cast<size_t>(i) * k + q]));
        },
        [&](double y) { return row_structure(casters_.local(), y, hints_at(y)).sig; },
        [&] { return budget(); }, value, error);
    note(why);
    for (const quadrature::Edge& e : edges)
      for (int q = 0; q < k; ++q) error[q] += (e.hi - e.lo) * biggest[q];
  }

  // The source's corners strictly within the box, by y; none when there are
  // more than kMaxCorners (a fine mesh: its facets are small next to the
  // sample spacing anyway).
  static constexpr size_t kMaxCorners = 4096;
  std::vector<Vec3> corners() const {
    std::vector<Vec3> ys;
    for (const Vec3& q : src_.corners)
      if (q.y > box_.lo.y && q.y < box_.hi.y && q.x > box_.lo.x && q.x < box_.hi.x) ys.push_back(q);
    if (ys.size() > kMaxCorners) return {};
    std::sort(ys.begin(), ys.end(), [](const Vec3& a, const Vec3& b) { return a.y < b.y; });
    return ys;
  }

  // The relative error that rounding alone leaves, whatever the
  // quadrature does: every segment's ends carry a few units in the last
  // place of the coordinates' magnitude (the ray's origin moved into a
  // primitive's frame and back), and every sample's x and y as much.
  double rounding_floor(const std::vector<double>& v) const {
    const double vol = std::max(std::fabs(v[0]), 1e-300);
    const double segments = std::fabs(v[layout_.segments()]);  // ∫ (segments per ray) dx dy
    return 4 * kEpsilon * magnitude_ * segments / vol + 4 * kEpsilon * magnitude_ / size_ + 64 * kEpsilon;
  }

  // The scale of each figure (volume and mass: themselves; first moments:
  // mass × size; second moments: mass × size²).
  std::vector<double> scales(const std::vector<double>& v) const {
    const int k = layout_.size();
    std::vector<double> s(k, 0.0);
    const double vol = std::max(std::fabs(v[0]), 1e-300), mass = std::max(std::fabs(v[1]), 1e-300);
    s[0] = vol;
    s[1] = mass;
    for (int c = 2; c <= 4; ++c) s[c] = mass * size_;
    for (int c = 5; c <= 10; ++c) s[c] = mass * size_ * size_;
    // Regions and overlaps: each to the tolerance of the whole.
    for (int c = kMain; c < layout_.segments(); ++c)
      s[c] = (c - kMain) % 2 == 1 && c < kMain + 2 * layout_.regions ? mass : vol;
    return s;
  }

  // A first look at the sizes of things: one Gauss–Kronrod cell per initial
  // piece, no refinement. The allowance of each figure is what the
  // tolerance leaves once the rounding floor is taken off (no less than
  // the floor itself: below it, refining gains nothing), with a tenth kept
  // for the edges' brackets. Returns the floor.
  double coarse_scales(double* allowance) {
    const int k = layout_.size();
    std::vector<double> v(k), e(k);
    fixed_grid(std::max(pieces_x_, pieces_y_) / 2 + 1, v.data(), e.data());
    add_exact(v.data(), nullptr);
    const double floor = rounding_floor(v);
    const std::vector<double> s = scales(v);
    for (const Caster& c : casters_) {
      density_ = std::max(density_, c.density);
      // Signed pieces from a common base may overlap: a ray's integrand is
      // bounded by their number times the box's height.
      if (c.signed_pieces) overlap_ = std::max(overlap_, 2.0 * std::max(c.most_segments, 1));
    }
    for (int c = 0; c < layout_.segments(); ++c)
      allowance[c] = 0.9 * std::max(options_.tolerance - floor, floor) * s[c];
    allowance[layout_.segments()] = -1;  // counted, not refined for
    return floor;
  }

  // N x N cells, each with the 15 x 15 tensor Gauss–Kronrod rule; the error
  // is the tensor rule's |K − G| in each direction.
  void fixed_grid(int n, double* value, double* error) {
    const int k = layout_.size();
    const double hx = box_.size().x / n, hy = box_.size().y / n;
    std::vector<double> rows(static_cast<size_t>(n) * 15 * 2 * k);
    // For each row of cells and each of its 15 y nodes: the x integral over
    // the whole row (cells side by side), with its error.
    tbb::parallel_for(0, n * 15, [&](int job) {
      const int row = job / 15, node = job % 15;
      double ys[15];
      gk_nodes(box_.lo.y + row * hy, box_.lo.y + (row + 1) * hy, ys);
      Caster& c = casters_.local();
      std::vector<double> f(15 * k), zero(15 * k, 0.0), cv(k), ce(k);
      std::vector<quadrature::Sum> sv(k), se(k);
      for (int col = 0; col < n; ++col) {
        double xs[15];
        const double x0 = box_.lo.x + col * hx;
        gk_nodes(x0, x0 + hx, xs);
        for (int i = 0; i < 15; ++i) cast(c, xs[i], ys[node], &f[static_cast<size_t>(i) * k]);
        gk_combine(x0, x0 + hx, k, f.data(), zero.data(), cv.data(), ce.data());
        for (int q = 0; q < k; ++q) {
          sv[q].add(cv[q]);
          se[q].add(ce[q]);
        }
      }
      double* out_v = &rows[(static_cast<size_t>(job) * 2) * k];
      for (int q = 0; q < k; ++q) {
        out_v[q] = sv[q].value();
        out_v[k + q] = se[q].value();
      }
    });
    std::vector<double> f(15 * k), fe(15 * k), cv(k), ce(k);
    std::vector<quadrature::Sum> sv(k), se(k);
    for (int row = 0; row < n; ++row) {
      for (int node = 0; node < 15; ++node) {
        const double* src = &rows[(static_cast<size_t>(row * 15 + node) * 2) * k];
        std::copy(src, src + k, &f[static_cast<size_t>(node) * k]);
        std::copy(src + k, src + 2 * k, &fe[static_cast<size_t>(node) * k]);
      }
      gk_combine(box_.lo.y + row * hy, box_.lo.y + (row + 1) * hy, k, f.data(), fe.data(), cv.data(),
                 ce.data());
      for (int q = 0; q < k; ++q) {
        sv[q].add(cv[q]);
        se[q].add(ce[q]);
      }
    }
    for (int q = 0; q < k; ++q) {
      value[q] = sv[q].value();
      error[q] = se[q].value();
    }
  }

  void report(uint64_t rays) {
    if (!options_.progress) return;
    done_ += rays;
    std::unique_lock lock(progress_mutex_, std::try_to_lock);
    // The total is not known in advance: show progress towards a typical count.
    if (lock.owns_lock()) options_.progress(std::min(0.99, done_ / (done_ + 2e6)));
  }

  MassProperties assemble(const std::vector<double>& v, const std::vector<double>& e, double floor_rel) const;

  const MassSource& src_;
  const MassOptions& options_;
  Box box_;
  Vec3 center_;
  double size_ = 0, magnitude_ = 0;
  Layout layout_;
  std::vector<Vec3> corners_;  // corners(), set by outer()
  int pieces_x_ = 4, pieces_y_ = 8;
  double eps_x_ = 0, eps_y_ = 0;  // set by outer()
  std::vector<double> bound_;     // set by outer()
  double density_ = 1;            // the largest density seen by coarse_scales()
  double overlap_ = 1;            // how many signed pieces may overlap on a ray (coarse_scales())
  std::vector<double> exact_, exact_error_;  // MassSource::exact about the box centre
  tbb::enumerable_thread_specific<Caster> casters_;
  std::chrono::steady_clock::time_point start_;
  std::atomic<int> stop_{0};
  std::atomic<bool> floor_hit_{false};
  std::atomic<double> done_{0};
  std::mutex progress_mutex_;
};

// Eigen-decomposition of a symmetric 3x3 matrix by cyclic Jacobi rotations
// (Golub & Van Loan, Matrix Computations, 8.4): eigenvalues ascending, the
// eigenvectors as unit columns.
void symmetric_eigen(Matrix3 a, std::array<double, 3>& values, std::array<Vec3, 3>& vectors) {
  Matrix3 v{{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
  for (int sweep = 0; sweep < 50; ++sweep) {
    const double off = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
    const double diag = a[0][0] * a[0][0] + a[1][1] * a[1][1] + a[2][2] * a[2][2];
    if (off <= 1e-30 * diag || off == 0) break;
    for (int p = 0; p < 2; ++p) {
      for (int q = p + 1; q < 3; ++q) {
        if (a[p][q] == 0) continue;
        const double theta = (a[q][q] - a[p][p]) / (2 * a[p][q]);
        const double t = (theta >= 0 ? 1 : -1) / (std::fabs(theta) + std::sqrt(theta * theta + 1));
        const double c = 1 / std::sqrt(t * t + 1), s = t * c;
        for (int r = 0; r < 3; ++r) {  // A ← A·J
          const double arp = a[r][p], arq = a[r][q];
          a[r][p] = c * arp - s * arq;
          a[r][q] = s * arp + c * arq;
        }
        for (int r = 0; r < 3; ++r) {  // A ← Jᵀ·A
          const double apr = a[p][r], aqr = a[q][r];
          a[p][r] = c * apr - s * aqr;
          a[q][r] = s * apr + c * aqr;
        }
        for (int r = 0; r < 3; ++r) {
          const double vrp = v[r][p], vrq = v[r][q];
          v[r][p] = c * vrp - s * vrq;
          v[r][q] = s * vrp + c * vrq;
        }
      }
    }
  }
  std::array<int, 3> order{0, 1, 2};
  std::sort(order.begin(), order.end(), [&](int i, int j) { return a[i][i] < a[j][j]; });
  for (int i = 0; i < 3; ++i) {
    values[i] = a[order[i]][order[i]];
    vectors[i] = normalize(Vec3{v[0][order[i]], v[1][order[i]], v[2][order[i]]});
  }
}

// Inertia tensor from second moments S[i][j] = ∫ρ x_i x_j.
Matrix3 inertia_from_moments(const Matrix3& s) {
  const double tr = s[0][0] + s[1][1] + s[2][2];
  Matrix3 i{};
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) i[a][b] = (a == b ? tr : 0) - s[a][b];
  return i;
}

MassProperties MassIntegrator::assemble(const std::vector<double>& v, const std::vector<double>& err,
                                        double floor_rel) const {
  // What rounding leaves is part of every figure's error.
  const std::vector<double> scale = scales(v);
  std::vector<double> e = err;
  if (options_.resolution == 0)
    for (int c = 0; c < layout_.segments(); ++c) e[c] += floor_rel * scale[c];
  MassProperties r;
  r.volume = {v[0], e[0]};
  r.mass = {v[1], e[1]};
  const double m = v[1];
  const Vec3 d = m != 0 ? Vec3{v[2] / m, v[3] / m, v[4] / m} : Vec3{};  // centroid relative to the box centre
  for (int i = 0; i < 3; ++i) {
    r.centroid[i].value = center_[i] + d[i];
    r.centroid[i].error = m != 0 ? e[2 + i] / std::fabs(m) + std::fabs(d[i]) * e[1] / std::fabs(m) : 0;
  }
  // Second moments about the box centre, then about the centroid and the origin.
  const Matrix3 s_box{{{v[5], v[8], v[9]}, {v[8], v[6], v[10]}, {v[9], v[10], v[7]}}};
  Matrix3 s_centroid{}, s_origin{};
  const Vec3 first{v[2], v[3], v[4]};
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) {
      s_centroid[a][b] = s_box[a][b] - m * d[a] * d[b];
      s_origin[a][b] =
          s_box[a][b] + center_[a] * first[b] + center_[b] * first[a] + m * center_[a] * center_[b];
    }
  r.inertia_centroid = inertia_from_moments(s_centroid);
  r.inertia_origin = inertia_from_moments(s_origin);
  symmetric_eigen(r.inertia_centroid, r.principal_moments, r.principal_axes);
  for (int g = 0; g < layout_.regions; ++g)
    r.regions.push_back({src_.regions[g],
                         {v[kMain + 2 * g], e[kMain + 2 * g]},
                         {v[kMain + 2 * g + 1], e[kMain + 2 * g + 1]}});
  if (options_.resolution == 0) {
    // The largest error against its figure's scale: the volume, the mass,
    // the model's size for the centroid, mass × size² for the inertia.
    double reached = std::max(e[0] / scale[0], e[1] / scale[1]);
    for (int i = 0; i < 3; ++i) reached = std::max(reached, r.centroid[i].error / size_);
    for (int c = 5; c < layout_.segments(); ++c) reached = std::max(reached, e[c] / scale[c]);
    r.adaptive = true;
    r.tolerance = options_.tolerance;
    r.tolerance_reached = reached;
    r.converged = reached <= options_.tolerance;
    if (!r.converged) {
      const auto why = static_cast<quadrature::Stop>(stop_.load());
      r.reason = why == quadrature::Stop::kRayBudget    ? "ray_budget"
                 : why == quadrature::Stop::kTimeBudget ? "time_budget"
                                                        : "precision_floor";
    }
  }
  for (size_t p = 0; p < layout_.pairs.size(); ++p) {
    const double vol = v[kMain + 2 * layout_.regions + p];
    // Below the error of the volume itself, an overlap is not resolved.
    if (vol > e[0] + 1e-12 * std::fabs(v[0]))
      r.overlaps.push_back(
          {src_.regions[layout_.pairs[p].first], src_.regions[layout_.pairs[p].second], vol});
  }
  return r;
}

// The scene's solid as a MassSource: its CSG tree's spans along z.
class SceneSource {
 public:
  SceneSource(const Scene::Impl& s, const MassOptions& options) : s_(s) {
    // Surfaces first: they are outside the solid's tree and bounds.
    if (s.stats.open_edges > 0)
      throw Error(
          fmt::format("the scene has open surfaces ({} open edges: an open polyhedron or mesh, or NFF "
                      "polygons): their inside is undefined, so they cannot be weighed",
                      s.stats.open_edges));
    if (!s.tree.surfaces.empty())
      throw Error(
          "the scene has surfaces (polyhedron(surface = true), NFF polygons), which have no inside to "
          "weigh");
    if (s.bounds.empty || s.tree.nodes.empty()) throw Error("the scene has no solid to weigh");
    if (!s.bounds.bounded)
      throw Error(
          "the solid is unbounded (a half-space reaches infinity): mass properties need a bounded solid");
    // OpenSCAD's background objects ('%') are drawn, not weighed: they
    // count as empty, like the primitives outside a region.
    for (size_t p = 0; p < s.primitive_info.size(); ++p)
      if (s.primitive_info[p].background) {
        solid_.assign(s.tree.primitives.size(), 1);
        for (size_t q = 0; q < s.primitive_info.size(); ++q)
          solid_[q] = s.primitive_info[q].background ? 0 : 1;
        break;
      }
    source_.lo = s.bounds.lo;
    source_.hi = s.bounds.hi;
    const Box box{s.bounds.lo, s.bounds.hi};
    z_start_ = box.lo.z - 0.01 * (box.size().z + std::max({box.size().x, box.size().y, box.size().z}));
    // Regions: masks over the primitives, and the pairs that may overlap.
    const int regions = static_cast<int>(s.regions.size());
    if (regions > 1 && regions <= 64) {
      source_.regions = s.regions;
      masks_.assign(regions, std::vector<uint8_t>(s.tree.primitives.size(), 0));
      std::vector<Box> rbox(regions);
      for (size_t p = 0; p < s.tree.primitives.size(); ++p) {
        if (s.primitive_info[p].background) continue;
        const int r = s.primitive_info[p].region;
        masks_[r][p] = 1;
        rbox[r].extend(s.tree.primitives[p].world_box);
      }
      for (int a = 0; a < regions; ++a)
        for (int b = a + 1; b < regions; ++b)
          if (!intersect(rbox[a], rbox[b]).empty()) source_.overlap_pairs.push_back({a, b});
    }
    double min_x = box.size().x, min_y = box.size().y;
    for (const Primitive& p : s.tree.primitives) {
      if (!p.world_box.bounded()) continue;
      min_x = std::min(min_x, p.world_box.size().x);
      min_y = std::min(min_y, p.world_box.size().y);
    }
    source_.feature_x = min_x;
    source_.feature_y = min_y;
    exact_planar_faces(options);
    // The corners of blocks and meshes, while they are few (only those
    // whose faces the rays see).
    for (size_t p = 0; p < s.tree.primitives.size(); ++p) {
      const Primitive& prim = s.tree.primitives[p];
      if (!exact_.empty() && std::all_of(exact_[p].begin(), exact_[p].end(), [](uint8_t e) { return e != 0; }))
        continue;
      auto add = [&](const Vec3& local) { source_.corners.push_back(prim.xf.world_from_local.point(local)); };
      if (prim.type == PrimitiveType::kBlock) {
        for (int c = 0; c < 8; ++c)
          add({c & 1 ? prim.local_box.hi.x : prim.local_box.lo.x,
               c & 2 ? prim.local_box.hi.y : prim.local_box.lo.y,
               c & 4 ? prim.local_box.hi.z : prim.local_box.lo.z});
      } else if (prim.type == PrimitiveType::kMesh) {
        const auto& vertices = s.tree.meshes[prim.mesh].vertices();
        if (vertices.size() > 4096) continue;
        for (const Vec3& v : vertices) add(v);
      }
    }
    source_.segments = [this](double x, double y, bool solid_only, std::vector<MassSegment>& out) {
      return segments(x, y, solid_only, out);
    };
  }

  const MassSource& source() const { return source_; }

 private:
  // Where every solid primitive has the same density and no region has
  // figures of its own: the planar faces whose share has a closed form
  // (analysis/planar_faces.hpp), which the rays then leave out.
  void exact_planar_faces(const MassOptions& options) {
    if (!options.exact_planar_faces || !source_.overlap_pairs.empty()) return;
    const auto& prims = s_.tree.primitives;
    double rho = 0;
    bool first = true, planar = false;
    for (size_t p = 0; p < prims.size(); ++p) {
      if (!solid_.empty() && solid_[p] == 0) continue;
      const double d = s_.materials[prims[p].material].density;
      if (!first && d != rho) return;
      rho = d;
      first = false;
      planar |= prims[p].type == PrimitiveType::kBlock || prims[p].type == PrimitiveType::kMesh;
    }
    if (!planar) return;
    const Vec3 about = Box{source_.lo, source_.hi}.center();
    const int threads = options.threads > 0 ? options.threads : tbb::info::default_concurrency();
    planar::ExactFaces faces;
    std::vector<planar::ExactFaces> regions(masks_.size());
    tbb::task_arena(threads).execute([&] {
      faces = planar::exact_faces(s_, solid_, rho, z_start_, about);
      // Each region's own solid, when no two overlap: its faces as its
      // solid alone has them.
      for (size_t r = 0; r < masks_.size() && faces.exact_faces > 0; ++r)
        regions[r] = planar::exact_faces(s_, masks_[r], rho, z_start_, about);
    });
    if (faces.exact_faces == 0) return;
    exact_ = std::move(faces.exact);
    polygon_ = std::move(faces.signature);
    source_.has_exact = true;
    source_.exact_about = about;
    source_.exact.assign(faces.value.begin(), faces.value.end());
    source_.exact_error.assign(faces.error.begin(), faces.error.end());
    for (planar::ExactFaces& r : regions) {
      region_exact_.push_back(std::move(r.exact));
      for (int c = 0; c < 2; ++c) {
        source_.exact.push_back(r.value[c]);
        source_.exact_error.push_back(r.error[c]);
      }
    }
  }

  // A crossing's name in the rays' signatures: a flat polygon's triangles
  // by the polygon (the integrand is smooth across their common edges).
  uint64_t polygon_id(const SurfaceRef& r) const {
    if (r.is_surface() && r.primitive < polygon_.size() && r.face < polygon_[r.primitive].size() &&
        polygon_[r.primitive][r.face] != 0)
      return uint64_t{r.primitive} << 32 | (uint64_t{1} << 31) | (polygon_[r.primitive][r.face] - 1);
    return id(r);
  }

  static bool exact_in(const std::vector<std::vector<uint8_t>>& table, const SurfaceRef& r) {
    return r.is_surface() && r.primitive < table.size() && r.face < table[r.primitive].size() &&
           table[r.primitive][r.face] != 0;
  }
  bool exact(const SurfaceRef& r) const { return exact_in(exact_, r); }

  struct Caster {
    CsgEvaluator eval;
    SpanList spans;
  };

  double density(const Span& span) const {
    const SurfaceRef& ref = span.in.is_surface() ? span.in : span.out;
    return ref.is_surface() ? s_.materials[s_.tree.primitives[ref.primitive].material].density : 1;
  }

  static uint64_t id(const SurfaceRef& r) { return uint64_t{r.primitive} << 32 | r.face; }

  int segments(double x, double y, bool solid_only, std::vector<MassSegment>& out) {
    Caster& c = casters_.local();
    const RayD ray{{x, y, z_start_}, {0, 0, 1}, 0, kInf};
    if (solid_.empty())
      c.eval.all_spans(s_.tree, ray, c.spans);
    else
      c.eval.all_spans(s_.tree, ray, solid_, c.spans);
    if (!exact_.empty()) {
      // Only the crossings of faces without a closed form, each as the
      // piece from z_start_ up to it: + under an exit, − under an entry.
      for (const Span& span : c.spans) {
        if (!exact(span.in))
          out.push_back({z_start_, z_start_ + span.t_in, density(span), -1, polygon_id(span.in), 1, -1});
        if (!exact(span.out))
          out.push_back({z_start_, z_start_ + span.t_out, density(span), -1, polygon_id(span.out), 2, 1});
      }
      if (solid_only || masks_.empty()) return 1;
      for (size_t r = 0; r < masks_.size(); ++r) {
        c.eval.all_spans(s_.tree, ray, masks_[r], c.spans);
        const int g = static_cast<int>(r);
        for (const Span& span : c.spans) {
          if (!exact_in(region_exact_[r], span.in))
            out.push_back({z_start_, z_start_ + span.t_in, density(span), g, polygon_id(span.in), 1, -1});
          if (!exact_in(region_exact_[r], span.out))
            out.push_back({z_start_, z_start_ + span.t_out, density(span), g, polygon_id(span.out), 2, 1});
        }
      }
      return 1 + static_cast<int>(masks_.size());
    }
    for (const Span& span : c.spans)
      out.push_back(
          {z_start_ + span.t_in, z_start_ + span.t_out, density(span), -1, id(span.in), id(span.out)});
    if (solid_only || masks_.empty()) return 1;
    for (size_t r = 0; r < masks_.size(); ++r) {
      c.eval.all_spans(s_.tree, ray, masks_[r], c.spans);
      for (const Span& span : c.spans)
        out.push_back({z_start_ + span.t_in, z_start_ + span.t_out, density(span), static_cast<int>(r),
                       id(span.in), id(span.out)});
    }
    return 1 + static_cast<int>(masks_.size());
  }

  const Scene::Impl& s_;
  MassSource source_;
  double z_start_ = 0;
  std::vector<std::vector<uint8_t>> masks_;
  std::vector<uint8_t> solid_;  // empty, or 0 for the background primitives the solid leaves out
  std::vector<std::vector<uint8_t>> exact_;  // per primitive and face: integrated in closed form
  std::vector<std::vector<uint32_t>> polygon_;  // per primitive and triangle: its flat polygon + 1, or 0
  std::vector<std::vector<std::vector<uint8_t>>> region_exact_;  // exact_ for each region's own solid
  tbb::enumerable_thread_specific<Caster> casters_;
};

void check_options(const MassOptions& options) {
  if (options.resolution < 0 || options.resolution > 100000)
    throw Error("resolution must be between 1 and 100000");
  if (options.resolution == 0 && !(options.tolerance >= 1e-12 && options.tolerance < 1))
    throw Error("tolerance must be between 1e-12 and 1");
}

}  // namespace

MassProperties mass_properties(const MassSource& source, const MassOptions& options) {
  check_options(options);
  MassIntegrator integrator(source, options);
  return integrator.run();
}

MassProperties mass_properties(const Scene& scene, const MassOptions& options) {
  check_options(options);
  const SceneSource source(scene.impl(), options);
  MassProperties r = mass_properties(source.source(), options);
  if (r.regions.empty() && scene.impl().regions.size() == 1)
    r.regions.push_back({scene.impl().regions[0], r.volume, r.mass});
  return r;
}

}  // namespace raycast
