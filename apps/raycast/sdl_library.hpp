// SDL2, opened when `raycast view` needs a window rather than linked: the
// library and the 47 it brings (X11, Wayland, PulseAudio, D-Bus, ...) took
// 14 ms to load and relocate at the start of every command, a render's or
// a query's as much as the viewer's (docs/benchmarks.md).
#pragma once

#include <SDL.h>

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

}  // namespace raycast::cli
