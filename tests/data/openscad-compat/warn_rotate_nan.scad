// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): warn rotate nan
cube(5);
rotate([0 / 0, 0, 0]) translate([10, 0, 0]) cube(1);
