// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): sphere default facets
sphere(10);
