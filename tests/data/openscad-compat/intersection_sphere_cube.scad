// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): intersection sphere cube
intersection() { cube(8, center = true); sphere(5, $fn = 30); }
