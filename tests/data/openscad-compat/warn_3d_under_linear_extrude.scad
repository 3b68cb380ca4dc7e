// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): warn 3d under linear extrude
linear_extrude(height = 2) { square(3); cube(1); }
