// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): rotate extrude touching axis
rotate_extrude($fn = 20) square([4, 6]);
