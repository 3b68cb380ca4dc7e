#include "sdl_library.hpp"

#include <dlfcn.h>
#include <fmt/format.h>

#include <cstdlib>
#include <raycast/error.hpp>

namespace raycast::cli {

namespace {

// The library's soname: what Debian's libsdl2-2.0-0 installs (and any
// SDL2 build of the same ABI).
constexpr const char* kSoname = "libSDL2-2.0.so.0";

SdlLibrary open_sdl() {
  void* lib = dlopen(kSoname, RTLD_NOW | RTLD_LOCAL);
  if (!lib) throw Error(fmt::format("view: cannot load SDL2 ({}): {}", kSoname, dlerror()));
  SdlLibrary s{};
  auto bind = [&](auto& fn, const char* name) {
    void* symbol = dlsym(lib, name);
    if (!symbol) throw Error(fmt::format("view: {} lacks {}: is it SDL 2?", kSoname, name));
    fn = reinterpret_cast<std::remove_reference_t<decltype(fn)>>(symbol);
  };
  bind(s.SetHint, "SDL_SetHint");
  bind(s.Init, "SDL_Init");
  bind(s.Quit, "SDL_Quit");
  bind(s.GetError, "SDL_GetError");
  bind(s.RegisterEvents, "SDL_RegisterEvents");
  bind(s.PushEvent, "SDL_PushEvent");
  bind(s.PollEvent, "SDL_PollEvent");
  bind(s.WaitEventTimeout, "SDL_WaitEventTimeout");
  bind(s.GetModState, "SDL_GetModState");
  bind(s.CreateWindow, "SDL_CreateWindow");
  bind(s.DestroyWindow, "SDL_DestroyWindow");
  bind(s.SetWindowTitle, "SDL_SetWindowTitle");
  bind(s.CreateRenderer, "SDL_CreateRenderer");
  bind(s.DestroyRenderer, "SDL_DestroyRenderer");
  bind(s.CreateTexture, "SDL_CreateTexture");
  bind(s.DestroyTexture, "SDL_DestroyTexture");
  bind(s.UpdateTexture, "SDL_UpdateTexture");
  bind(s.SetRenderDrawColor, "SDL_SetRenderDrawColor");
  bind(s.RenderClear, "SDL_RenderClear");
  bind(s.RenderCopy, "SDL_RenderCopy");
  bind(s.RenderFillRects, "SDL_RenderFillRects");
  bind(s.RenderPresent, "SDL_RenderPresent");
  bind(s.GetKeyboardState, "SDL_GetKeyboardState");
  bind(s.SetRelativeMouseMode, "SDL_SetRelativeMouseMode");
  return s;
}

}  // namespace

const SdlLibrary& sdl() {
  static const SdlLibrary library = open_sdl();  // thread-safe; a failure is retried next call
  return library;
}

SdlSession::SdlSession(const char* command) {
  // With no display to open SDL tries its other video drivers, some of
  // which wait rather than fail: say so at once (SDL_VIDEODRIVER still
  // chooses a driver for those who set it, e.g. offscreen).
  if (!std::getenv("DISPLAY") && !std::getenv("WAYLAND_DISPLAY") && !std::getenv("SDL_VIDEODRIVER"))
    throw Error(fmt::format("{}: cannot open a window: no display (DISPLAY and WAYLAND_DISPLAY are not set)",
                            command));
  sdl().SetHint(SDL_HINT_NO_SIGNAL_HANDLERS, "1");
  if (sdl().Init(SDL_INIT_VIDEO) != 0)
    throw Error(fmt::format("{}: cannot open a window: {} (is DISPLAY set?)", command, sdl().GetError()));
}

SdlSession::~SdlSession() { sdl().Quit(); }

}  // namespace raycast::cli
