// The one-dimensional machinery of the mass integral (src/analysis/mass.cpp):
// compensated sums, Gauss–Kronrod rules, Roth's binary search for the edges
// of a footprint, and a globally adaptive integral over pieces of a line
// between those edges that checks every sample against its piece.
#pragma once

#include <cmath>
#include <cstdint>
#include <functional>
#include <vector>

namespace raycast::quadrature {

// Gauss–Kronrod 15-point nodes and weights on [-1, 1], and the embedded
// 7-point Gauss weights (for nodes 1, 3, 5, 7), as tabulated in QUADPACK.
inline constexpr double kXgk[8] = {0.991455371120812639206854697526329, 0.949107912342758524526189684047851,
                                   0.864864423359769072789712788640926, 0.741531185599394439863864773280788,
                                   0.586087235467691130294144845693013, 0.405845151377397166906606412076961,
                                   0.207784955007898467600689403773245, 0.000000000000000000000000000000000};
inline constexpr double kWgk[8] = {0.022935322010529224963732008058970, 0.063092092629978553290700663189204,
                                   0.104790010322250183839876322541518, 0.140653259715525918745189590510238,
                                   0.169004726639267902826583426598550, 0.190350578064785409913256402421014,
                                   0.204432940075298892414161999234649, 0.209482141084727828012999174891714};
inline constexpr double kWg[4] = {0.129484966168869693270611432679082, 0.279705391489276667901467771423780,
                                  0.381830050505118944950369775488975, 0.417959183673469387755102040816327};

/// Neumaier's compensated sum (Neumaier 1974, "Rundungsfehleranalyse
/// einiger Verfahren zur Summation endlicher Summen"): the rounding error
/// of every addition is kept apart, so 10⁷ terms lose no digits.
struct Sum {
  double sum = 0, carry = 0;
  void add(double x) {
    const double t = sum + x;
    carry += std::fabs(sum) >= std::fabs(x) ? (sum - t) + x : (x - t) + sum;
    sum = t;
  }
  double value() const { return sum + carry; }
};

/// An edge of the footprint lies in [lo, hi]: rays at lo see `left`, at hi
/// `right` (signatures: what the rays' segments are bounded by).
struct Edge {
  double lo, hi;
  uint64_t left, right;
};

/// A piece [a, b] of a line with no edge found inside: the rays there all
/// see `sig`, and the integrand is smooth but for its ends.
struct Piece {
  double a, b;
  uint64_t sig;
};

using Probe = std::function<uint64_t(double)>;

/// Roth's binary search: narrows [lo, hi] (whose ends see different things)
/// to `eps` or to adjacent doubles, following every change on the way;
/// appends the edges in order.
void find_edges(double lo, uint64_t s_lo, double hi, uint64_t s_hi, double eps, const Probe& probe,
                std::vector<Edge>& out);

/// The pieces of [a, b] between the edges found among samples xs (sorted,
/// the first a and the last b) whose signatures are sigs. Appends to
/// `edges` the edges found.
std::vector<Piece> pieces_between(const std::vector<double>& xs, const std::vector<uint64_t>& sigs,
                                  double eps, const Probe& probe, std::vector<Edge>* edges = nullptr);

/// Why an integral stopped short of its allowance.
enum class Stop { kNone, kRayBudget, kTimeBudget, kPrecisionFloor };

/// Globally adaptive Gauss–Kronrod (7–15) integration of a vector function
/// over a line made of pieces, as QUADPACK's QAG does it (Piessens et al.
/// 1983), always bisecting the interval whose error is largest against its
/// component's allowance. Each piece is integrated in u ∈ [0, 1] with
/// x = a + (b − a)(1 − cos πu)/2: the square-root behaviour of a length
/// near a fold of the footprint (a sphere's outline) becomes smooth in u, so
/// the rule converges fast up to the edges. The error of an interval is its
/// |K15 − G7| plus the integral of the samples' own errors (a nested
/// integral's). Every sample's signature is checked against its piece's:
/// a sample that sees something else means an edge the first search
/// stepped over (a fold or cusp of the footprint between two samples), so
/// its piece is searched again around the samples and split at the edges.
class PiecewiseIntegral {
 public:
  /// sample(xs, n, values, errors, sigs): n samples of k values each, their
  /// errors (0 for a ray's exact moments) and signatures.
  using Sampler =
      std::function<void(const double* xs, int n, double* values, double* errors, uint64_t* sigs)>;
  /// Polled between rounds: a reason to stop now, or kNone.
  using Budget = std::function<Stop()>;

  PiecewiseIntegral(int k, const double* allowance, int max_intervals)
      : k_(k), allowance_(allowance, allowance + k), max_intervals_(max_intervals) {}

  /// Pieces no wider than `width` are not integrated, searched or split:
  /// each adds its width × bound[c] (a bound on the integrand) to the
  /// error instead. For the slivers where edges crowd (a cone's apex, a
  /// tangent row): their structure cannot change the integral.
  void set_negligible(double width, const double* bound) {
    negligible_ = width;
    bound_.assign(bound, bound + k_);
  }

  /// Integrates over the pieces; value and error get k components each.
  /// Returns why it stopped early, or kNone when within the allowance.
  Stop run(std::vector<Piece> pieces, double eps, const Sampler& sample, const Probe& probe,
           const Budget& budget, double* value, double* error);

  /// The pieces as they ended (split where samples showed hidden edges),
  /// in order.
  std::vector<Piece> live_pieces() const;
  /// The pieces after the first round of samples (one rule per piece, and
  /// the splits those samples called for): what the line looks like, the
  /// same whatever the allowance.
  const std::vector<Piece>& first_pieces() const { return first_pieces_; }
  /// How many pieces were searched again because a sample saw a hidden edge.
  int repairs() const { return repairs_; }

 private:
  struct Interval {
    int piece;
    double u0, u1;
    size_t offset;  // value, then error, in store_; 15 node x and sigs in nodes_/sigs_
    size_t node_offset;
    double priority;
    bool operator<(const Interval& o) const { return priority < o.priority; }
  };

  void evaluate(std::vector<Interval>& fresh, const Sampler& sample);
  bool repair(double eps, const Probe& probe, std::vector<Interval>& fresh);

  int k_;
  std::vector<double> allowance_;
  int max_intervals_;
  std::vector<Piece> pieces_, first_pieces_;
  std::vector<char> dead_;  // per piece: replaced by a repair
  std::vector<Interval> intervals_;
  std::vector<double> store_, nodes_, xs_, values_, errors_;
  std::vector<uint64_t> sigs_, node_sigs_;
  int repairs_ = 0;
  double negligible_ = 0;
  std::vector<double> bound_;
};

}  // namespace raycast::quadrature
