// SDL2, opened when `raycast view` needs a window rather than linked: the
// library and the 47 it brings (X11, Wayland, PulseAudio, D-Bus, ...) took
// 14 ms to load and relocate at the start of every command, a render's or
// a query's as much as the viewer's (docs/benchmarks.md).
#pragma once

#include <SDL.h>

#if defined(__SANITIZE_ADDRESS__)
#include <sanitizer/lsan_interface.h>
#endif

namespace raycast::cli {

/// The SDL functions the viewer calls, with SDL's own signatures.
struct SdlLibrary {
  decltype(&::SDL_SetHint) SetHint;
  decltype(&::SDL_Init) Init;
  decltype(&::SDL_Quit) Quit;
  decltype(&::SDL_GetError) GetError;
  decltype(&::SDL_RegisterEvents) RegisterEvents;
  decltype(&::SDL_PushEvent) PushEvent;
  decltype(&::SDL_PollEvent) PollEvent;
  decltype(&::SDL_WaitEventTimeout) WaitEventTimeout;
  decltype(&::SDL_GetModState) GetModState;
  decltype(&::SDL_CreateWindow) CreateWindow;
  decltype(&::SDL_DestroyWindow) DestroyWindow;
  decltype(&::SDL_SetWindowTitle) SetWindowTitle;
  decltype(&::SDL_CreateRenderer) CreateRenderer;
  decltype(&::SDL_DestroyRenderer) DestroyRenderer;
  decltype(&::SDL_CreateTexture) CreateTexture;
  decltype(&::SDL_DestroyTexture) DestroyTexture;
  decltype(&::SDL_UpdateTexture) UpdateTexture;
  decltype(&::SDL_SetRenderDrawColor) SetRenderDrawColor;
  decltype(&::SDL_RenderClear) RenderClear;
  decltype(&::SDL_RenderCopy) RenderCopy;
  decltype(&::SDL_RenderFillRects) RenderFillRects;
  decltype(&::SDL_RenderPresent) RenderPresent;
  // raycast maze --play: held keys and mouse look.
  decltype(&::SDL_GetKeyboardState) GetKeyboardState;
  decltype(&::SDL_SetRelativeMouseMode) SetRelativeMouseMode;
};

/// SDL2 (libSDL2-2.0.so.0), opened on the first call and kept open; throws
/// Error saying what is missing when it cannot be opened.
const SdlLibrary& sdl();

/// SDL_Init (video) for the life of a window, SDL_Quit at the end; SDL's
/// own signal handlers stay off, so Ctrl-C stays raycast's (g_interrupted).
/// Throws Error naming `command` when no window can be opened.
class SdlSession {
 public:
  explicit SdlSession(const char* command);
  ~SdlSession();
  SdlSession(const SdlSession&) = delete;
  SdlSession& operator=(const SdlSession&) = delete;
};

/// Releases SDL's objects, for std::unique_ptr.
struct SdlDeleter {
  void operator()(SDL_Window* w) const { sdl().DestroyWindow(w); }
  void operator()(SDL_Renderer* r) const { sdl().DestroyRenderer(r); }
  void operator()(SDL_Texture* t) const { sdl().DestroyTexture(t); }
};

/// Runs f with leak checking off on this thread. The X11 and D-Bus
/// libraries that SDL loads keep allocations for the life of the process,
/// and SDL_Quit unloads them, which leaves LeakSanitizer reports it cannot
/// even name; what the window's thread allocates while SDL is open is not
/// leak-checked, the render workers and the rest of raycast still are.
template <class F>
void outside_leak_check(F&& f) {
#if defined(__SANITIZE_ADDRESS__)
  const __lsan::ScopedDisabler disabled;
#endif
  f();
}

}  // namespace raycast::cli
