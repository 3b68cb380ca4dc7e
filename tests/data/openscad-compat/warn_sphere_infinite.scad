// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): warn sphere infinite
cube(5);
translate([10, 0, 0]) sphere(r = 1 / 0);
