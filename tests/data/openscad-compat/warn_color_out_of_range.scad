// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): warn color out of range
color([2, -1, 0.5]) cube(2);
