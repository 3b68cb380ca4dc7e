// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): sphere diameter
sphere(d = 9, $fn = 30);
