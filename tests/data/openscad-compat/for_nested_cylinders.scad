// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): for nested cylinders
for (i = [0 : 2], j = [0 : 3]) translate([i * 5, j * 5, 0]) cylinder(h = 2 + i, r = 1.5, $fn = 8);
