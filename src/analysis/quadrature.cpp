// See quadrature.hpp.
#include "analysis/quadrature.hpp"

#include <algorithm>
#include <numbers>

namespace raycast::quadrature {

namespace {

// Node j of the rule on [u0, u1]: 2j and 2j + 1 are the pair ±kXgk[j], 14 the centre.
double node(double u0, double u1, int j) {
  const double c = 0.5 * (u0 + u1), h = 0.5 * (u1 - u0);
  if (j == 14) return c;
  return j % 2 == 0 ? c - h * kXgk[j / 2] : c + h * kXgk[j / 2];
}

constexpr int kMaxRepairs = 64;

}  // namespace

void find_edges(double lo, uint64_t s_lo, double hi, uint64_t s_hi, double eps, const Probe& probe,
                std::vector<Edge>& out) {
  const double mid = 0.5 * (lo + hi);
  if (hi - lo <= eps || !(mid > lo && mid < hi)) {
    out.push_back({lo, hi, s_lo, s_hi});
    return;
  }
  const uint64_t s_mid = probe(mid);
  if (s_mid != s_lo) find_edges(lo, s_lo, mid, s_mid, eps, probe, out);
  if (s_mid != s_hi) find_edges(mid, s_mid, hi, s_hi, eps, probe, out);
}

std::vector<Piece> pieces_between(const std::vector<double>& xs, const std::vector<uint64_t>& sigs,
                                  double eps, const Probe& probe, std::vector<Edge>* edges) {
  std::vector<Edge> found;
  for (size_t i = 0; i + 1 < xs.size(); ++i)
    if (sigs[i] != sigs[i + 1]) find_edges(xs[i], sigs[i], xs[i + 1], sigs[i + 1], eps, probe, found);
  std::vector<Piece> pieces;
  double at = xs.front();
  uint64_t sig = sigs.front();
  for (const Edge& e : found) {
    const double cut = 0.5 * (e.lo + e.hi);
    if (cut > at) {
      pieces.push_back({at, cut, sig});
      at = cut;
    }
    sig = e.right;
  }
  if (xs.back() > at) pieces.push_back({at, xs.back(), sig});
  if (edges) edges->insert(edges->end(), found.begin(), found.end());
  return pieces;
}

void PiecewiseIntegral::evaluate(std::vector<Interval>& fresh, const Sampler& sample) {
  const size_t n = fresh.size() * 15;
  xs_.resize(n);
  std::vector<double> jac(n);
  for (size_t i = 0; i < fresh.size(); ++i) {
    const Piece& p = pieces_[fresh[i].piece];
    for (int j = 0; j < 15; ++j) {
      const double u = node(fresh[i].u0, fresh[i].u1, j);
      xs_[15 * i + j] = p.a + (p.b - p.a) * 0.5 * (1 - std::cos(std::numbers::pi * u));
      jac[15 * i + j] = (p.b - p.a) * 0.5 * std::numbers::pi * std::sin(std::numbers::pi * u);
    }
  }
  values_.resize(n * k_);
  errors_.resize(n * k_);
  sigs_.resize(n);
  sample(xs_.data(), static_cast<int>(n), values_.data(), errors_.data(), sigs_.data());
  for (size_t i = 0; i < fresh.size(); ++i) {
    Interval& iv = fresh[i];
    iv.offset = store_.size();
    store_.resize(store_.size() + 2 * k_);
    iv.node_offset = nodes_.size();
    nodes_.insert(nodes_.end(), &xs_[15 * i], &xs_[15 * i] + 15);
    node_sigs_.insert(node_sigs_.end(), &sigs_[15 * i], &sigs_[15 * i] + 15);
    const double h = 0.5 * (iv.u1 - iv.u0);
    iv.priority = 0;
    for (int c = 0; c < k_; ++c) {
      auto f = [&](int j) { return values_[(15 * i + j) * k_ + c] * jac[15 * i + j]; };
      auto e = [&](int j) { return errors_[(15 * i + j) * k_ + c] * jac[15 * i + j]; };
      double kr = kWgk[7] * f(14), g = kWg[3] * f(14), in = kWgk[7] * e(14);
      for (int j = 0; j < 7; ++j) {
        const double pair = f(2 * j) + f(2 * j + 1);
        kr += kWgk[j] * pair;
        in += kWgk[j] * (e(2 * j) + e(2 * j + 1));
        if (j % 2 == 1) g += kWg[j / 2] * pair;
      }
      store_[iv.offset + c] = kr * h;
      const double err = std::fabs((kr - g) * h) + std::fabs(in * h);
      store_[iv.offset + k_ + c] = err;
      if (allowance_[c] > 0) iv.priority = std::max(iv.priority, err / allowance_[c]);
    }
    // An interval whose nodes no longer differ cannot be split further.
    const Piece& p = pieces_[iv.piece];
    const double x0 = xs_[15 * i], x1 = xs_[15 * i + 1];
    const double scale = std::max(std::fabs(p.a), std::fabs(p.b));
    if (!(std::fabs(x1 - x0) > 64 * scale * 2.2e-16) || iv.u1 - iv.u0 < 1e-14) iv.priority = -iv.priority;
    intervals_.push_back(iv);
  }
}

bool PiecewiseIntegral::repair(double eps, const Probe& probe, std::vector<Interval>& fresh) {
  if (repairs_ >= kMaxRepairs) return false;
  std::vector<int> broken;
  for (const Interval& iv : fresh) {
    const Piece& p = pieces_[iv.piece];
    for (int j = 0; j < 15; ++j) {
      const double x = nodes_[iv.node_offset + j];
      // Within eps of an end, the edge's own uncertainty: not a hidden edge.
      if (node_sigs_[iv.node_offset + j] != p.sig && x - p.a > eps && p.b - x > eps) {
        if (std::find(broken.begin(), broken.end(), iv.piece) == broken.end()) broken.push_back(iv.piece);
        break;
      }
    }
  }
  if (broken.empty()) return false;
  ++repairs_;
  fresh.clear();
  for (const int b : broken) {
    const Piece p = pieces_[b];
    std::vector<std::pair<double, uint64_t>> points{{p.a, p.sig}, {p.b, p.sig}};
    for (const Interval& iv : intervals_)
      if (iv.piece == b)
        for (int j = 0; j < 15; ++j)
          points.push_back({nodes_[iv.node_offset + j], node_sigs_[iv.node_offset + j]});
    std::sort(points.begin(), points.end());
    std::vector<double> xs;
    std::vector<uint64_t> sigs;
    for (const auto& [x, s] : points)
      if (xs.empty() || x > xs.back()) {
        xs.push_back(x);
        sigs.push_back(s);
      }
    dead_[b] = 1;
    for (const Piece& q : pieces_between(xs, sigs, eps, probe)) {
      pieces_.push_back(q);
      dead_.push_back(0);
      if (q.b - q.a > std::max(2 * eps, negligible_))
        fresh.push_back({static_cast<int>(pieces_.size()) - 1, 0.0, 1.0, 0, 0, 0});
    }
  }
  std::erase_if(intervals_, [&](const Interval& iv) { return dead_[iv.piece] != 0; });
  return true;
}

std::vector<Piece> PiecewiseIntegral::live_pieces() const {
  std::vector<Piece> live;
  for (size_t p = 0; p < pieces_.size(); ++p)
    if (!dead_[p]) live.push_back(pieces_[p]);
  std::sort(live.begin(), live.end(), [](const Piece& a, const Piece& b) { return a.a < b.a; });
  return live;
}

Stop PiecewiseIntegral::run(std::vector<Piece> pieces, double eps, const Sampler& sample, const Probe& probe,
                            const Budget& budget, double* value, double* error) {
  pieces_ = std::move(pieces);
  dead_.assign(pieces_.size(), 0);
  intervals_.clear();
  store_.clear();
  nodes_.clear();
  node_sigs_.clear();
  repairs_ = 0;
  std::vector<Interval> fresh;
  // A sliver no wider than the edges' brackets is theirs: the caller
  // counts it in their error.
  for (size_t p = 0; p < pieces_.size(); ++p)
    if (pieces_[p].b - pieces_[p].a > std::max(2 * eps, negligible_))
      fresh.push_back({static_cast<int>(p), 0.0, 1.0, 0, 0, 0});
  auto round = [&] {
    evaluate(fresh, sample);
    while (repair(eps, probe, fresh)) evaluate(fresh, sample);
  };
  std::vector<Sum> total(k_), total_err(k_), frozen_err(k_);
  auto sum = [&] {
    std::fill(total.begin(), total.end(), Sum{});
    std::fill(total_err.begin(), total_err.end(), Sum{});
    std::fill(frozen_err.begin(), frozen_err.end(), Sum{});
    for (const Interval& iv : intervals_)
      for (int c = 0; c < k_; ++c) {
        total[c].add(store_[iv.offset + c]);
        total_err[c].add(store_[iv.offset + k_ + c]);
        if (iv.priority < 0) frozen_err[c].add(store_[iv.offset + k_ + c]);
      }
  };
  auto finish = [&](Stop why) {
    sum();
    for (int c = 0; c < k_; ++c) {
      value[c] = total[c].value();
      error[c] = total_err[c].value();
    }
    // The negligible pieces, at their bound.
    if (!bound_.empty())
      for (size_t p = 0; p < pieces_.size(); ++p) {
        const double w = pieces_[p].b - pieces_[p].a;
        if (!dead_[p] && w > 2 * eps && w <= negligible_)
          for (int c = 0; c < k_; ++c) error[c] += w * bound_[c];
      }
    return why;
  };
  if (!fresh.empty()) round();
  first_pieces_ = live_pieces();
  for (;;) {
    sum();
    bool done = true;
    for (int c = 0; c < k_; ++c) done &= allowance_[c] < 0 || total_err[c].value() <= allowance_[c];
    if (done) return finish(Stop::kNone);
    // What intervals too narrow to split hold is there to stay.
    for (int c = 0; c < k_; ++c)
      if (allowance_[c] >= 0 && frozen_err[c].value() > allowance_[c]) return finish(Stop::kPrecisionFloor);
    if (static_cast<int>(intervals_.size()) >= max_intervals_) return finish(Stop::kPrecisionFloor);
    if (budget) {
      const Stop why = budget();
      if (why != Stop::kNone) return finish(why);
    }
    // Split the worst interval (and, for parallelism, the next few worst).
    std::make_heap(intervals_.begin(), intervals_.end());
    const int batch = std::min<int>(8, static_cast<int>(intervals_.size()));
    fresh.clear();
    for (int i = 0; i < batch; ++i) {
      std::pop_heap(intervals_.begin(), intervals_.end() - i);
      const Interval& worst = intervals_[intervals_.size() - 1 - i];
      if (worst.priority <= 0) break;  // the rest cannot be split
      const double mid = 0.5 * (worst.u0 + worst.u1);
      fresh.push_back({worst.piece, worst.u0, mid, 0, 0, 0});
      fresh.push_back({worst.piece, mid, worst.u1, 0, 0, 0});
    }
    if (fresh.empty()) return finish(Stop::kPrecisionFloor);
    intervals_.resize(intervals_.size() - fresh.size() / 2);
    round();
  }
}

}  // namespace raycast::quadrature
