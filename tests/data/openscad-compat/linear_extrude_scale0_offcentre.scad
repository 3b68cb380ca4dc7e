// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): linear extrude scale0 offcentre
linear_extrude(height = 5, scale = 0) translate([2, 1]) square(3);
