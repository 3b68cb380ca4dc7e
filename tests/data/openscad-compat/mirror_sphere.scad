// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): mirror sphere
mirror([1, 1, 0]) translate([4, 0, 0]) sphere(2, $fn = 16);
