// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): cube centered
cube(7, center = true);
