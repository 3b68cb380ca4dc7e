// Writing a subtree of a parsed CSG tree back as OpenSCAD text, so that
// OpenSCAD itself can mesh what raycast cannot make exact (hull, minkowski,
// offset, text, twisted extrusions, surface).
#pragma once

#include <functional>
#include <string>

#include "io/scad_parser.hpp"

namespace raycast::scad {

/// The node `root` and everything below it, as CSG-tree text that OpenSCAD
/// reads back to the same tree. `file_argument` rewrites the value of every
/// `file` argument (import(), surface()): relative paths must be made
/// absolute when the text is written elsewhere than the original file.
std::string write_subtree(const Ast& ast, int root,
                          const std::function<std::string(const std::string&)>& file_argument);

/// A value as OpenSCAD text ("[1, 2.5, \"a\"]"); numbers keep every digit.
std::string write_value(const Value& value);

}  // namespace raycast::scad
