// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): minkowski cube cylinder
minkowski() { cube(3); cylinder(r = 1, h = 1, $fn = 6); }
