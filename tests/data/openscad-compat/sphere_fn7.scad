// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): sphere fn7
sphere(r = 5, $fn = 7);
