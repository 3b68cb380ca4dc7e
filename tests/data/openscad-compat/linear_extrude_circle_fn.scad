// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): linear extrude circle fn
linear_extrude(height = 6) circle(r = 3, $fn = 9);
