// raycast volume: render, slice and measure CT / MRI scans (issue 21).
#include <SDL.h>
#include <fmt/format.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <raycast/volume.hpp>

#include "cli.hpp"
#include "cli_errors.hpp"
#include "progress.hpp"
#include "sdl_library.hpp"
#include "view_worker.hpp"

namespace raycast::cli {

namespace {

using namespace raycast::volume;

struct VolumeCliOptions {
  std::string input;
  int phantom = 0;
  std::string raw_size, raw_type = "uint16", raw_spacing = "1,1,1", raw_endian = "little";
  uint64_t raw_offset = 0;
  int volume_index = 0;
  std::string mode = "composite", tf = "ct-bone", view, slice, clip, output, values, depth, save;
  std::string save_type = "float32";
  std::string size = "512x512", camera, projection;
  double fov = 30, heading = -90, pitch = 10;
  std::optional<double> iso, window, level;
  double step = 0;
  bool no_jitter = false, no_skip = false, no_early = false;
  int threads = 0, frames = 0;
  bool json = false, verbose = false, quiet = false, strict = false;
  bool measure = false;
  double density = 0, tolerance = 1e-3;
  bool play = false;
};

Mode parse_mode(const std::string& m) {
  if (m == "composite") return Mode::kComposite;
  if (m == "shaded") return Mode::kShaded;
  if (m == "mip") return Mode::kMip;
  if (m == "minip") return Mode::kMinip;
  if (m == "average") return Mode::kAverage;
  if (m == "iso") return Mode::kIso;
  throw UsageError(
      fmt::format("volume: --mode: expected composite, shaded, mip, minip, average or iso, found '{}'", m));
}

bool grey_mode(Mode m) { return m == Mode::kMip || m == Mode::kMinip || m == Mode::kAverage; }

// "k=40" (a voxel index along i, j or k) or "z=12.5mm" (a world plane).
void parse_slice(const std::string& s, int& axis, bool& world, double& where) {
  const std::string err = fmt::format(
      "volume: --slice: expected i=N, j=N, k=N (a voxel index) or x=MM, y=MM, z=MM followed by mm, found "
      "'{}'",
      s);
  if (s.size() < 3 || s[1] != '=') throw UsageError(err);
  const std::string ax = "ijkxyz";
  const size_t a = ax.find(s[0]);
  if (a == std::string::npos) throw UsageError(err);
  axis = static_cast<int>(a % 3);
  world = a >= 3;
  std::string num = s.substr(2);
  if (world) {
    if (num.size() < 3 || num.compare(num.size() - 2, 2, "mm") != 0) throw UsageError(err);
    num.resize(num.size() - 2);
  }
  size_t used = 0;
  try {
    where = std::stod(num, &used);
  } catch (const std::exception&) {
    throw UsageError(err);
  }
  if (used != num.size() || !std::isfinite(where) || (!world && where != std::floor(where)))
    throw UsageError(err);
}

Vec3 parse_spacing(const std::string& s) {
  const Vec3 v = parse_vec3(s, "volume: --raw-spacing");
  if (!(v.x > 0 && v.y > 0 && v.z > 0))
    throw UsageError("volume: --raw-spacing: expected three positive sizes in mm");
  return v;
}

struct Warnings {
  bool strict = false, quiet = false;
  std::vector<std::string> list;
  void warn(const std::string& w) {
    if (strict) throw Error(fmt::format("{} (--strict)", w));
    list.push_back(w);
    if (!quiet) fmt::print(stderr, "raycast: warning: volume: {}\n", w);
  }
};

const char* mode_name(Mode m) {
  switch (m) {
    case Mode::kComposite:
      return "composite";
    case Mode::kShaded:
      return "shaded";
    case Mode::kMip:
      return "mip";
    case Mode::kMinip:
      return "minip";
    case Mode::kAverage:
      return "average";
    case Mode::kIso:
      return "iso";
  }
  return "?";
}

// The --play window. The mouse dragged (or the arrow keys) orbits the
// camera about the volume's centre, the wheel (or +/-) zooms; M cycles the
// modes, 1/2/3 (or T) switch the transfer-function presets ct-bone, ct-soft,
// mr; [ and ] narrow and widen the window, , and . lower and raise the level
// (grey modes); I and K raise and lower the iso-value; R returns home, Esc
// quits. Progressive refinement: while the view moves it is drawn at a
// quarter of the size (with twice the step), once it stops at half, then at
// full size. With frames > 0: that many full-size frames of an orbit of one
// degree a frame, without waiting for input, and the frame rate printed.
void play(const Volume& vol, RenderOptions ro, const Camera& home, const std::string& name, int frames,
          bool json) {
  const SdlSession session("volume");
  const int width = ro.width, height = ro.height;
  std::unique_ptr<SDL_Window, SdlDeleter> window(sdl().CreateWindow(
      "raycast volume", SDL_WINDOWPOS_CENTERED, SDL_WINDOWPOS_CENTERED, width, height, SDL_WINDOW_SHOWN));
  if (!window) throw Error(fmt::format("volume: cannot open a window: {}", sdl().GetError()));
  std::unique_ptr<SDL_Renderer, SdlDeleter> renderer(sdl().CreateRenderer(window.get(), -1, 0));
  if (!renderer) renderer.reset(sdl().CreateRenderer(window.get(), -1, SDL_RENDERER_SOFTWARE));
  if (!renderer) throw Error(fmt::format("volume: cannot draw in the window: {}", sdl().GetError()));
  // One texture per refinement level: 1/4, 1/2 and the full size.
  constexpr int kLevels = 3;
  std::array<std::unique_ptr<SDL_Texture, SdlDeleter>, kLevels> textures;
  std::array<int, kLevels> tw{}, th{};
  for (int l = 0; l < kLevels; ++l) {
    const int div = 1 << (kLevels - 1 - l);
    tw[static_cast<size_t>(l)] = std::max(1, width / div);
    th[static_cast<size_t>(l)] = std::max(1, height / div);
    textures[static_cast<size_t>(l)].reset(
        sdl().CreateTexture(renderer.get(), SDL_PIXELFORMAT_RGBA32, SDL_TEXTUREACCESS_STREAMING,
                            tw[static_cast<size_t>(l)], th[static_cast<size_t>(l)]));
    if (!textures[static_cast<size_t>(l)])
      throw Error(fmt::format("volume: cannot make a texture: {}", sdl().GetError()));
  }
  const Renderer caster(vol);
  const std::vector<std::string> presets = transfer_presets();
  size_t preset = 0;
  for (size_t p = 0; p < presets.size(); ++p)
    if (presets[p] == ro.tf.name) preset = p;
  const Mode modes[] = {Mode::kComposite, Mode::kShaded,  Mode::kMip,
                        Mode::kMinip,     Mode::kAverage, Mode::kIso};
  const auto [vmin, vmax] = vol.range();
  if (!(ro.window > 0)) {
    ro.window = std::max(1e-30, static_cast<double>(vmax) - vmin);
    ro.level = 0.5 * (static_cast<double>(vmax) + vmin);
  }
  if (ro.tf.points.empty()) ro.tf = load_transfer_function(presets[preset]);
  const double base_step = ro.step > 0 ? ro.step : std::min({vol.spacing(0), vol.spacing(1), vol.spacing(2)});
  Orbit orbit = Orbit::from_camera(home);
  const Orbit home_orbit = orbit;
  bool quit = false, dragging = false;
  int level = kLevels - 1;  // the level drawn last; kLevels - 1: the still is complete
  bool changed = true;
  std::vector<uint8_t> rgba;
  using Clock = std::chrono::steady_clock;
  auto title_time = Clock::now();
  int title_frames = 0;
  double last_ms = 0;
  const auto start = Clock::now();
  uint64_t samples = 0;
  for (int n = 0; !quit && !g_interrupted && (frames == 0 || n < frames); ++n) {
    SDL_Event e;
    bool moved = false;
    // Waiting for input only when the still is complete.
    const bool idle = frames == 0 && !changed && level == kLevels - 1;
    if (idle ? sdl().WaitEventTimeout(&e, 100) != 0 : sdl().PollEvent(&e) != 0) {
      do {
        switch (e.type) {
          case SDL_QUIT:
            quit = true;
            break;
          case SDL_KEYDOWN: {
            const SDL_Keycode k = e.key.keysym.sym;
            moved = true;
            if (k == SDLK_ESCAPE || k == SDLK_q) quit = true;
            if (k == SDLK_LEFT) orbit.rotate(-20, 0);
            if (k == SDLK_RIGHT) orbit.rotate(20, 0);
            if (k == SDLK_UP) orbit.rotate(0, 20);
            if (k == SDLK_DOWN) orbit.rotate(0, -20);
            if (k == SDLK_PLUS || k == SDLK_EQUALS || k == SDLK_KP_PLUS) orbit.zoom(1 / 1.15);
            if (k == SDLK_MINUS || k == SDLK_KP_MINUS) orbit.zoom(1.15);
            if (k == SDLK_r) orbit = home_orbit;
            if (k == SDLK_m) {
              size_t at = 0;
              while (modes[at] != ro.mode) ++at;
              ro.mode = modes[(at + 1) % std::size(modes)];
            }
            const bool numbered = k >= SDLK_1 && k < SDLK_1 + static_cast<int>(presets.size());
            if (numbered) preset = static_cast<size_t>(k - SDLK_1);
            if (k == SDLK_t) preset = (preset + 1) % presets.size();
            if (numbered || k == SDLK_t) ro.tf = load_transfer_function(presets[preset]);
            if (k == SDLK_LEFTBRACKET) ro.window /= 1.25;
            if (k == SDLK_RIGHTBRACKET) ro.window *= 1.25;
            if (k == SDLK_COMMA) ro.level -= 0.05 * ro.window;
            if (k == SDLK_PERIOD) ro.level += 0.05 * ro.window;
            if (k == SDLK_i) ro.iso += 0.02 * (static_cast<double>(vmax) - vmin);
            if (k == SDLK_k) ro.iso -= 0.02 * (static_cast<double>(vmax) - vmin);
            break;
          }
          case SDL_MOUSEBUTTONDOWN:
            dragging = true;
            break;
          case SDL_MOUSEBUTTONUP:
            dragging = false;
            break;
          case SDL_MOUSEMOTION:
            if (dragging) {
              orbit.rotate(e.motion.xrel, e.motion.yrel);
              moved = true;
            }
            break;
          case SDL_MOUSEWHEEL:
            orbit.zoom(std::pow(1.1, -e.wheel.y));
            moved = true;
            break;
          default:
            break;
        }
      } while (sdl().PollEvent(&e) != 0);
    }
    if (quit) break;
    if (frames > 0) {
      // The benchmark: the full size every frame, one degree further round.
      orbit = home_orbit;
      orbit.yaw = home_orbit.yaw + n * std::numbers::pi / 180;
      level = kLevels - 1;
    } else if (moved || changed) {
      level = 0;
    } else if (level < kLevels - 1) {
      ++level;
    } else {
      continue;  // the still is complete: wait for input
    }
    changed = false;
    const size_t L = static_cast<size_t>(level);
    RenderOptions r = ro;
    r.width = tw[L];
    r.height = th[L];
    r.camera = orbit.camera();
    if (level < kLevels - 1) r.step = base_step * (level == 0 ? 2 : 1);
    const auto t0 = Clock::now();
    const RenderResult res = caster.render(r);
    last_ms = 1e3 * std::chrono::duration<double>(Clock::now() - t0).count();
    samples += res.samples;
    to_rgba8(res, grey_mode(r.mode), rgba);
    sdl().UpdateTexture(textures[L].get(), nullptr, rgba.data(), tw[L] * 4);
    sdl().RenderClear(renderer.get());
    sdl().RenderCopy(renderer.get(), textures[L].get(), nullptr, nullptr);
    sdl().RenderPresent(renderer.get());
    ++title_frames;
    const double since = std::chrono::duration<double>(Clock::now() - title_time).count();
    if (since >= 0.5 || level == kLevels - 1) {
      const std::string title = fmt::format(
          "raycast volume: {} — {} {} — {:.0f} ms a frame at {}x{}{} — window {:.4g} level {:.4g}{}", name,
          mode_name(r.mode), r.mode == Mode::kComposite || r.mode == Mode::kShaded ? presets[preset] : "",
          last_ms, r.width, r.height, level == kLevels - 1 ? "" : " (refining)", ro.window, ro.level,
          r.mode == Mode::kIso ? fmt::format(" iso {:.4g}", ro.iso) : "");
      sdl().SetWindowTitle(window.get(), title.c_str());
      title_time = Clock::now();
      title_frames = 0;
    }
  }
  if (g_interrupted) throw Error("interrupted");
  if (frames > 0) {
    const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
    const nlohmann::ordered_json j{{"frames", frames},
                                   {"seconds", seconds},
                                   {"fps", frames / seconds},
                                   {"ms_per_frame", 1e3 * seconds / frames},
                                   {"width", width},
                                   {"height", height},
                                   {"mode", mode_name(ro.mode)},
                                   {"samples", samples},
                                   {"window", true}};
    if (json)
      fmt::print("{}\n", j.dump(2));
    else
      fmt::print("{} frames in {:.3f} s: {:.1f} frames/s in the window\n", frames, seconds, frames / seconds);
  }
}

void run_volume(const VolumeCliOptions& opt) {
  // Usage first, before any file is read.
  const Mode mode = parse_mode(opt.mode);
  int width = 0, height = 0;
  try {
    parse_size(opt.size, width, height);
  } catch (const UsageError& e) {
    throw UsageError(fmt::format("volume: {}", e.what()));
  }
  if (opt.threads < 0) throw UsageError("volume: --threads: expected a positive count");
  if (opt.frames < 0) throw UsageError("volume: --frames: expected a positive count");
  if (opt.frames > 0 && !opt.json && !opt.play)
    throw UsageError(
        "volume: --frames N is the benchmark mode: give --json (or --play to see it in the window)");
  if (opt.play && (!opt.output.empty() || !opt.values.empty() || !opt.depth.empty() || !opt.slice.empty() ||
                   opt.measure || !opt.view.empty()))
    throw UsageError(
        "volume: --play draws in a window: -o, --values, --depth, --slice, --view and --measure are "
        "for still pictures");
  if (opt.step < 0 || !std::isfinite(opt.step))
    throw UsageError("volume: --step: expected a positive length in mm");
  if (opt.window && !(*opt.window > 0)) throw UsageError("volume: --window: expected a positive width");
  if (opt.window.has_value() != opt.level.has_value())
    throw UsageError("volume: give --window and --level together");
  if (mode == Mode::kIso && !opt.iso && !opt.measure)
    throw UsageError("volume: --mode iso needs --iso VALUE");
  if (opt.measure && !opt.iso)
    throw UsageError("volume: --measure needs --iso VALUE (the region above it is measured)");
  if (opt.density < 0) throw UsageError("volume: --density: expected a positive density in g/cm³");
  if (!(opt.tolerance > 0 && opt.tolerance < 1))
    throw UsageError("volume: --tolerance: expected 0 < tolerance < 1");
  if (opt.fov <= 0 || opt.fov >= 180) throw UsageError("volume: --fov: expected an angle between 0 and 180");
  if (opt.projection != "" && opt.projection != "perspective" && opt.projection != "ortho")
    throw UsageError("volume: --projection: expected perspective or ortho");
  int view_axis = -1;
  if (!opt.view.empty()) {
    if (opt.view.size() != 1 || std::string("xyz").find(opt.view[0]) == std::string::npos)
      throw UsageError(
          fmt::format("volume: --view: expected x, y or z (the voxel axis i, j or k), found '{}'", opt.view));
    view_axis = static_cast<int>(std::string("xyz").find(opt.view[0]));
    if (!opt.camera.empty()) throw UsageError("volume: give --view or --camera, not both");
  }
  int slice_axis = -1;
  bool slice_world = false;
  double slice_at = 0;
  if (!opt.slice.empty()) parse_slice(opt.slice, slice_axis, slice_world, slice_at);
  Camera cam_flag;
  if (!opt.camera.empty()) {
    try {
      parse_camera(opt.camera, cam_flag);
    } catch (const UsageError& e) {
      throw UsageError(fmt::format("volume: {}", e.what()));
    }
  }
  const bool have_input = !opt.input.empty();
  if (have_input == (opt.phantom > 0)) throw UsageError("volume: give a scan file or --phantom N (not both)");
  if (opt.phantom != 0 && (opt.phantom < 2 || opt.phantom > 1024))
    throw UsageError("volume: --phantom: expected a size from 2 to 1024");

  Warnings warnings{opt.strict, opt.quiet || opt.json, {}};
  ReadOptions ro;
  ro.volume = opt.volume_index;
  Volume vol;
  if (opt.phantom > 0) {
    vol = shepp_logan(opt.phantom);
  } else if (!opt.raw_size.empty()) {
    RawLayout raw;
    const size_t x1 = opt.raw_size.find('x'), x2 = opt.raw_size.find('x', x1 + 1);
    try {
      if (x1 == std::string::npos || x2 == std::string::npos) throw std::invalid_argument("x");
      size_t u1 = 0, u2 = 0, u3 = 0;
      raw.nx = std::stoi(opt.raw_size.substr(0, x1), &u1);
      raw.ny = std::stoi(opt.raw_size.substr(x1 + 1, x2 - x1 - 1), &u2);
      raw.nz = std::stoi(opt.raw_size.substr(x2 + 1), &u3);
      if (u1 != x1 || u2 != x2 - x1 - 1 || u3 != opt.raw_size.size() - x2 - 1 || raw.nx < 1 || raw.ny < 1 ||
          raw.nz < 1)
        throw std::invalid_argument("x");
    } catch (const std::exception&) {
      throw UsageError(fmt::format("volume: --raw-size: expected NXxNYxNZ, found '{}'", opt.raw_size));
    }
    raw.type = opt.raw_type;
    if (opt.raw_endian != "little" && opt.raw_endian != "big")
      throw UsageError("volume: --raw-endian: expected little or big");
    raw.big_endian = opt.raw_endian == "big";
    raw.offset = opt.raw_offset;
    raw.spacing = parse_spacing(opt.raw_spacing);
    vol = read_raw(opt.input, raw, ro);
  } else {
    vol = read_volume(opt.input, ro);
  }
  for (const std::string& w : vol.warnings) warnings.warn(w);
  if (vol.volumes > 1 && opt.volume_index == 0)
    warnings.warn(fmt::format("{}: {} volumes in the file; rendering the first (--volume K for another)",
                              vol.source, vol.volumes));
  if (opt.verbose && !opt.json)
    fmt::print(stderr, "volume: {} {}x{}x{} {} spacing {:.4g} x {:.4g} x {:.4g} mm\n", vol.source, vol.nx,
               vol.ny, vol.nz, vol.voxel_type, vol.spacing(0), vol.spacing(1), vol.spacing(2));
  if (!opt.save.empty()) {
    write_nifti(opt.save, vol, opt.save_type, 1.0, opt.save_type == "uint16" ? -1024.0 : 0.0);
    if (opt.output.empty() && opt.slice.empty() && !opt.measure) return;
  }
  std::optional<Scene> clip;
  if (!opt.clip.empty()) clip.emplace(load_scene(opt.clip));

  const auto [vmin, vmax] = vol.range();
  double window = opt.window.value_or(std::max(1e-30, static_cast<double>(vmax) - vmin));
  double level = opt.level.value_or(0.5 * (static_cast<double>(vmax) + vmin));

  if (opt.measure) {
    MeasureOptions mo;
    mo.iso = *opt.iso;
    mo.density = opt.density;
    mo.clip = clip ? &*clip : nullptr;
    mo.tolerance = opt.tolerance;
    mo.threads = opt.threads;
    mo.cancel = &g_interrupted;
    const Measurement m = measure(vol, mo);
    if (opt.json) {
      nlohmann::json j;
      j["iso"] = mo.iso;
      j["volume"] = {{"value", m.volume.value}, {"error", m.volume.error}};
      j["volume_ml"] = {{"value", m.volume.value / 1000}, {"error", m.volume.error / 1000}};
      if (opt.density > 0) j["mass"] = {{"value", m.mass.value}, {"error", m.mass.error}};
      j["quadrature_error"] = m.quadrature_error;
      j["sampling_error"] = m.sampling_error;
      j["converged"] = m.converged;
      j["tolerance"] = m.tolerance;
      j["tolerance_reached"] = m.converged;
      j["rays"] = m.rays;
      j["seconds"] = m.seconds;
      j["warnings"] = warnings.list;
      fmt::print("{}\n", j.dump(2));
    } else {
      fmt::print("volume    {:.10g} ± {:.2g} mm³ ({:.6g} ml)\n", m.volume.value, m.volume.error,
                 m.volume.value / 1000);
      if (opt.density > 0) fmt::print("mass      {:.10g} ± {:.2g} g\n", m.mass.value, m.mass.error);
      fmt::print("errors    quadrature {:.2g}, sampling {:.2g} mm³{}\n", m.quadrature_error, m.sampling_error,
                 m.converged ? "" : " (not converged)");
      fmt::print("{} rays in {:.3f} s\n", m.rays, m.seconds);
    }
    return;
  }

  const std::string out = !opt.output.empty() ? opt.output
                          : have_input        ? default_output(opt.input, ".png", "volume.png")
                                              : "phantom.png";
  if (slice_axis >= 0) {
    const Slice s = slice_world ? world_slice(vol, slice_axis, slice_at)
                                : index_slice(vol, slice_axis, static_cast<int>(slice_at));
    write_grey(out, s.width, s.height, s.values, window, level);
    if (!opt.values.empty()) write_values_pfm(opt.values, s.width, s.height, s.values);
    if (opt.json) {
      nlohmann::json j{
          {"output", out}, {"width", s.width}, {"height", s.height}, {"window", window}, {"level", level}};
      j["warnings"] = warnings.list;
      fmt::print("{}\n", j.dump(2));
    }
    return;
  }

  RenderOptions ro2;
  ro2.mode = mode;
  ro2.width = width;
  ro2.height = height;
  ro2.threads = opt.threads;
  ro2.view_axis = view_axis;
  ro2.step = opt.step;
  ro2.jitter = !opt.no_jitter;
  ro2.skip_empty = !opt.no_skip;
  ro2.early_termination = !opt.no_early;
  if (mode == Mode::kComposite || mode == Mode::kShaded) ro2.tf = load_transfer_function(opt.tf);
  ro2.window = window;
  ro2.level = level;
  ro2.iso = opt.iso.value_or(0);
  ro2.clip = clip ? &*clip : nullptr;
  ro2.cancel = &g_interrupted;
  const double aspect = static_cast<double>(width) / height;
  const bool ortho = opt.projection == "ortho";
  if (view_axis < 0) {
    if (!opt.camera.empty()) {
      ro2.camera = frame_volume(vol, aspect, opt.heading, opt.pitch, opt.fov, ortho);
      ro2.camera.eye = cam_flag.eye;
      ro2.camera.center = cam_flag.center;
      ro2.camera.up = cam_flag.up;
    } else {
      ro2.camera = frame_volume(vol, aspect, opt.heading, opt.pitch, opt.fov, ortho);
    }
  }
  if (opt.step > 0 && opt.step > 2 * std::max({vol.spacing(0), vol.spacing(1), vol.spacing(2)}))
    warnings.warn(
        fmt::format("--step {} mm is more than twice the voxel size: details will be missed", opt.step));
  if (opt.play) {
    const std::string name = have_input ? opt.input : fmt::format("phantom {}", opt.phantom);
    if (ro2.tf.points.empty()) ro2.tf = load_transfer_function(opt.tf);
    outside_leak_check([&] { play(vol, ro2, ro2.camera, name, opt.frames, opt.json); });
    return;
  }
  const Renderer renderer(vol);
  if (opt.frames > 0) {
    // The benchmark: N pictures, orbiting one degree per frame.
    const Camera first = ro2.camera;
    const auto t0 = std::chrono::steady_clock::now();
    uint64_t samples = 0;
    for (int f = 0; f < opt.frames; ++f) {
      if (view_axis < 0 && opt.camera.empty())
        ro2.camera = frame_volume(vol, aspect, opt.heading + f, opt.pitch, opt.fov, ortho);
      samples += renderer.render(ro2).samples;
    }
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    nlohmann::json j{{"frames", opt.frames},     {"seconds", secs},
                     {"fps", opt.frames / secs}, {"ms_per_frame", 1000 * secs / opt.frames},
                     {"width", width},           {"height", height},
                     {"samples", samples},       {"mode", opt.mode},
                     {"threads", opt.threads}};
    if (view_axis < 0)
      j["camera"] = {{"eye", {first.eye.x, first.eye.y, first.eye.z}},
                     {"center", {first.center.x, first.center.y, first.center.z}},
                     {"up", {first.up.x, first.up.y, first.up.z}},
                     {"fov", first.fov},
                     {"orbit_degrees_per_frame", opt.camera.empty() ? 1 : 0}};
    j["step_mm"] = opt.step > 0 ? opt.step : std::min({vol.spacing(0), vol.spacing(1), vol.spacing(2)});
    fmt::print("{}\n", j.dump(2));
    return;
  }
  std::optional<ProgressBar> bar;
  bar.emplace("volume", ProgressBar::wanted(opt.quiet || opt.json));
  ro2.progress = bar->callback();
  const RenderResult r = renderer.render(ro2);
  bar.reset();
  if (grey_mode(mode)) {
    write_grey(out, r.width, r.height, r.values, window, level);
  } else {
    write_rgb(out, r.width, r.height, r.rgb);
  }
  if (!opt.values.empty()) write_values_pfm(opt.values, r.width, r.height, r.values);
  if (!opt.depth.empty()) write_values_pfm(opt.depth, r.width, r.height, r.depth);
  if (opt.json) {
    nlohmann::json j{{"output", out},
                     {"width", r.width},
                     {"height", r.height},
                     {"mode", opt.mode},
                     {"samples", r.samples},
                     {"seconds", r.seconds},
                     {"dims", {vol.nx, vol.ny, vol.nz}},
                     {"spacing", {vol.spacing(0), vol.spacing(1), vol.spacing(2)}}};
    if (grey_mode(mode)) {
      j["window"] = window;
      j["level"] = level;
    }
    j["warnings"] = warnings.list;
    fmt::print("{}\n", j.dump(2));
  } else if (opt.verbose) {
    fmt::print(stderr, "volume: {}x{} in {:.3f} s, {} samples\n", r.width, r.height, r.seconds, r.samples);
  }
}

}  // namespace

void add_volume_command(CLI::App& app) {
  auto opt = std::make_shared<VolumeCliOptions>();
  CLI::App* cmd =
      app.add_subcommand("volume", "Render, slice and measure CT / MRI scans (volume ray casting)");
  cmd->add_option(
      "input", opt->input,
      "A scan: .nii, .nii.gz, .nrrd, .nhdr, .mha, .mhd, a folder holding one DICOM series (or raw with "
      "--raw-size)");
  cmd->add_option("--phantom", opt->phantom,
                  "Use the 3-D Shepp-Logan phantom of N^3 voxels instead of a file");
  cmd->add_option("--raw-size", opt->raw_size, "Raw voxels: NXxNYxNZ");
  cmd->add_option("--raw-type", opt->raw_type,
                  "Raw voxels: uint8 int8 uint16 int16 uint32 int32 float32 float64");
  cmd->add_option("--raw-spacing", opt->raw_spacing, "Raw voxels: spacing X,Y,Z in mm");
  cmd->add_option("--raw-endian", opt->raw_endian, "Raw voxels: little or big");
  cmd->add_option("--raw-offset", opt->raw_offset, "Raw voxels: bytes to skip");
  cmd->add_option("--volume", opt->volume_index, "Which volume of a 4-D file (from 0)");
  cmd->add_option("--mode", opt->mode, "composite, shaded, mip, minip, average or iso");
  cmd->add_option("--tf", opt->tf, "Transfer function: ct-bone, ct-soft, mr or FILE.json");
  cmd->add_option("--iso", opt->iso, "Isosurface value (file units, e.g. HU)");
  cmd->add_option("--window", opt->window, "Grey modes and slices: window width");
  cmd->add_option("--level", opt->level, "Grey modes and slices: window centre");
  cmd->add_option("--step", opt->step, "Sample spacing in mm (default: the smallest voxel size)");
  cmd->add_flag("--no-jitter", opt->no_jitter, "Start every ray's samples at the same phase");
  cmd->add_flag("--no-skip", opt->no_skip, "No empty-space skipping (for comparison)");
  cmd->add_flag("--no-early-termination", opt->no_early, "March every ray to its end");
  cmd->add_option("--view", opt->view, "Exact axis-aligned view along the voxel axis: x (i), y (j) or z (k)");
  cmd->add_option("--slice", opt->slice, "A slice: k=40 (voxel index) or z=12.5mm (world plane)");
  cmd->add_option("--clip", opt->clip, "Render only inside this CSG solid (a scene file)");
  cmd->add_option("-o,--output", opt->output, "Output PNG");
  cmd->add_option("--values", opt->values, "Also write the projected values (PFM)");
  cmd->add_option("--depth", opt->depth, "Also write the depth along each ray (PFM, +inf for a miss)");
  cmd->add_option("--save-volume", opt->save, "Write the volume as NIfTI-1 (.nii or .nii.gz)");
  cmd->add_option("--save-type", opt->save_type, "float32, int16, or uint16 (stored as HU + 1024)");
  cmd->add_option("--size", opt->size, "Picture size WIDTHxHEIGHT (default 512x512)");
  cmd->add_option("--camera", opt->camera, "EYE_X,EYE_Y,EYE_Z,CENTER_X,CENTER_Y,CENTER_Z in mm");
  cmd->add_option("--projection", opt->projection, "perspective or ortho");
  cmd->add_option("--fov", opt->fov, "Vertical field of view in degrees (default 30)");
  cmd->add_option("--heading", opt->heading,
                  "Automatic camera: heading of the view direction (degrees, 0 = +x)");
  cmd->add_option("--pitch", opt->pitch, "Automatic camera: pitch (degrees; positive looks up)");
  cmd->add_option("--threads", opt->threads, "Threads (default: all cores)");
  cmd->add_option("--frames", opt->frames, "Benchmark: render N frames (with --json)");
  cmd->add_flag("--measure", opt->measure, "Report the volume of the region above --iso (inside --clip)");
  cmd->add_option("--density", opt->density, "With --measure: density in g/cm^3 for a mass");
  cmd->add_option("--tolerance", opt->tolerance,
                  "With --measure: relative tolerance of the quadrature (default 1e-3)");
  cmd->add_flag(
      "--play", opt->play,
      "Open a window: drag or arrows orbit, wheel or +/- zoom, M mode, 1/2/3 or T presets, [ ] window, "
      ", . level, I/K iso, R home, Esc quit");
  cmd->add_flag("--json", opt->json, "Print JSON");
  cmd->add_flag("--verbose", opt->verbose, "Say more");
  cmd->add_flag("--quiet", opt->quiet, "Say less");
  cmd->add_flag("--strict,--hardwarnings", opt->strict, "Every warning is an error");
  // Choices: words in --help, checked before the command runs (cli_errors.hpp).
  choices(cmd->get_option("--mode"), {"composite", "shaded", "mip", "minip", "average", "iso"});
  choices(cmd->get_option("--raw-type"),
          {"uint8", "int8", "uint16", "int16", "uint32", "int32", "float32", "float64"});
  choices(cmd->get_option("--raw-endian"), {"little", "big"});
  choices(cmd->get_option("--view"), {"x", "y", "z"});
  choices(cmd->get_option("--save-type"), {"float32", "int16", "uint16"});
  choices(cmd->get_option("--projection"), {"perspective", "ortho"});
  cmd->callback([opt] { run_volume(*opt); });
}

}  // namespace raycast::cli
