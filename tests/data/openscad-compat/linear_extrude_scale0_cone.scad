// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): linear extrude scale0 cone
linear_extrude(height = 5, scale = 0) circle(r = 3, $fn = 16);
