// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): linear extrude scale x0 ridge
linear_extrude(height = 4, scale = [0, 1]) square(4, center = true);
