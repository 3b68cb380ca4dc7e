// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): minkowski cube sphere
minkowski() { cube([6, 4, 2]); sphere(1, $fn = 8); }
