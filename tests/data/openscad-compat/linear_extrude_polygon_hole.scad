// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): linear extrude polygon hole
linear_extrude(height = 2)
  polygon(points = [[0,0],[10,0],[10,10],[0,10],[3,3],[7,3],[7,7],[3,7]],
          paths = [[0,1,2,3],[4,5,6,7]]);
