// libFuzzer target: raycast volume's scan readers (src/volume/readers.cpp)
// on NIfTI-1/2, NRRD and MetaImage files. The first byte picks the format
// (and, for the text headers, whether the voxels are attached or in a
// detached data file named by the header); the rest is the file. Any input
// either reads or throws raycast::Error naming the file; a volume that reads
// has the sizes its header promised, every voxel finite, and an invertible
// affine with finite entries. Anything else — a crash, a sanitizer report,
// another exception, a hang, an allocation the header asked for before its
// sizes were checked — is a bug.
#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "raycast/error.hpp"
#include "raycast/volume.hpp"

namespace {

[[noreturn]] void fail(const char* what, const std::string& file) {
  std::fprintf(stderr, "\n==== raycast fuzz: %s (%s)\n", what, file.c_str());
  std::abort();
}

const std::string& scratch() {
  static const std::string dir = [] {
    const char* tmp = std::getenv("TMPDIR");
    std::string d = std::string(tmp != nullptr ? tmp : "/tmp") + "/raycast_fuzz_volume_" + std::to_string(getpid());
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

void write_file(const std::string& path, const uint8_t* data, size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace raycast::volume;
  if (size < 1) return 0;
  // Extensions: what read_volume dispatches on.
  static const char* const kNames[] = {"f.nii", "f.nii.gz", "f.nrrd", "f.nhdr", "f.mha", "f.mhd"};
  const int pick = data[0] % 6;
  const std::string file = scratch() + "/" + kNames[pick];
  // A detached header's data file: a fixed 4 KiB of bytes, under the names a header may give.
  static bool detached_written = false;
  if (!detached_written) {
    std::string bytes(4096, '\0');
    for (size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<char>((i * 2654435761u) >> 13);
    for (const char* n : {"f.raw", "data.raw", "f.raw.gz", "f.zraw"}) {
      std::ofstream out(scratch() + "/" + n, std::ios::binary | std::ios::trunc);
      out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    }
    detached_written = true;
  }
  write_file(file, data + 1, size - 1);
  ReadOptions options;
  options.max_voxels = uint64_t{1} << 18;  // small volumes only: the fuzzer must not spend its time allocating
  Volume v;
  try {
    v = read_volume(file, options);
  } catch (const raycast::Error& e) {
    if (e.loc().file.find(scratch()) != 0 || e.message().empty()) fail("an error without the file's name", file);
    return 0;
  }
  if (v.nx < 1 || v.ny < 1 || v.nz < 1) fail("a volume without voxels", file);
  if (v.data.size() != v.voxel_count()) fail("voxel count differs from the dimensions", file);
  if (v.voxel_count() > options.max_voxels) fail("more voxels than the limit", file);
  for (float x : v.data)
    if (!std::isfinite(x)) fail("a voxel not finite", file);
  for (const auto& row : v.affine)
    for (double a : row)
      if (!std::isfinite(a)) fail("an affine entry not finite", file);
  for (int a = 0; a < 3; ++a)
    if (!(v.spacing(a) > 0)) fail("a spacing not positive", file);
  return 0;
}
