// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): polyhedron triangles keyword
polyhedron(
  points = [[0,0,0],[5,0,0],[0,5,0],[0,0,5]],
  triangles = [[0,1,2],[0,3,1],[1,3,2],[0,2,3]]);
