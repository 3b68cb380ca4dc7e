// Splitting a planar polygon into triangles.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "math/vec.hpp"

namespace raycast {

/// Appends triangles covering the polygon `face` (indices into `points`):
/// a fan from the first point when the polygon is convex, otherwise ear
/// clipping in the polygon's plane (Meisters 1975, "Polygons have ears"), so
/// that a concave polygon is covered exactly — which an open surface needs
/// (a closed mesh's parity would cancel a fan's overlaps, a surface's first
/// hit would not). A polygon that is degenerate or crosses itself, where no
/// ear is found, is finished as a fan.
void triangulate_polygon(std::span<const Vec3> points, std::span<const uint32_t> face,
                         std::vector<std::array<uint32_t, 3>>& out);

/// A polyhedron face split as OpenSCAD 2021.01 splits it, which decides the
/// volume where the face is not planar (PolysetUtils::tessellate_faces →
/// GeometryUtils::tessellatePolygonWithHoles → libtess2 with
/// TESS_CONSTRAINED_DELAUNAY_TRIANGLES). `face` is listed as polyhedron()
/// lists it (clockwise seen from outside); OpenSCAD reverses it first, and
/// the direction matters (it picks libtess2's projected t axis). Repeated
/// consecutive points are dropped; the face is projected as libtess2 projects it (the normal from
/// the longest extent and the widest triangle on it, then the axis-aligned
/// plane across that normal's largest component); a face monotone along the
/// first projected axis is split by libtess2's monotone-region rule (from
/// the rightmost point leftwards, a fan at the leftmost), and the triangles
/// are then flipped until every inner edge has opposite angles summing to
/// less than π + 0.01 (libtess2's tesedgeIsLocallyDelaunay). A face that is
/// not monotone there (libtess2 would first cut it by its sweep) is ear
/// clipped, then flipped the same way. Triangles keep the face's winding.
void triangulate_face_as_openscad(std::span<const Vec3> points, std::span<const uint32_t> face,
                                  std::vector<std::array<uint32_t, 3>>& out);

}  // namespace raycast
