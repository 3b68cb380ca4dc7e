// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): text default
linear_extrude(height = 2) text("Ray", size = 10, font = "Liberation Sans");
