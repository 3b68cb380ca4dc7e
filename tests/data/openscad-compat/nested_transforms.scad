// raycast OpenSCAD compatibility corpus (CC0 1.0, public domain): nested transforms
translate([5, 0, 0]) rotate([30, 20, 10]) scale([1, 2, 0.5])
  translate([0, 1, 0]) rotate(45, [1, 1, 0]) cube([3, 2, 4], center = true);
