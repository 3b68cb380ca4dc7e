// Faceting round primitives exactly as OpenSCAD 2021.01 does: its fragment
// rule ($fn, $fa, $fs) and its vertex placement for circle, cylinder (and
// cone), sphere, rotate_extrude and linear_extrude (twist = 0). The meshes
// are closed and outward, with the vertices OpenSCAD makes, so that a ray
// cast of them weighs what OpenSCAD's own STL export weighs. See
// docs/facets.md for the rules and how they were checked against openscad.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "geometry/mesh_data.hpp"  // MeshData: vertices, triangles, face_of
#include "math/vec.hpp"

namespace raycast {

/// A 2-D point (outlines of circle, square, polygon; the (radius, z) plane
/// of rotate_extrude).
struct Vec2 {
  double x = 0, y = 0;
  constexpr bool operator==(const Vec2&) const = default;
};

/// OpenSCAD's GRID_FINE (2^-20): a radius below it gets 3 fragments.
inline constexpr double kOpenscadGridFine = 0.00000095367431640625;

/// sin and cos of an angle in degrees as OpenSCAD computes them
/// (degree_trig.cc): exact at multiples of 30 and 45 degrees (0, ±0.5, ±1,
/// √½, √¾), std::sin/std::cos of the reduced angle otherwise.
double openscad_sin_degrees(double degrees);
double openscad_cos_degrees(double degrees);

/// The number of fragments of a full circle of radius r
/// (Calc::get_fragments_from_r, calc.cc): 3 for r < GRID_FINE or a
/// non-finite $fn; int($fn) (at least 3) when $fn > 0; otherwise
/// ceil(max(min(360/$fa, 2πr/$fs), 5)).
int openscad_fragments(double r, double fn, double fs, double fa);

/// circle(r): `fragments` points at 360·i/fragments degrees from +x,
/// counter-clockwise (primitives.cc, CIRCLE and generate_circle). Empty for
/// r <= 0 or a non-finite r.
std::vector<Vec2> openscad_circle(double r, int fragments);

/// cylinder(h, r1, r2, center): a circle of r1 at the bottom (z = 0 or −h/2)
/// and of r2 at the top, each with `fragments` points at the same angles as
/// circle(); a radius of 0 is one apex point (a cone). Empty unless h > 0,
/// r1, r2 >= 0 and one of them > 0 (as OpenSCAD). `fragments` comes from
/// openscad_fragments(max(r1, r2), ...).
MeshData openscad_cylinder_mesh(double r1, double r2, double h, bool center, int fragments);

/// sphere(r): (fragments + 1) / 2 rings, ring i at polar angle
/// 180·(i + 0.5)/rings degrees from +z (radius r·sin, height r·cos), each a
/// circle of `fragments` points; the first and last rings are flat caps.
/// `fragments` comes from openscad_fragments(r, ...). Empty for r <= 0.
MeshData openscad_sphere_mesh(double r, int fragments);

/// rotate_extrude's number of fragments (GeometryEvaluator.cc,
/// rotatePolygon): max(1, floor(openscad_fragments(max_r, ...)·|angle|/360)),
/// where max_r is max(x) − min(x) over the outline with min and max started
/// at 0 (the largest |x| for an outline on one side of the axis), and
/// angle is rotate_extrude's angle (one <= −360 or > 360 is 360, as
/// rotateextrude.cc makes it).
int openscad_rotate_extrude_fragments(double max_r, double angle, double fn, double fs, double fa);

/// rotate_extrude(angle) of `loops` (outlines in the plane x = radius,
/// y = z, combined even-odd; all x >= 0 or all x <= 0): each outline point
/// (x, y) is swept to (x·sin a, x·cos a, y) at a = −90 + 360·j/n degrees for
/// angle = 360 (starting on −X), else a = 90 − j·angle/n for j = 0..n
/// (starting on +X, turning counter-clockwise seen from +z for angle > 0),
/// with flat end caps when angle != 360. Each loop becomes its own closed
/// shell, outward for an outline at even nesting depth and inward for a
/// hole, so the signed volume and the crossing parity both give the
/// even-odd solid. Points on the axis are one vertex each. An angle <= −360
/// or > 360 is 360, as OpenSCAD makes it; angle = 0 gives an empty mesh.
MeshData openscad_rotate_extrude_mesh(const std::vector<std::vector<Vec2>>& loops, double angle_degrees,
                                      int fragments);

/// linear_extrude's number of slices with twist = 0 and no explicit
/// `slices` (GeometryEvaluator.cc, extrudePolygon; Calc::get_diagonal_slices):
/// 1 when scale.x == scale.y; otherwise, with d the largest |v − scale·v|
/// over the outline points, 1 when d < GRID_FINE or $fn is not finite,
/// max(int($fn), 1) when $fn > 0, else max(ceil(√(d² + height²)/$fs), 1).
int openscad_linear_extrude_slices(const std::vector<std::vector<Vec2>>& loops, double height, Vec2 scale,
                                   double fn, double fs);

/// linear_extrude(height, center, scale, slices) with twist = 0 of `loops`
/// (combined even-odd, either orientation; repeated and collinear points
/// are dropped, as OpenSCAD's Clipper sanitising does): level k of
/// `slices` + 1 holds every outline point scaled about the origin by
/// 1 − (1 − scale)·k/slices at z = h1 + (h2 − h1)·k/slices (h1, h2 = 0, h or
/// ±h/2); side quads are split along the shorter diagonal as OpenSCAD's
/// add_slice does (ties by the loop's sign); caps are triangulated per loop
/// with triangulate_polygon. scale = (0, 0) ends in one apex point. Each loop
/// is its own closed shell, outward for an outline and inward for a hole.
/// Empty for height <= 0.
MeshData openscad_linear_extrude_mesh(const std::vector<std::vector<Vec2>>& loops, double height, bool center,
                                      Vec2 scale, int slices = 1);

/// The signed volume enclosed by triangles (divergence theorem): positive
/// for a closed, outward mesh.
double mesh_volume(std::span<const Vec3> vertices, std::span<const std::array<uint32_t, 3>> triangles);
inline double mesh_volume(const MeshData& mesh) { return mesh_volume(mesh.vertices, mesh.triangles); }

/// The loops as OpenSCAD 2021.01's Clipper step leaves their points
/// (ClipperUtils, CLIPPER_SCALE = 2^16): each coordinate truncated towards
/// zero to a multiple of 2^-16 (1/3 becomes 0.333328). OpenSCAD does this
/// to every polygon(), to the result of any 2-D boolean (and the implicit
/// union of several children of an extrusion), and to a sanitised outline
/// under a mirroring transform; a lone circle() or square() under
/// translate/rotate/scale keeps its exact points. Apply it where OpenSCAD
/// would, before the extrusions, for OpenSCAD's exact vertices (the volume
/// changes by O(2^-16·perimeter)).
std::vector<std::vector<Vec2>> openscad_clipper_snap(const std::vector<std::vector<Vec2>>& loops);

/// The loops with repeated points (consecutive, and last = first) and
/// collinear points removed, loops left with fewer than 3 points dropped,
/// and each oriented counter-clockwise at even nesting depth (outlines) and
/// clockwise at odd depth (holes), as Clipper leaves them.
std::vector<std::vector<Vec2>> openscad_clean_loops(const std::vector<std::vector<Vec2>>& loops);

}  // namespace raycast
