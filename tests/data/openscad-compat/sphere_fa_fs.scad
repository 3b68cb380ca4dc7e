// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): sphere fa fs
sphere(r = 20, $fa = 6, $fs = 1);
