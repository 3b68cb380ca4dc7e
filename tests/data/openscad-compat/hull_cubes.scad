// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): hull cubes
hull() { cube(2); translate([5, 5, 5]) cube(1); }
