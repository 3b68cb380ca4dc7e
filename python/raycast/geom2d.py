"""2-D queries: point in polygon (even-odd and non-zero winding, multi-contour
and self-intersecting polygons), first hit of rays among segments through a
BVH, and the visibility polygon of a point among segments."""
from ._raycast.geom2d import SegmentBvh, contains, crossing_count, visibility_polygon, winding_number

__all__ = ["SegmentBvh", "contains", "crossing_count", "visibility_polygon", "winding_number"]
