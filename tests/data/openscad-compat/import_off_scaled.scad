// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): import off scaled
scale(2) import("tetra.off");
