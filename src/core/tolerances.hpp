// Tolerances, each named for what it bounds. Several have the same value
// (1e-9 of the sizes involved: far above double rounding, 2^-52 ≈ 2.2e-16,
// after the few dozen operations between a ray and a crossing, and far
// below any feature a model is drawn with) but answer different questions,
// so each has its own name and comment. Each keeps the value it had where it
// was written out by hand; changing one changes pictures (the golden images
// and bench/byte_identity.sh say where).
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

/// How much an enclosure (a primitive's or node's world box) is grown,
/// relative to its coordinates and largest extent (math/box.cpp's padded):
/// rounding in transformed corners can move a face inside the surface it
/// bounds by an ulp or so, and a flat box needs a thickness.
inline constexpr double kEnclosurePad = 1e-9;

/// The light buffers' footprint rounding slack, absolute in face coordinates
/// (directions on the unit cube around a light): far above the rounding of
/// a projected angle, far below a cell.
inline constexpr double kFaceCoordinateSlack = 1e-9;

/// How far past a primitive's local box (relative to the range's size and
/// distance) its breakpoints are still classified: a cap or clipping plane
/// lying on the box must give a breakpoint strictly inside the range
/// (geometry's classification_range, the revolve's too).
inline constexpr double kClassificationMargin = 1e-9;

/// How far past t1 (relative to t1 and the box's range) a mesh's crossings
/// are collected: a crossing that rounds just past t1 still closes the span.
inline constexpr double kCrossingReach = 1e-9;

/// A length this fraction of the scene's size (the diagonal of its bounded
/// part) is "no distance" at the scene's scale: far above the rounding of a
/// computed hit point's coordinates, far below any feature a model is drawn
/// with. Used for the secondary-ray offset (render) and for telling flush
/// faces' planes apart (edges).
inline constexpr double kSceneRelative = 1e-7;

/// The least positive scale a scene-sized quantity is given, so that a scene
/// of zero size (one point) still divides and compares without NaN.
inline constexpr double kTinyScale = 1e-300;

}  // namespace raycast::tolerance
