// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): cylinder fa fs
cylinder(h = 5, r = 15, $fa = 5, $fs = 0.5);
