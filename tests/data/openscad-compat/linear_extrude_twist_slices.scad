// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): linear extrude twist slices
linear_extrude(height = 10, twist = 90, slices = 8) square(4, center = true);
