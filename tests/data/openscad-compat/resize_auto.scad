// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): resize auto
resize([12, 0, 0], auto = true) cube([3, 2, 1]);
