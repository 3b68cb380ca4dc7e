// raycast — errors reported to the user.
#pragma once

#include <stdexcept>
#include <string>

namespace raycast {

/// A place in an input file: 1-based line and column. line == 0 means "the
/// file as a whole" (a missing file, an empty scene).
struct FileLoc {
  std::string file;
  int line = 0;
  int column = 0;
};

/// Bad user input (a scene, a mesh, a flag value). what() reads
/// "FILE:LINE:COL: message", the form the CLI prints after "raycast: error: ".
class Error : public std::runtime_error {
 public:
  Error(FileLoc loc, const std::string& message);
  explicit Error(const std::string& message);  // no location: just the message

  const FileLoc& loc() const { return loc_; }
  const std::string& message() const { return message_; }

 private:
  FileLoc loc_;
  std::string message_;
};

}  // namespace raycast
