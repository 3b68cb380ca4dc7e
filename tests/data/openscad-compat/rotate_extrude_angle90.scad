// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): rotate extrude angle90
rotate_extrude(angle = 90, $fn = 24) translate([3, 0]) square([2, 4]);
