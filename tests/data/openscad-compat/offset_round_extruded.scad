// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): offset round extruded
linear_extrude(height = 2) offset(r = 1, $fn = 12) square(4);
