// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): linear extrude scale xy
linear_extrude(height = 8, scale = [2, 0.5]) circle(r = 2, $fn = 12);
