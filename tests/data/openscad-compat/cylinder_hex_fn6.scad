// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): cylinder hex fn6
cylinder(h = 10, r = 4, $fn = 6);
