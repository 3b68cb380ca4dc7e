// Tolerances shared by more than one module, named for what they bound.
// Each keeps the value it had where it was written out by hand; changing one
// changes pictures (the golden images and byte-identity checks say where).
#pragma once

namespace raycast {

/// A length this fraction of the scene's size (the diagonal of its bounded
/// part) is "no distance" at the scene's scale: far above the rounding of a
/// computed hit point's coordinates, far below any feature a model is drawn
/// with. Used for the secondary-ray offset (render) and for telling flush
/// faces' planes apart (edges).
inline constexpr double kSceneRelativeTolerance = 1e-7;

/// The least positive scale a scene-sized quantity is given, so that a scene
/// of zero size (one point) still divides and compares without NaN.
inline constexpr double kTinyScale = 1e-300;

}  // namespace raycast
