// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): warn 3d under rotate extrude
rotate_extrude($fn = 12) { translate([3, 0]) square(1); sphere(1); }
