// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): frustum centered
cylinder(h = 8, r1 = 2, r2 = 6, center = true, $fn = 40);
