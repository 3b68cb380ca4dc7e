// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): polyhedron tetrahedron
polyhedron(
  points = [[0,0,0],[6,0,0],[0,6,0],[0,0,6]],
  faces = [[0,1,2],[0,3,1],[1,3,2],[0,2,3]]);
