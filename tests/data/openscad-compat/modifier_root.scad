// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): modifier root
cube(5);
!translate([10, 0, 0]) sphere(2, $fn = 10);
