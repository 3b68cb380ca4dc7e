// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): multmatrix shear
multmatrix([[1, 0.5, 0, 0], [0, 1, 0.3, 0], [0, 0, 1, 0], [0, 0, 0, 1]]) cube(4);
