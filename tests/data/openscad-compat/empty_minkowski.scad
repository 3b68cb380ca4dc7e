// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): empty minkowski
minkowski() {}
