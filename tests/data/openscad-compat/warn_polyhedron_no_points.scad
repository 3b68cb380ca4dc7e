// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): warn polyhedron no points
cube(5);
polyhedron(points = [], faces = []);
