// The GDAL table of gdal_lazy.hpp: libgdal opened by its soname (the one the
// build found, RAYCAST_GDAL_SONAME) on first use.
#define RAYCAST_GDAL_LAZY_TABLE  // the functions by their own names here
#include "terrain/gdal_lazy.hpp"

#include <dlfcn.h>
#include <fmt/format.h>

#include <mutex>
#include <raycast/error.hpp>
#include <string>

#ifndef RAYCAST_GDAL_SONAME
#define RAYCAST_GDAL_SONAME "libgdal.so"
#endif

namespace raycast::terrain::gdal_lazy {

namespace {
#define RAYCAST_GDAL_NAME(name) #name,
constexpr const char* kNames[] = {RAYCAST_GDAL_FUNCTIONS(RAYCAST_GDAL_NAME)};
#undef RAYCAST_GDAL_NAME
}  // namespace

const Api& api() {
  static Api table;
  static std::string failure;
  static std::once_flag once;
  std::call_once(once, [] {
    // Never closed: GDAL's drivers stay registered for the process.
    void* lib = dlopen(RAYCAST_GDAL_SONAME, RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
      const char* why = dlerror();
      failure = fmt::format("cannot open GDAL ({}), which reads height maps: {}", RAYCAST_GDAL_SONAME,
                            why ? why : "unknown error");
      return;
    }
    Api t;
    size_t i = 0;
    bool ok = true;
    // Each member takes the symbol of its name (the order of kNames).
#define RAYCAST_GDAL_RESOLVE(name)                                                        \
  if (ok) {                                                                               \
    void* sym = dlsym(lib, kNames[i]);                                                    \
    if (!sym) {                                                                           \
      failure = fmt::format("GDAL ({}) has no function {}", RAYCAST_GDAL_SONAME, kNames[i]); \
      ok = false;                                                                         \
    }                                                                                     \
    t.name = reinterpret_cast<decltype(t.name)>(sym);                                     \
    ++i;                                                                                  \
  }
    RAYCAST_GDAL_FUNCTIONS(RAYCAST_GDAL_RESOLVE)
#undef RAYCAST_GDAL_RESOLVE
    if (ok) table = t;
  });
  if (!failure.empty()) throw Error(failure);
  return table;
}

}  // namespace raycast::terrain::gdal_lazy
