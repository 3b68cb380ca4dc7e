// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): rotate extrude angle270
rotate_extrude(angle = 270, $fn = 36) translate([4, 0]) circle(r = 1.5, $fn = 12);
