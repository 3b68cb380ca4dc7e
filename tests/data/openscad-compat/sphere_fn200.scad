// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): sphere fn200
sphere(r = 10, $fn = 200);
