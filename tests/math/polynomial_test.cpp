#include "math/polynomial.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <utility>
#include <vector>

namespace raycast {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

// Coefficients (lowest first) of lead·Π(x − roots[i])·Π(x² − 2αx + α² + β²).
struct Factors {
  std::vector<double> real_roots;
  std::vector<std::pair<double, double>> complex_pairs;  // α ± iβ
  double lead = 1;
};

std::vector<double> expand(const Factors& f) {
  std::vector<double> c{f.lead};
  auto times = [&c](std::vector<double> factor) {  // factor lowest first
    std::vector<double> out(c.size() + factor.size() - 1, 0.0);
    for (size_t i = 0; i < c.size(); ++i) {
      for (size_t j = 0; j < factor.size(); ++j) out[i + j] += c[i] * factor[j];
    }
    c = out;
  };
  for (double r : f.real_roots) times({-r, 1});
  for (auto [a, b] : f.complex_pairs) times({a * a + b * b, -2 * a, 1});
  return c;
}

int degree_of(const std::vector<double>& c) { return static_cast<int>(c.size()) - 1; }

std::vector<double> roots_in(const std::vector<double>& c, double lo, double hi) {
  double out[kMaxPolyDegree];
  const int n = real_roots_in_interval(c.data(), degree_of(c), lo, hi, out);
  return std::vector<double>(out, out + n);
}

// First-order sensitivity of a simple root x: Σ|aᵢ||x|ⁱ / |p'(x)|.
double root_condition(const std::vector<double>& c, double x) {
  double mag = 0, dp = 0;
  for (int i = degree_of(c); i >= 0; --i) mag = mag * std::abs(x) + std::abs(c[i]);
  for (int i = degree_of(c); i >= 1; --i) dp = dp * x + i * c[i];
  return mag / std::abs(dp);
}

void expect_sorted_distinct(const std::vector<double>& roots) {
  for (size_t i = 1; i < roots.size(); ++i) EXPECT_LT(roots[i - 1], roots[i]);
}

TEST(SolveQuadratic, SimpleRootsSorted) {
  double r[2];
  ASSERT_EQ(solve_quadratic(1, -3, 2, r), 2);
  EXPECT_EQ(r[0], 1);
  EXPECT_EQ(r[1], 2);
  ASSERT_EQ(solve_quadratic(-2, 6, -4, r), 2);  // negative leading coefficient
  EXPECT_EQ(r[0], 1);
  EXPECT_EQ(r[1], 2);
  ASSERT_EQ(solve_quadratic(1, 0, -4, r), 2);  // b = 0
  EXPECT_EQ(r[0], -2);
  EXPECT_EQ(r[1], 2);
  ASSERT_EQ(solve_quadratic(1, -5, 0, r), 2);  // c = 0
  EXPECT_EQ(r[0], 0);
  EXPECT_EQ(r[1], 5);
}

TEST(SolveQuadratic, NoCancellation) {
  // x² − 1e8·x + 1: the textbook formula loses the small root entirely.
  double r[2];
  ASSERT_EQ(solve_quadratic(1, -1e8, 1, r), 2);
  EXPECT_NEAR(r[0], 1e-8, 1e-8 * 4 * kEps);
  EXPECT_NEAR(r[1], 1e8, 1e8 * 4 * kEps);
  ASSERT_EQ(solve_quadratic(1, 1e8, 1, r), 2);
  EXPECT_NEAR(r[0], -1e8, 1e8 * 4 * kEps);
  EXPECT_NEAR(r[1], -1e-8, 1e-8 * 4 * kEps);
}

TEST(SolveQuadratic, KahanDiscriminant) {
  // Roots 1 and 1 + 2⁻²⁶: b² − 4ac = 2⁻⁵² is below the rounding of b², so
  // without the fma correction this becomes a double root.
  const double h = std::ldexp(1.0, -26);
  double r[2];
  ASSERT_EQ(solve_quadratic(1, -(2 + h), 1 + h, r), 2);
  EXPECT_EQ(r[0], 1);
  EXPECT_EQ(r[1], 1 + h);
}

TEST(SolveQuadratic, DoubleRootReturnedOnce) {
  double r[2];
  ASSERT_EQ(solve_quadratic(1, -2, 1, r), 1);
  EXPECT_EQ(r[0], 1);
  ASSERT_EQ(solve_quadratic(4, 4, 1, r), 1);
  EXPECT_EQ(r[0], -0.5);
}

TEST(SolveQuadratic, DegenerateAndExtreme) {
  double r[2];
  EXPECT_EQ(solve_quadratic(1, 0, 1, r), 0);   // complex
  ASSERT_EQ(solve_quadratic(0, 2, -4, r), 1);  // linear
  EXPECT_EQ(r[0], 2);
  EXPECT_EQ(solve_quadratic(0, 0, 1, r), 0);
  EXPECT_EQ(solve_quadratic(0, 0, 0, r), 0);
  EXPECT_EQ(solve_quadratic(std::nan(""), 1, 1, r), 0);
  EXPECT_EQ(solve_quadratic(1, std::numeric_limits<double>::infinity(), 1, r), 0);
  // Coefficients whose squares would overflow or underflow.
  ASSERT_EQ(solve_quadratic(1e300, -3e300, 2e300, r), 2);
  EXPECT_DOUBLE_EQ(r[0], 1);
  EXPECT_DOUBLE_EQ(r[1], 2);
  ASSERT_EQ(solve_quadratic(1e-300, -3e-300, 2e-300, r), 2);
  EXPECT_DOUBLE_EQ(r[0], 1);
  EXPECT_DOUBLE_EQ(r[1], 2);
  ASSERT_EQ(solve_quadratic(1e-200, 1, -1, r), 2);  // roots ≈ 1 and −1e200
  EXPECT_DOUBLE_EQ(r[0], -1e200);
  EXPECT_DOUBLE_EQ(r[1], 1);
}

TEST(PolyEval, BoundCoversError) {
  // (x − 1)⁵ expanded, near its root: the computed value is pure rounding
  // noise, and the bound must cover it.
  const std::vector<double> c = expand({{1, 1, 1, 1, 1}, {}, 1});
  for (double x = 0.99; x < 1.01; x += 1e-4) {
    double bound;
    const double y = poly_eval_bounded(c.data(), 5, x, &bound);
    const double exact = std::pow(x - 1, 5);
    EXPECT_LE(std::abs(y - exact), bound * (1 + 1e-9) + 1e-300) << x;
    EXPECT_EQ(y, poly_eval(c.data(), 5, x));
  }
}

TEST(RealRoots, WellSeparated) {
  const std::vector<double> c = expand({{-3, -1, 0.5, 2}, {}, 2});
  const std::vector<double> r = roots_in(c, -10, 10);
  ASSERT_EQ(r.size(), 4u);
  const double want[4] = {-3, -1, 0.5, 2};
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(r[i], want[i], 4 * kEps * 3) << i;
  // A sub-interval takes only its own roots.
  const std::vector<double> part = roots_in(c, -2, 1);
  ASSERT_EQ(part.size(), 2u);
  EXPECT_NEAR(part[0], -1, 4 * kEps);
  EXPECT_NEAR(part[1], 0.5, 4 * kEps);
}

TEST(RealRoots, HigherDegreesWithComplexFactors) {
  // Degree 8: four real roots and two complex pairs.
  const std::vector<double> c = expand({{-0.9, -0.2, 0.3, 0.8}, {{0.1, 0.5}, {-0.5, 0.05}}, -3});
  const std::vector<double> r = roots_in(c, -1, 1);
  ASSERT_EQ(r.size(), 4u);
  const double want[4] = {-0.9, -0.2, 0.3, 0.8};
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(r[i], want[i], 1e-13) << i;
}

TEST(RealRoots, ClusteredPairs) {
  for (double base : {-0.7, 0.0, 0.3, 1.0}) {
    const double gap = 1e-6;
    const std::vector<double> want{base - 2, base, base + gap, base + 1.5};
    const std::vector<double> c = expand({want, {}, 1});
    const std::vector<double> r = roots_in(c, -5, 5);
    ASSERT_EQ(r.size(), 4u) << base;
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(r[i], want[i], 1e-9) << base << " " << i;
  }
  // Two clusters in one quartic.
  const std::vector<double> want{0.3, 0.3 + 1e-6, 0.7, 0.7 + 1e-6};
  const std::vector<double> r = roots_in(expand({want, {}, 1}), 0, 1);
  ASSERT_EQ(r.size(), 4u);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(r[i], want[i], 1e-9) << i;
}

TEST(RealRoots, ExactMultipleRootsReturnedOnce) {
  // (x − 1)²(x + 2) = x³ − 3x + 2, exactly representable.
  std::vector<double> r = roots_in({2, -3, 0, 1}, -5, 5);
  ASSERT_EQ(r.size(), 2u);
  EXPECT_NEAR(r[0], -2, 4 * kEps * 2);
  EXPECT_NEAR(r[1], 1, 4 * kEps);
  // (x − 1)³(x + 2) and (x − 2)²(x + 1)².
  r = roots_in(expand({{1, 1, 1, -2}, {}, 1}), -5, 5);
  ASSERT_EQ(r.size(), 2u);
  EXPECT_NEAR(r[0], -2, 1e-14);
  EXPECT_NEAR(r[1], 1, 1e-14);
  r = roots_in(expand({{2, 2, -1, -1}, {}, 1}), -5, 5);
  ASSERT_EQ(r.size(), 2u);
  EXPECT_NEAR(r[0], -1, 1e-14);
  EXPECT_NEAR(r[1], 2, 1e-14);
  // A double root at 0: x²(x − 3).
  r = roots_in({0, 0, -3, 1}, -1, 4);
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0], 0);
  EXPECT_NEAR(r[1], 3, 1e-15);
}

TEST(RealRoots, InexactDoubleRootsAreFoundNearby) {
  // With rounded coefficients a double root may split by ~√eps or turn
  // complex by about the rounding level; the critical-point test still
  // reports it, and all reported roots stay within ~√eps of it.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> uni(-1, 1);
  for (int trial = 0; trial < 2000; ++trial) {
    const double x2 = uni(rng);
    double other = uni(rng);
    while (std::abs(other - x2) < 0.2) other = uni(rng);
    const std::vector<double> c = expand({{x2, x2, other}, {}, 1 + uni(rng)});
    const std::vector<double> r = roots_in(c, -2, 2);
    int near_double = 0, near_other = 0;
    for (double x : r) {
      if (std::abs(x - x2) < 1e-7) {
        ++near_double;
      } else if (std::abs(x - other) < 1e-12) {
        ++near_other;
      } else {
        ADD_FAILURE() << "stray root " << x << " double " << x2 << " other " << other;
      }
    }
    EXPECT_GE(near_double, 1) << x2;
    EXPECT_LE(near_double, 2) << x2;
    EXPECT_EQ(near_other, 1) << other;
  }
}

TEST(RealRoots, RootsAtIntervalEnds) {
  const std::vector<double> c = expand({{1, 2, 3}, {}, 1});  // exact coefficients
  std::vector<double> r = roots_in(c, 1, 3);
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r[0], 1);
  EXPECT_NEAR(r[1], 2, 4 * kEps);
  EXPECT_EQ(r[2], 3);
  r = roots_in(c, 2, 3);
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0], 2);
  EXPECT_EQ(r[1], 3);
  r = roots_in(c, 1.5, 2.5);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_NEAR(r[0], 2, 4 * kEps);
  r = roots_in(c, 3, 3);  // degenerate interval on a root
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0], 3);
  EXPECT_TRUE(roots_in(c, 2.5, 2.5).empty());
  EXPECT_TRUE(roots_in(c, 3.5, 10).empty());
}

TEST(RealRoots, DegenerateLeadingCoefficients) {
  // Nominal quartic, really a quadratic.
  std::vector<double> r = roots_in({2, -3, 1, 0, 0}, -10, 10);
  ASSERT_EQ(r.size(), 2u);
  EXPECT_NEAR(r[0], 1, 2 * kEps);
  EXPECT_NEAR(r[1], 2, 4 * kEps);
  EXPECT_TRUE(roots_in({5}, -10, 10).empty());
  EXPECT_TRUE(roots_in({0, 0, 0}, -10, 10).empty());  // zero polynomial
  EXPECT_TRUE(roots_in({5, 0, 0, 0, 0}, -10, 10).empty());
  r = roots_in({-4, 2}, -10, 10);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0], 2);
  // A tiny leading coefficient: −1e-20·x⁴ + x² − 3x + 2 has roots near 1, 2
  // and ±1e10 − 1.5; nothing divides by the 1e-20.
  const std::vector<double> c{2, -3, 1, 0, -1e-20};
  r = roots_in(c, -1e11, 1e11);
  ASSERT_EQ(r.size(), 4u);
  EXPECT_NEAR(r[0], -1e10 - 1.5, 1e-3);
  EXPECT_NEAR(r[1], 1, 1e-14);
  EXPECT_NEAR(r[2], 2, 1e-14);
  EXPECT_NEAR(r[3], 1e10 - 1.5, 1e-3);
  for (double x : r) {
    const double lo = poly_eval(c.data(), 4, x * (1 - 1e-13)), hi = poly_eval(c.data(), 4, x * (1 + 1e-13));
    EXPECT_LE(lo * hi, 0) << x;
  }
  r = roots_in(c, 0, 3);
  ASSERT_EQ(r.size(), 2u);
  // Unsupported degree and bad intervals.
  std::vector<double> big(kMaxPolyDegree + 2, 1.0);
  double out[kMaxPolyDegree + 1];
  EXPECT_EQ(real_roots_in_interval(big.data(), kMaxPolyDegree + 1, -1, 1, out), 0);
  EXPECT_TRUE(roots_in({2, -3, 1}, 3, 0).empty());
  EXPECT_TRUE(roots_in({2, -3, 1}, std::nan(""), 3).empty());
}

TEST(RealRoots, RandomProductsOfKnownFactors) {
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> uni(-1, 1);
  std::uniform_real_distribution<double> unit(0, 1);
  for (int trial = 0; trial < 4000; ++trial) {
    const int degree = 1 + static_cast<int>(unit(rng) * kMaxPolyDegree);
    Factors f;
    f.lead = std::copysign(std::pow(10.0, 12 * unit(rng) - 6), uni(rng));
    int left = degree;
    while (left > 0) {
      if (left >= 2 && unit(rng) < 0.3) {
        f.complex_pairs.push_back({1.5 * uni(rng), 0.05 + unit(rng)});
        left -= 2;
      } else {
        // Real roots in [−1, 1], at least 0.05 apart.
        double x;
        bool ok;
        do {
          x = uni(rng);
          ok = true;
          for (double y : f.real_roots) ok = ok && std::abs(x - y) >= 0.05;
        } while (!ok);
        f.real_roots.push_back(x);
        --left;
      }
    }
    std::sort(f.real_roots.begin(), f.real_roots.end());
    const std::vector<double> c = expand(f);
    const std::vector<double> r = roots_in(c, -1.25, 1.25);
    ASSERT_EQ(r.size(), f.real_roots.size()) << "trial " << trial << " degree " << degree;
    for (size_t i = 0; i < r.size(); ++i) {
      // Rounding in the expanded coefficients moves a root by about
      // (degree + 1)·eps·condition; allow a few times that.
      const double tol = 8 * (degree + 2) * kEps * root_condition(c, f.real_roots[i]);
      EXPECT_NEAR(r[i], f.real_roots[i], tol) << "trial " << trial << " root " << i;
    }
  }
}

TEST(RealRoots, RandomCoefficientsAgainstSignChangeSampling) {
  std::mt19937_64 rng(987);
  std::uniform_real_distribution<double> uni(-1, 1);
  std::uniform_real_distribution<double> unit(0, 1);
  constexpr int kSamples = 2000;
  for (int trial = 0; trial < 3000; ++trial) {
    const int degree = 1 + static_cast<int>(unit(rng) * kMaxPolyDegree);
    std::vector<double> c(degree + 1);
    const bool wild = trial % 3 == 0;  // coefficients of very different sizes
    for (double& x : c) x = uni(rng) * (wild ? std::pow(10.0, 6 * uni(rng)) : 1.0);
    double lo = 3 * uni(rng), hi = 3 * uni(rng);
    if (lo > hi) std::swap(lo, hi);
    const std::vector<double> r = roots_in(c, lo, hi);
    ASSERT_LE(static_cast<int>(r.size()), degree);
    expect_sorted_distinct(r);
    for (double x : r) {
      EXPECT_GE(x, lo);
      EXPECT_LE(x, hi);
    }
    // Every reliable sign change between samples holds a reported root.
    int sign_changes = 0;
    double prev_x = lo, prev_f = 0;
    bool prev_reliable = false;
    for (int i = 0; i <= kSamples; ++i) {
      const double x = i == kSamples ? hi : lo + (hi - lo) * i / kSamples;
      double bound;
      const double fx = poly_eval_bounded(c.data(), degree, x, &bound);
      const bool reliable = std::abs(fx) > 2 * bound;
      if (reliable && prev_reliable && (fx < 0) != (prev_f < 0)) {
        ++sign_changes;
        bool found = false;
        for (double y : r) found = found || (y >= prev_x && y <= x);
        EXPECT_TRUE(found) << "trial " << trial << ": sign change in [" << prev_x << ", " << x << "] missed";
      }
      prev_x = x;
      prev_f = fx;
      prev_reliable = reliable;
    }
    EXPECT_GE(static_cast<int>(r.size()), sign_changes) << "trial " << trial;
    // Every reported root is real: a sign change right next to it, or a value
    // lost in rounding noise (a multiple root).
    for (double x : r) {
      const double delta = 1e-12 * (1 + std::abs(x));
      double bound;
      const double fx = poly_eval_bounded(c.data(), degree, x, &bound);
      const double fl = poly_eval(c.data(), degree, std::max(lo, x - delta));
      const double fh = poly_eval(c.data(), degree, std::min(hi, x + delta));
      EXPECT_TRUE(std::abs(fx) <= 4 * bound || fl * fh <= 0)
          << "trial " << trial << ": root " << x << " p=" << fx << " bound " << bound;
    }
  }
}

}  // namespace
}  // namespace raycast
