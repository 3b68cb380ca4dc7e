// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): linear extrude scale xy slices
linear_extrude(height = 8, scale = [0.3, 1.5], slices = 7) square(3, center = true);
