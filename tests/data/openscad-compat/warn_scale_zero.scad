// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): warn scale zero
cube(5);
scale([0, 1, 1]) cube(1);
