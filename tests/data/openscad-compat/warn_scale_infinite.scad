// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): warn scale infinite
cube(5);
scale([1, 1, 1 / 0]) cube(1);
