// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): rotate extrude square
rotate_extrude($fn = 32) translate([5, 0]) square([2, 3]);
