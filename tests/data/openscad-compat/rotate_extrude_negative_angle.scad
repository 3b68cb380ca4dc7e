// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): rotate extrude negative angle
rotate_extrude(angle = -120, $fn = 30) translate([2, 0]) square([3, 1]);
