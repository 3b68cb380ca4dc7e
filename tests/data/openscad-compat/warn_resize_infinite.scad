// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): warn resize infinite
cube(5);
resize([1 / 0, 2, 2]) sphere(1);
