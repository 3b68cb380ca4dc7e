// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): linear extrude scale y0 polygon
linear_extrude(height = 3, scale = [1, 0]) polygon([[0,0],[5,0],[4,3],[1,4]]);
