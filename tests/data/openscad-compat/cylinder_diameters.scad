// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): cylinder diameters
cylinder(h = 3, d1 = 10, d2 = 4);
