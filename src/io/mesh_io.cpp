// Mesh readers: the format by a file's extension, the checks every format
// shares, and the dispatch to one reader per format (mesh_stl.cpp,
// mesh_obj.cpp, mesh_ply.cpp, mesh_off.cpp, over the text cursor of
// text_cursor.hpp).
#include "io/mesh_io.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "io/mesh_readers.hpp"
#include "raycast/error.hpp"

namespace raycast {

using mesh_readers::fail_file;
using text::iequals;

std::optional<MeshFormat> mesh_format_for_path(std::string_view path) {
  const size_t slash = path.find_last_of('/');
  const size_t dot = path.find_last_of('.');
  if (dot == std::string_view::npos || (slash != std::string_view::npos && dot < slash)) return std::nullopt;
  const std::string_view ext = path.substr(dot + 1);
  if (iequals(ext, "stl")) return MeshFormat::kStl;
  if (iequals(ext, "obj")) return MeshFormat::kObj;
  if (iequals(ext, "ply")) return MeshFormat::kPly;
  if (iequals(ext, "off")) return MeshFormat::kOff;
  return std::nullopt;
}

std::string_view mesh_format_name(MeshFormat format) {
  switch (format) {
    case MeshFormat::kStl:
      return "stl";
    case MeshFormat::kObj:
      return "obj";
    case MeshFormat::kPly:
      return "ply";
    case MeshFormat::kOff:
      return "off";
  }
  return "?";
}

MeshData read_mesh(std::string_view bytes, MeshFormat format, const std::string& file_name,
                   const MeshLimits& limits) {
  if (bytes.empty()) fail_file(file_name, "the file is empty");
  if (bytes.size() > limits.max_file_bytes)
    fail_file(file_name, fmt::format("the file is {} bytes, more than the limit of {}", bytes.size(),
                                     limits.max_file_bytes));
  MeshData mesh;
  switch (format) {
    case MeshFormat::kStl:
      mesh = mesh_readers::read_stl(bytes, file_name, limits);
      break;
    case MeshFormat::kObj:
      mesh = mesh_readers::read_obj(bytes, file_name, limits);
      break;
    case MeshFormat::kPly:
      mesh = mesh_readers::read_ply(bytes, file_name, limits);
      break;
    case MeshFormat::kOff:
      mesh = mesh_readers::read_off(bytes, file_name, limits);
      break;
  }
  if (mesh.triangles.empty())
    fail_file(file_name,
              fmt::format("the file has no faces ({} vertices, no triangles)", mesh.vertices.size()));
  return mesh;
}

MeshData read_mesh_file(const std::string& path, const MeshLimits& limits) {
  const std::optional<MeshFormat> format = mesh_format_for_path(path);
  if (!format) {
    const size_t dot = path.find_last_of('.');
    const size_t slash = path.find_last_of('/');
    const std::string ext =
        dot == std::string::npos || (slash != std::string::npos && dot < slash) ? "" : path.substr(dot);
    fail_file(path, fmt::format("format '{}' is not supported (supported: stl, obj, ply, off)", ext));
  }
  // Size and kind first: no reading of a device, a FIFO or a huge file.
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status))
    fail_file(path,
              fmt::format("cannot open file: {}", ec ? ec.message() : std::string(std::strerror(ENOENT))));
  if (std::filesystem::is_directory(status)) fail_file(path, "cannot open file: it is a directory");
  if (!std::filesystem::is_regular_file(status)) fail_file(path, "cannot open file: not a regular file");
  const uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec) fail_file(path, fmt::format("cannot open file: {}", ec.message()));
  if (size > limits.max_file_bytes)
    fail_file(path,
              fmt::format("the file is {} bytes, more than the limit of {}", size, limits.max_file_bytes));
  errno = 0;
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f)
    fail_file(path, fmt::format("cannot open file: {}", errno ? std::strerror(errno) : "unknown reason"));
  std::string bytes(static_cast<size_t>(size), '\0');
  const size_t got = std::fread(bytes.data(), 1, bytes.size(), f);
  const bool failed = std::ferror(f) != 0;
  std::fclose(f);
  if (failed) fail_file(path, "cannot read file");
  bytes.resize(got);
  return read_mesh(bytes, *format, path, limits);
}

}  // namespace raycast
