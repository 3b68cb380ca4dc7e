// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): rotate extrude default facets
rotate_extrude() translate([10, 0]) square(2);
