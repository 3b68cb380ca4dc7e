// Surface texture coordinates of the primitives and procedural/image
// patterns sampled at them.
//
// UVs are analytic, computed from the hit point in the primitive's local
// frame, so they follow the primitive under any transform.
#pragma once

#include <cstdint>
#include <vector>

#include "geometry/mesh.hpp"
#include "geometry/primitive.hpp"
#include "io/image.hpp"
#include "math/vec.hpp"
#include "raycast/scene.hpp"
#include "scene/texture_data.hpp"  // Texture, the pattern sampled here

namespace raycast {

/// Analytic texture coordinates of a point on face `face` of `prim`, given in
/// the primitive's LOCAL frame. Never NaN for finite input; points slightly
/// off the surface (rounding) are projected onto it or clamped into range.
///
/// Conventions. "Angle around z" is u = atan2(y, x) / 2π + 0.5 in [0, 1): u = 0
/// on the -x half-axis (the seam), 0.25 at -y, 0.5 at +x, 0.75 at +y; a value
/// that rounds to 1 wraps to 0, and a point on the z axis gets u = 0.5.
///  - sphere: u = angle around z; v = colatitude acos(z/|p|) / π in [0, 1],
///    v = 0 at the +z pole, 0.5 on the equator, 1 at the -z pole.
///  - cylinder / cone, side (face 0): u = angle around z, v = z / h in [0, 1].
///    Caps (1 bottom, 2 top): planar disk mapping u = 0.5 + x / (2 rmax),
///    v = 0.5 + y / (2 rmax), rmax = max(r1, r2); the same formula for both
///    caps. These formulas (and the torus's) have t_u × t_v = +normal on the
///    side, top cap and torus, so an image reads mirrored (flipped in v) there,
///    unlike the sphere, block and halfspace.
///  - torus: u = angle around z; v = angle around the tube φ / 2π in [0, 1),
///    with the point at (R + r cos φ)(cos θ, sin θ) + r sin φ ẑ: v = 0 on the
///    outer equator, 0.25 on top, 0.5 on the inner equator, 0.75 underneath.
///  - block, faces 0..5 = -x, +x, -y, +y, -z, +z: the other two local
///    coordinates normalised to [0, 1] over local_box. "Not mirrored seen from
///    outside" is meant as for images (sample_texture: u to the right, v DOWN
///    from the top row), like the sphere: t_u × t_v = -(outward normal), where
///    t_u, t_v are the directions in which u and v grow. Per face (t_u, t_v):
///      -y: (+x, -z)   +x: (+y, -z)   +y: (-x, -z)   -x: (-y, -z)
///      +z: (+x, -y)   -z: (+x, +y)
///    The side faces read upright (v = 0 along the top edge z = hi) and wrap
///    around the box in that order, counter-clockwise seen from +z like the
///    sphere's u, with u continuous across their shared edges; +z and -z join
///    -y as in a cube net. E.g. on +x, u = (y - lo.y) / (hi.y - lo.y) and
///    v = (hi.z - z) / (hi.z - lo.z); on -x, u = (hi.y - y) / (hi.y - lo.y).
///  - halfspace: planar coordinates in (unnormalised, unbounded) local units,
///    u = p·t1, v = p·t2, with t1 and b2 = -t2 the orthonormal basis of n by
///    Duff et al. 2017 (JCGT 6(1), "Building an Orthonormal Basis,
///    Revisited"); t1 × t2 = -n as for the block faces, and for n = +z,
///    t1 = +x and t2 = -y (the block's +z face).
///  - quadric: face 0 planar from (x, y) normalised over local_box; faces 1..6
///    as block faces 0..5 of local_box.
///  - mesh (face = triangle index into meshes[prim.mesh]): the point projected
///    along the dominant axis of the triangle's normal and mapped as the block
///    face of that axis and sign, over the mesh's bounds.
///  - revolve (face = profile edge): u = angle around z; v = (z - zmin) /
///    (zmax - zmin) over the profile's z range, or r / rmax on an annulus
///    (an edge of constant z).
/// An unknown face or a mesh or profile index out of range gives (0, 0).
/// (primitive_uv itself is in geometry/primitive.hpp, each kind's in its file.)

/// The colour at uv: `base` (the material colour) modulated by the pattern.
///  - kNone: base.
///  - kChecker: cells of side 1/scale in uv; the cell (floor(u·scale),
///    floor(v·scale)) = (i, j) is base when i + j is even (the cell at the
///    origin included), color2 when odd. Negative uv alternate the same way.
///  - kGrid: color2 on lines of total width line_width (in cells) centred on
///    the cell edges (integer u·scale or v·scale), base elsewhere.
///  - kImage: the image colour times base, component-wise; bilinear between
///    texel centres, repeating in u and v (scale not applied); u = 0 at the left
///    edge, v = 0 at the TOP edge of row 0. 1 channel is grey, 2 grey + alpha,
///    3 RGB, 4 (or more) RGBA. A missing or empty image gives base.
/// Cheap, allocation-free and thread-safe (called per pixel).
Color sample_texture(const Texture& tex, const std::vector<ImageF>& images, const Uv& uv, const Color& base);

}  // namespace raycast
