// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): polyhedron inside out
// Its faces are listed counter-clockwise seen from outside, against OpenSCAD's convention.
polyhedron(
  points = [[0,0,0],[6,0,0],[0,6,0],[0,0,6]],
  faces = [[0,2,1],[0,1,3],[1,2,3],[0,3,2]]);
