// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): for list spheres
for (p = [[0, 0, 0], [5, 1, 0], [2, 6, 3]]) translate(p) sphere(1.5, $fn = 12);
