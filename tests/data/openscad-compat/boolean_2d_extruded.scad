// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): boolean 2d extruded
linear_extrude(height = 3) difference() { square(6); translate([3, 3]) circle(2, $fn = 10); }
