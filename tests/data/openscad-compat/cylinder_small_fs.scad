// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): cylinder small fs
cylinder(h = 2, r = 1, $fs = 0.1);
