// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): polyhedron nonplanar top
// A box whose top quad is warped: corner 6 is lifted, so the quad is not planar.
polyhedron(
  points = [[0,0,0],[10,0,0],[10,10,0],[0,10,0],[0,0,5],[10,0,5],[10,10,8],[0,10,5]],
  faces = [[0,1,2,3],[4,7,6,5],[0,4,5,1],[1,5,6,2],[2,6,7,3],[3,7,4,0]]);
