// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): linear extrude scale0 pyramid
linear_extrude(height = 6, scale = 0) square(4, center = true);
