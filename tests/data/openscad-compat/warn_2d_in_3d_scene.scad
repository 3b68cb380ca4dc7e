// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): warn 2d in 3d scene
cube(5);
square(3);
