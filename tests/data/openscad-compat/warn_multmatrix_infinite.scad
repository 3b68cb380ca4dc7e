// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): warn multmatrix infinite
cube(5);
multmatrix([[1, 0, 0, 20], [0, 1, 0, 0], [0, 0, 1 / 0, 0], [0, 0, 0, 1]]) cube(1);
