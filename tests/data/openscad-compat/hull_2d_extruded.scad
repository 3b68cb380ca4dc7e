// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): hull 2d extruded
linear_extrude(height = 3) hull() { circle(1, $fn = 8); translate([6, 0]) square(2); }
