// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): rotate extrude torus
rotate_extrude($fn = 40) translate([6, 0]) circle(r = 2, $fn = 20);
