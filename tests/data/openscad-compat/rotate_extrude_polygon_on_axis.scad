// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): rotate extrude polygon on axis
rotate_extrude($fn = 16) polygon([[0,0],[5,0],[3,4],[0,6]]);
