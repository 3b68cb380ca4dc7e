// raycast — triangle mesh readers: STL (ASCII and binary), OBJ, PLY (ASCII,
// binary little and big endian) and OFF. Written for hostile input: every
// count is checked against the limits and against what the rest of the file
// could hold before anything is allocated, and every error names the place
// (FILE:LINE:COL for text, "at byte N" for binary data).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "geometry/mesh_data.hpp"  // MeshData, what the readers return

namespace raycast {

enum class MeshFormat { kStl, kObj, kPly, kOff };

/// Bounds on what a reader accepts; a file beyond them is an Error, found
/// before the memory is allocated.
struct MeshLimits {
  uint64_t max_file_bytes = uint64_t{1} << 30;
  uint64_t max_triangles = 50'000'000;
  uint64_t max_vertices = 50'000'000;  // as declared by a header (PLY, OFF) or read (OBJ, STL)
};

/// The format for a file name's extension (.stl, .obj, .ply, .off; any
/// case), or nothing.
std::optional<MeshFormat> mesh_format_for_path(std::string_view path);

/// "stl", "obj", "ply" or "off".
std::string_view mesh_format_name(MeshFormat format);

/// Parses a whole file's bytes. Throws raycast::Error naming `file_name`.
/// STL vertices are merged when their positions are equal (an STL file lists
/// each triangle's corners separately), so that the result is indexed and its
/// closedness can be judged. A triangle that uses one vertex twice (zero
/// area, common in exported STL) is left out; other triangles keep their
/// face numbers.
MeshData read_mesh(std::string_view bytes, MeshFormat format, const std::string& file_name,
                   const MeshLimits& limits = {});

/// Reads a file (refusing one over max_file_bytes, or not a regular file,
/// before reading it) and parses it in the format its extension names.
MeshData read_mesh_file(const std::string& path, const MeshLimits& limits = {});

}  // namespace raycast
