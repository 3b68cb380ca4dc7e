// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): color cube
color("red") cube(4);
color([0, 0.5, 1, 0.5]) translate([6, 0, 0]) cube(2);
