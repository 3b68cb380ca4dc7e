// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): cube size vector
cube([10, 20, 5]);
