// An angle bracket with a gusset and countersunk mounting holes, as an
// OpenSCAD program: raycast runs openscad to evaluate it, then casts the
// CSG tree exactly. Try:
//   raycast render examples/openscad/bracket.scad -o bracket.png
//   raycast mass examples/openscad/bracket.scad -D thickness=6
//   raycast mass examples/openscad/bracket.scad --facets openscad   (OpenSCAD's own polygons)
width = 40;      // along x
leg = 50;        // both legs
thickness = 5;
hole_d = 6.5;

module countersunk_hole() {
  translate([0, 0, -1]) cylinder(d = hole_d, h = thickness + 2);
  translate([0, 0, thickness - hole_d / 2]) cylinder(d1 = hole_d, d2 = 2 * hole_d, h = hole_d / 2 + 0.01);
}

module gusset() {
  // A triangle in the y-z plane, extruded across x.
  translate([width / 2 - thickness / 2, 0, 0]) rotate([90, 0, 90])
    linear_extrude(height = thickness)
      polygon([[thickness, thickness], [leg * 0.6, thickness], [thickness, leg * 0.6]]);
}

difference() {
  union() {
    cube([width, leg, thickness]);                  // the base leg
    cube([width, thickness, leg]);                  // the upright leg
    gusset();
  }
  for (x = [width / 4, 3 * width / 4]) {
    translate([x, leg * 0.7, 0]) countersunk_hole();
    translate([x, 0, leg * 0.7]) rotate([-90, 0, 0]) countersunk_hole();
  }
  // A hex recess for a captive M6 nut under the base ($fn = 6: a hexagon).
  translate([width / 2, leg * 0.7 + 10, -0.01]) cylinder(r = 5.8, h = 3, $fn = 6);
}
