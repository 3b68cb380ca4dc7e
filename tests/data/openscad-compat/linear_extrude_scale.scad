// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): linear extrude scale
linear_extrude(height = 10, scale = 0.5) square(4, center = true);
