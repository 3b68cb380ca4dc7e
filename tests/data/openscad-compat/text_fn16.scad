// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): text fn16
linear_extrude(height = 1.5) text("g&8", size = 12, font = "Liberation Sans", $fn = 16);
