// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): linear extrude square
linear_extrude(height = 4) square([3, 5]);
