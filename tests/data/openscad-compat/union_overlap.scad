// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): union overlap
union() { cube(6); translate([3, 3, 3]) cube(6); }
