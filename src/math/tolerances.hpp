// Named tolerances: each says what it bounds. Several have the same value
// (1e-9 of the sizes involved: far above double rounding, 2^-52 ≈ 2.2e-16,
// after the few dozen operations between a ray and a crossing, and far
// below any feature a model is drawn with) but answer different questions,
// so each has its own name and comment.
#pragma once

namespace raycast::tolerance {

/// Two parameters along one ray closer than this, relative to their
/// magnitude, count as one (SpanTolerance::rel): spans shorter are dropped
/// and gaps shorter are closed, so that coincident faces computed through
/// different transforms leave no slivers.
inline constexpr double kSpanRelative = 1e-9;

/// How far past a surface's crossing at t the solid is still searched
/// (CsgEvaluator::first_hit), relative to |t|: a solid's face at the same
/// t must be seen, since it wins the tie.
inline constexpr double kSurfaceTieRelative = 1e-9;

/// The least window past the best entry so far within which a root union's
/// children are still searched (ties must be seen), relative to the ray's
/// range inside the root's box: a span tolerance of 0 (a ray from the
/// origin) would leave a range too short to classify a piece in.
inline constexpr double kRootTieWindowRelative = 1e-9;

/// The margin by which a segment's two ends must lie beyond a flat box's
/// slab for the segment to miss it (CsgEvaluator::any_hit), relative to
/// the sum of the coordinates compared: far above their rounding.
inline constexpr double kSlabSideRelative = 1e-9;

/// The absolute floor of a relative margin, for coordinates that are all 0.
inline constexpr double kMarginFloor = 1e-300;

/// The least step of just_past (a parameter surely past t), relative to
/// |t|: a few ulps of a double.
inline constexpr double kJustPastRelative = 1e-15;

}  // namespace raycast::tolerance
