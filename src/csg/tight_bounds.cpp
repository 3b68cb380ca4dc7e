#include "csg/tight_bounds.hpp"

#include <algorithm>
#include <array>
#include <vector>

namespace raycast {

namespace {

constexpr int kCoarse = 128;    // rays per side of a face, first pass
constexpr int kFine = 8;        // rays per side of each refinement window
constexpr int kCandidates = 8;  // best coarse rays refined
constexpr int kLevels = 12;     // each shrinks the window by kFine / 2

struct Sample {
  double reach;  // how far out along the side's normal the solid reaches
  double u, v;
};

}  // namespace

bool has_solid(const CsgTree& tree, const Box& loose) {
  if (tree.nodes.empty()) return false;
  if (!loose.bounded()) return true;  // an unbounded part (a half-space) is not empty
  CsgEvaluator eval;
  const Vec3 size = loose.size();
  const double margin = 0.01 * std::max({size.x, size.y, size.z, 1e-300});
  // Passes over ever finer subgrids of the kCoarse x kCoarse grid (steps
  // 64, 32, ..., 1 cells; a third more rays than one pass for an empty
  // solid, which has to be looked at everywhere anyway).
  for (int step = kCoarse / 2; step >= 1; step /= 2)
    for (int axis = 0; axis < 3; ++axis) {
      const int ua = (axis + 1) % 3, va = (axis + 2) % 3;
      const double du = size[ua] / kCoarse, dv = size[va] / kCoarse;
      for (int i = step / 2; i < kCoarse; i += step)
        for (int j = step / 2; j < kCoarse; j += step) {
          Vec3 o, d;
          o[axis] = loose.lo[axis] - margin;
          o[ua] = loose.lo[ua] + (i + 0.5) * du;
          o[va] = loose.lo[va] + (j + 0.5) * dv;
          d[axis] = 1;
          Span hit;
          if (eval.first_hit(tree, RayD{o, d, 0, kInf}, hit)) return true;
        }
    }
  return false;
}

Box tight_bounds(const CsgTree& tree, const Box& loose) {
  if (!loose.bounded()) return loose;
  CsgEvaluator eval;
  Box out;
  const Vec3 size = loose.size();
  const double margin = 0.01 * std::max({size.x, size.y, size.z, 1e-300});
  for (int axis = 0; axis < 3; ++axis) {
    const int ua = (axis + 1) % 3, va = (axis + 2) % 3;
    for (const double sign : {-1.0, 1.0}) {
      // Rays from outside the side, pointing in; reach = sign · coordinate.
      const double start = sign > 0 ? loose.hi[axis] + margin : loose.lo[axis] - margin;
      auto reach_at = [&](double u, double v) {
        Vec3 o, d;
        o[axis] = start;
        o[ua] = u;
        o[va] = v;
        d[axis] = -sign;
        Span hit;
        if (!eval.first_hit(tree, RayD{o, d, 0, kInf}, hit)) return -kInf;
        return sign * (start - sign * hit.t_in);
      };
      const double u0 = loose.lo[ua], v0 = loose.lo[va];
      const double du = size[ua] / kCoarse, dv = size[va] / kCoarse;
      std::vector<Sample> samples;
      samples.reserve(static_cast<size_t>(kCoarse) * kCoarse);
      for (int i = 0; i < kCoarse; ++i)
        for (int j = 0; j < kCoarse; ++j) {
          const double u = u0 + (i + 0.5) * du, v = v0 + (j + 0.5) * dv;
          samples.push_back({reach_at(u, v), u, v});
        }
      const auto by_reach = [](const Sample& a, const Sample& b) { return a.reach > b.reach; };
      std::partial_sort(samples.begin(), samples.begin() + kCandidates, samples.end(), by_reach);
      double best = samples[0].reach;
      for (int c = 0; c < kCandidates; ++c) {
        Sample s = samples[static_cast<size_t>(c)];
        if (s.reach == -kInf) break;
        double wu = du, wv = dv;  // the window's half sizes
        for (int level = 0; level < kLevels; ++level) {
          Sample next = s;
          for (int i = 0; i <= kFine; ++i)
            for (int j = 0; j <= kFine; ++j) {
              const double u = std::clamp(s.u - wu + 2 * wu * i / kFine, loose.lo[ua], loose.hi[ua]);
              const double v = std::clamp(s.v - wv + 2 * wv * j / kFine, loose.lo[va], loose.hi[va]);
              const double r = reach_at(u, v);
              if (r > next.reach) next = {r, u, v};
            }
          s = next;
          wu *= 2.0 / kFine;
          wv *= 2.0 / kFine;
        }
        best = std::max(best, s.reach);
      }
      if (best == -kInf) return Box{};  // nothing there
      if (sign > 0)
        out.hi[axis] = std::min(best, loose.hi[axis]);
      else
        out.lo[axis] = std::max(-best, loose.lo[axis]);
    }
  }
  return out;
}

}  // namespace raycast
