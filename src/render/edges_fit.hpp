// Fitting followed edges: total-least-squares lines, direct least-squares
// ellipses, and the split-and-merge segmentation of a chain of edge points
// into lines and elliptic arcs.
#pragma once

#include <span>
#include <vector>

#include "raycast/edges.hpp"

namespace raycast::edges {

/// A line through `point` with unit direction `dir`.
struct Line {
  ImagePoint point, dir;
  double max_distance = 0;  // of the fitted points from it
};

/// An ellipse c + R(rotation)·(rx cos θ, ry sin θ) (see EdgeElement).
struct Ellipse {
  ImagePoint center;
  double rx = 0, ry = 0, rotation = 0;

  ImagePoint at(double theta) const;
  /// The unit tangent at θ, in the direction of growing θ.
  ImagePoint tangent(double theta) const;
};

/// Total least squares (the principal axis of the points). Needs two
/// distinct points; returns false otherwise.
bool fit_line(std::span<const ImagePoint> points, Line& line);

/// Direct least-squares ellipse fit of Fitzgibbon, Pilu and Fisher (1999),
/// in the numerically stable form of Halíř and Flusser (1998, "Numerically
/// stable direct least squares fitting of ellipses"), on centred and scaled
/// coordinates. Returns false when the points are not close to an ellipse
/// (a line, a hyperbola) or are too few (fewer than 6).
bool fit_ellipse(std::span<const ImagePoint> points, Ellipse& ellipse);

/// The distance from p to the ellipse and the parameter θ of the nearest
/// point: Eberly's robust method ("Distance from a point to an ellipse, an
/// ellipsoid, or a hyperellipsoid", Geometric Tools, 2013), by bisection.
double ellipse_distance(const Ellipse& e, ImagePoint p, double& theta);

/// One fitted piece of a chain: points [first, last] of the chain.
struct Piece {
  EdgeElement element;
  Line line;        // kLine: the fitted line
  Ellipse ellipse;  // kArc: the fitted ellipse
  int first = 0, last = 0;
};

struct FitLimits {
  double tolerance = 0.5;   // pixels
  double max_radius = 1e5;  // larger ellipses are not accepted as arcs (pixels)
};

/// Splits a chain of edge points into lines and arcs, each within the
/// tolerance of its points: Douglas and Peucker's split at the farthest
/// point (Cartographica 10(2), 1973), first to a strict tolerance that only
/// true lines and conics meet, then a merge of neighbours that fit one
/// element together. A closed chain may come back as one closed ellipse
/// (first 0, last n); otherwise it is opened at a point far from point 0 and
/// its pieces' index ranges may wrap past the last point (first > last).
/// Corners between two lines are put at the intersection of the lines, and a
/// line running into an arc ends where the arc does.
std::vector<Piece> fit_chain(std::span<const ImagePoint> points, bool closed, const FitLimits& limits);

/// Tries to fit the points as one arc within the tolerance; the points must
/// advance monotonically along the ellipse. `closed`: the points go once
/// around it and the arc is the whole ellipse.
bool fit_arc(std::span<const ImagePoint> points, bool closed, const FitLimits& limits, Piece& piece);
/// Tries to fit the points as one line within the tolerance.
bool fit_segment(std::span<const ImagePoint> points, const FitLimits& limits, Piece& piece);

/// Moves one end of a fitted piece to (the point of the piece nearest) p:
/// `at_end` false moves the start, true the end.
void move_piece_end(Piece& piece, bool at_end, ImagePoint p);
/// The unit tangent of the piece at one end, pointing away from the piece
/// (out of its end), and that end's point.
ImagePoint piece_end_direction(const Piece& piece, bool at_end);

}  // namespace raycast::edges
