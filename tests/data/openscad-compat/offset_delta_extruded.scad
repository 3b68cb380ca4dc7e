// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): offset delta extruded
linear_extrude(height = 2) offset(delta = 1) square(4);
