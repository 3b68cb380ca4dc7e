// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): hull spheres
hull() { sphere(2, $fn = 12); translate([8, 0, 0]) sphere(3, $fn = 12); }
