// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): linear extrude twist scale0
linear_extrude(height = 10, twist = 120, slices = 6, scale = 0) square(4, center = true);
