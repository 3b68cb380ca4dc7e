// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): modifier disable
cube(5);
*translate([10, 0, 0]) cube(5);
