// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): resize sphere
resize([10, 6, 4]) sphere(5, $fn = 24);
