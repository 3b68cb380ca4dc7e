// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): difference drilled
difference() { cube(10, center = true); cylinder(h = 12, r = 3, center = true, $fn = 24); }
