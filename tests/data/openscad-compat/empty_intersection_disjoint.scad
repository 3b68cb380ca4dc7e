// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): empty intersection disjoint
intersection() { cube(1); translate([5, 0, 0]) cube(1); }
