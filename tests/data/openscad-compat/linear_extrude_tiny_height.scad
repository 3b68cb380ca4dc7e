// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): linear extrude tiny height
linear_extrude(height = 0.001) square(10);
