// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): for loop cubes
for (i = [0 : 4]) translate([i * 3, 0, 0]) cube([2, 2, i + 1]);
