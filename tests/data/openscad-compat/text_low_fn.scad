// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): text low fn
linear_extrude(height = 1) text("OpenSCAD", size = 8, font = "Liberation Sans", $fn = 4);
