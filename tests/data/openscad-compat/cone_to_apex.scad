// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): cone to apex
cylinder(h = 10, r1 = 5, r2 = 0, $fn = 24);
