// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): linear extrude centered
linear_extrude(height = 5, center = true) translate([1, 1]) square(2);
