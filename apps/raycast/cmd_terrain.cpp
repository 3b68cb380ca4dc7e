// raycast terrain: height maps drawn as Comanche's Voxel Space did (one ray
// per screen column), or exactly (one ray per pixel against the bilinear
// surface); headless to PNG and PFM, as a benchmark, or flown over in a window.
#include <SDL.h>
#include <fmt/format.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <ctime>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <raycast/error.hpp>
#include <raycast/terrain.hpp>
#include <set>

#include "cli.hpp"
#include "cli_errors.hpp"
#include "progress.hpp"
#include "sdl_library.hpp"

namespace raycast::cli {

namespace {

using Clock = std::chrono::steady_clock;

// The process's CPU time, all threads: on a shared machine the frames' cost
// even when other work takes the cores.
double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct TerrainCliOptions {
  std::string map, color, output, depth, size = "800x600", at, sun, outside = "void";
  std::string fog = "on", shadows = "on", mipmaps = "on";
  double cell = 1, height_scale = 1, facing = 90, pitch = 0, roll = 0, fov = 60, far = 0;
  double step = 1, lod = 0.004;
  int generate = 0, frames = 0, threads = 0, max_size = 16384;
  uint64_t seed = 1;
  bool exact = false, play = false, json = false, verbose = false, quiet = false, strict = false;
  bool cell_given = false, scale_given = false;
};

bool on_off(const std::string& value, const std::string& flag) {
  if (value == "on") return true;
  if (value == "off") return false;
  throw UsageError(fmt::format("terrain: {}: expected on or off, found '{}'", flag, value));
}

TerrainOutside parse_outside(const std::string& s) {
  if (s == "void") return TerrainOutside::kVoid;
  if (s == "clamp") return TerrainOutside::kClamp;
  if (s == "wrap") return TerrainOutside::kWrap;
  throw UsageError(fmt::format("terrain: --outside: expected void, clamp or wrap, found '{}'", s));
}

void parse_sun(const std::string& text, double& azimuth, double& elevation) {
  const size_t comma = text.find(',');
  bool ok = comma != std::string::npos;
  if (ok) {
    try {
      size_t a = 0, b = 0;
      azimuth = std::stod(text.substr(0, comma), &a);
      elevation = std::stod(text.substr(comma + 1), &b);
      ok = a == comma && b == text.size() - comma - 1 && std::isfinite(azimuth) && elevation >= -90 &&
           elevation <= 90;
    } catch (const std::exception&) {
      ok = false;
    }
  }
  if (!ok)
    throw UsageError(fmt::format(
        "terrain: --sun: expected AZIMUTH,ELEVATION in degrees (elevation -90 to 90), found '{}'", text));
}

const char* method_name(TerrainMethod m) { return m == TerrainMethod::kExact ? "exact" : "voxel-space"; }

// The default eye: over the middle of the southern edge, a little above the
// ground there, looking north (heading 90) across the map.
TerrainCamera default_camera(const Terrain& t, const TerrainCliOptions& opt, TerrainOutside outside) {
  const TerrainInfo& info = t.info();
  TerrainCamera c;
  const double x = 0.5 * (info.columns - 1) * info.cell_x, y = 0.02 * (info.rows - 1) * info.cell_y;
  double ground = t.height_at(x, y, outside);
  if (!std::isfinite(ground)) ground = info.min_height;
  const double relief = std::max(info.max_height - info.min_height, info.cell_x);
  c.position = {x, y, ground + 0.25 * relief + 2 * info.cell_x};
  c.heading_deg = opt.facing;
  c.pitch_deg = opt.pitch;
  c.roll_deg = opt.roll;
  c.fov_deg = opt.fov;
  return c;
}

// The benchmark's flight: forward half the map's diagonal over the frames, weaving ±20°.
TerrainCamera flight(const TerrainCamera& start, const Terrain& t, int frame, int frames) {
  const TerrainInfo& info = t.info();
  const double diag = std::hypot((info.columns - 1) * info.cell_x, (info.rows - 1) * info.cell_y);
  TerrainCamera c = start;
  const double s = frames > 0 ? static_cast<double>(frame) / frames : 0;
  const double th = start.heading_deg * std::numbers::pi / 180;
  c.position.x += 0.5 * diag * s * std::cos(th);
  c.position.y += 0.5 * diag * s * std::sin(th);
  c.heading_deg = start.heading_deg + 20 * std::sin(2 * std::numbers::pi * s);
  return c;
}

// A parallel memset of a frame's worth of pixels, on the same threads: the
// floor no renderer of this frame can beat.
double memset_seconds(std::vector<uint32_t>& pixels, int width, int height, int frames) {
  const auto t0 = Clock::now();
  for (int k = 0; k < frames; ++k) {
    const auto value = static_cast<unsigned char>(k);
    tbb::parallel_for(0, height, [&](int r) {
      std::memset(pixels.data() + static_cast<size_t>(r) * width, value, static_cast<size_t>(width) * 4);
    });
  }
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// The fly-over window: W/S or Up/Down fly forward and back, A/D or
// Left/Right turn, Q/E or PageUp/PageDown climb and sink, the mouse dragged
// looks around, the wheel sets the speed, X switches exact mode, R returns
// home, Esc quits. The frame rate is in the title.
void play(const Terrain& terrain, const TerrainCamera& home, TerrainRenderOptions ro, const std::string& name,
          int frames, bool json) {
  const SdlSession session("terrain");
  std::unique_ptr<SDL_Window, SdlDeleter> window(sdl().CreateWindow("raycast terrain", SDL_WINDOWPOS_CENTERED,
                                                                    SDL_WINDOWPOS_CENTERED, ro.width,
                                                                    ro.height, SDL_WINDOW_SHOWN));
  if (!window) throw Error(fmt::format("terrain: cannot open a window: {}", sdl().GetError()));
  std::unique_ptr<SDL_Renderer, SdlDeleter> renderer(sdl().CreateRenderer(window.get(), -1, 0));
  if (!renderer) renderer.reset(sdl().CreateRenderer(window.get(), -1, SDL_RENDERER_SOFTWARE));
  if (!renderer) throw Error(fmt::format("terrain: cannot draw in the window: {}", sdl().GetError()));
  std::unique_ptr<SDL_Texture, SdlDeleter> texture(sdl().CreateTexture(
      renderer.get(), SDL_PIXELFORMAT_RGBA32, SDL_TEXTUREACCESS_STREAMING, ro.width, ro.height));
  if (!texture) throw Error(fmt::format("terrain: cannot make a texture: {}", sdl().GetError()));

  const TerrainInfo& info = terrain.info();
  const double diag = std::hypot((info.columns - 1) * info.cell_x, (info.rows - 1) * info.cell_y);
  TerrainCamera cam = home;
  double speed = diag / 20;  // metres a second
  std::set<SDL_Keycode> held;
  bool quit = false, dragging = false;
  TerrainFrame frame;
  auto last = Clock::now(), title_time = last;
  int title_frames = 0;
  const auto start = last;
  for (int n = 0; !quit && !g_interrupted && (frames == 0 || n < frames); ++n) {
    SDL_Event e;
    while (sdl().PollEvent(&e) != 0) {
      switch (e.type) {
        case SDL_QUIT:
          quit = true;
          break;
        case SDL_KEYDOWN:
          held.insert(e.key.keysym.sym);
          if (e.key.keysym.sym == SDLK_ESCAPE) quit = true;
          if (e.key.keysym.sym == SDLK_x)
            ro.method =
                ro.method == TerrainMethod::kExact ? TerrainMethod::kVoxelSpace : TerrainMethod::kExact;
          if (e.key.keysym.sym == SDLK_r) cam = home;
          break;
        case SDL_KEYUP:
          held.erase(e.key.keysym.sym);
          break;
        case SDL_MOUSEBUTTONDOWN:
          dragging = true;
          break;
        case SDL_MOUSEBUTTONUP:
          dragging = false;
          break;
        case SDL_MOUSEMOTION:
          if (dragging) {
            cam.heading_deg -= 0.2 * e.motion.xrel;
            cam.pitch_deg = std::clamp(cam.pitch_deg - 0.2 * e.motion.yrel, -80.0, 80.0);
          }
          break;
        case SDL_MOUSEWHEEL:
          speed *= std::pow(1.25, e.wheel.y);
          break;
        default:
          break;
      }
    }
    const auto now = Clock::now();
    const double dt = std::min(0.1, std::chrono::duration<double>(now - last).count());
    last = now;
    if (frames > 0) {
      cam = flight(home, terrain, n, frames);
    } else {
      auto down = [&](SDL_Keycode a, SDL_Keycode b) { return held.count(a) != 0 || held.count(b) != 0; };
      double turn = 0;
      if (down(SDLK_a, SDLK_LEFT)) turn += 1;
      if (down(SDLK_d, SDLK_RIGHT)) turn -= 1;
      cam.heading_deg += 60 * turn * dt;
      // Bank into the turn, as a helicopter would.
      cam.roll_deg += (-15 * turn - cam.roll_deg) * std::min(1.0, 4 * dt);
      double ahead = 0;
      if (down(SDLK_w, SDLK_UP)) ahead += 1;
      if (down(SDLK_s, SDLK_DOWN)) ahead -= 1;
      const double th = cam.heading_deg * std::numbers::pi / 180;
      cam.position.x += ahead * speed * dt * std::cos(th);
      cam.position.y += ahead * speed * dt * std::sin(th);
      if (down(SDLK_q, SDLK_PAGEUP)) cam.position.z += speed * dt * 0.5;
      if (down(SDLK_e, SDLK_PAGEDOWN)) cam.position.z -= speed * dt * 0.5;
      const double ground = terrain.height_at(cam.position.x, cam.position.y, ro.outside);
      if (std::isfinite(ground)) cam.position.z = std::max(cam.position.z, ground + info.cell_x);
    }
    terrain.render(cam, ro, frame);
    sdl().UpdateTexture(texture.get(), nullptr, frame.rgba.data(), ro.width * 4);
    sdl().RenderClear(renderer.get());
    sdl().RenderCopy(renderer.get(), texture.get(), nullptr, nullptr);
    sdl().RenderPresent(renderer.get());
    ++title_frames;
    const double since = std::chrono::duration<double>(Clock::now() - title_time).count();
    if (since >= 0.5) {
      const std::string title =
          fmt::format("raycast terrain: {} — {:.0f} fps ({}) at {:.0f},{:.0f},{:.0f} heading {:.0f}", name,
                      title_frames / since, method_name(ro.method), cam.position.x, cam.position.y,
                      cam.position.z, std::remainder(cam.heading_deg, 360.0));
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
                                   {"size", {ro.width, ro.height}},
                                   {"method", method_name(ro.method)},
                                   {"window", true}};
    if (json)
      fmt::print("{}\n", j.dump());
    else
      fmt::print("{} frames in {:.3f} s: {:.1f} frames/s in the window\n", frames, seconds, frames / seconds);
  }
}

void run_terrain(const TerrainCliOptions& opt) {
  // Usage first, before any file is read.
  TerrainRenderOptions ro;
  try {
    parse_size(opt.size, ro.width, ro.height);
  } catch (const UsageError& e) {
    throw UsageError(fmt::format("terrain: {}", e.what()));
  }
  if (opt.max_size < 1) throw UsageError("terrain: --max-size: expected a positive number of pixels");
  if (ro.width > opt.max_size || ro.height > opt.max_size)
    throw UsageError(fmt::format("terrain: --size: larger than --max-size {}", opt.max_size));
  if (opt.map.empty() == (opt.generate == 0))
    throw UsageError("terrain: give a height map (MAP) or --generate SIZE, one of them");
  if (opt.generate != 0 && (opt.generate < 2 || opt.generate > 16384))
    throw UsageError("terrain: --generate: expected a size of 2 to 16384 samples");
  if (opt.generate != 0 && !opt.color.empty())
    throw UsageError("terrain: --color goes with a height map file, not --generate");
  if (!(opt.fov > 0 && opt.fov < 180))
    throw UsageError("terrain: --fov: expected an angle between 0 and 180");
  if (!(std::abs(opt.pitch) < 90)) throw UsageError("terrain: --pitch: expected an angle between -90 and 90");
  if (!(std::abs(opt.roll) < 90)) throw UsageError("terrain: --roll: expected an angle between -90 and 90");
  if (!std::isfinite(opt.facing)) throw UsageError("terrain: --facing: expected an angle in degrees");
  if (!(opt.cell > 0) || !std::isfinite(opt.cell))
    throw UsageError("terrain: --cell: expected a positive size in metres");
  if (!std::isfinite(opt.height_scale)) throw UsageError("terrain: --height-scale: expected a number");
  if (!(opt.far >= 0) || !std::isfinite(opt.far))
    throw UsageError("terrain: --far: expected a positive distance");
  if (!(opt.step > 0) || !std::isfinite(opt.step))
    throw UsageError("terrain: --step: expected a positive number of cells");
  if (!(opt.lod >= 0) || !std::isfinite(opt.lod))
    throw UsageError("terrain: --lod: expected a growth of 0 or more");
  if (opt.threads < 0) throw UsageError("terrain: --threads: expected a positive count");
  if (opt.frames < 0) throw UsageError("terrain: --frames: expected a positive count");
  if (opt.frames > 0 && !opt.json && !opt.play)
    throw UsageError("terrain: --frames N is the benchmark: give --json (or --play to fly it in the window)");
  if (opt.play && (!opt.output.empty() || !opt.depth.empty()))
    throw UsageError("terrain: --play draws in a window: -o and --depth are for still frames");
  if (!opt.depth.empty() && !(opt.depth.ends_with(".pfm") || opt.depth.ends_with(".png")))
    throw UsageError(fmt::format("terrain: --depth: expected a .pfm or .png file, found '{}'", opt.depth));
  ro.method = opt.exact ? TerrainMethod::kExact : TerrainMethod::kVoxelSpace;
  ro.outside = parse_outside(opt.outside);
  ro.fog = on_off(opt.fog, "--fog");
  ro.shadows = on_off(opt.shadows, "--shadows");
  ro.mipmaps = on_off(opt.mipmaps, "--mipmaps");
  if (!opt.sun.empty()) parse_sun(opt.sun, ro.sun_azimuth_deg, ro.sun_elevation_deg);
  ro.far = opt.far;
  ro.step = opt.step;
  ro.lod = opt.lod;
  ro.want_depth = !opt.depth.empty();
  std::optional<Vec3> at;
  if (!opt.at.empty()) at = parse_vec3(opt.at, "terrain: --at");

  std::optional<tbb::global_control> limit;
  if (opt.threads > 0) limit.emplace(tbb::global_control::max_allowed_parallelism, opt.threads);
  const auto load_start = Clock::now();
  TerrainLoadOptions lo;
  lo.cell = opt.cell;
  lo.height_scale = opt.height_scale;
  lo.cell_given = opt.cell_given;
  lo.height_scale_given = opt.scale_given;
  lo.color = opt.color;
  const Terrain terrain =
      opt.generate != 0 ? Terrain::generate(opt.generate, opt.seed, opt.cell) : Terrain::load(opt.map, lo);
  const double load_s = std::chrono::duration<double>(Clock::now() - load_start).count();
  const TerrainInfo& info = terrain.info();
  for (const std::string& w : info.warnings) {
    if (opt.strict) throw Error(fmt::format("{} (--strict)", w));
    if (!opt.quiet) fmt::print(stderr, "raycast: warning: {}\n", w);
  }

  TerrainCamera cam = default_camera(terrain, opt, ro.outside);
  if (at) cam.position = *at;
  const std::string name = opt.generate != 0 ? fmt::format("generated-{}", opt.generate) : opt.map;

  if (opt.play) {
    outside_leak_check([&] { play(terrain, cam, ro, name, opt.frames, opt.json); });
    return;
  }

  nlohmann::ordered_json map{{"source", info.source},
                             {"samples", {info.columns, info.rows}},
                             {"cell", {info.cell_x, info.cell_y}},
                             {"heights", {info.min_height, info.max_height}},
                             {"geographic", info.geographic},
                             {"nodata_filled", info.nodata_filled}};
  if (opt.frames > 0) {
    // The benchmark: the first frame builds what the method needs (untimed), then N timed frames.
    TerrainFrame frame;
    terrain.render(cam, ro, frame);
    const auto t0 = Clock::now();
    const double cpu0 = cpu_seconds();
    uint64_t rays = 0;
    for (int k = 0; k < opt.frames; ++k) {
      terrain.render(flight(cam, terrain, k, opt.frames), ro, frame);
      rays += frame.rays;
      if (g_interrupted) throw Error("interrupted");
    }
    const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    const double cpu = cpu_seconds() - cpu0;
    const double memset_cpu0 = cpu_seconds();
    const double memset_s = memset_seconds(frame.rgba, ro.width, ro.height, opt.frames);
    const double memset_cpu = cpu_seconds() - memset_cpu0;
    const nlohmann::ordered_json j{{"frames", opt.frames},
                                   {"seconds", seconds},
                                   {"fps", opt.frames / seconds},
                                   {"ms_per_frame", 1e3 * seconds / opt.frames},
                                   {"memset_ms_per_frame", 1e3 * memset_s / opt.frames},
                                   {"cpu_ms_per_frame", 1e3 * cpu / opt.frames},
                                   {"memset_cpu_ms_per_frame", 1e3 * memset_cpu / opt.frames},
                                   {"rays_per_second", static_cast<double>(rays) / seconds},
                                   {"size", {ro.width, ro.height}},
                                   {"method", method_name(ro.method)},
                                   {"threads", opt.threads},
                                   {"step", ro.step},
                                   {"lod", ro.lod},
                                   {"map", map}};
    fmt::print("{}\n", j.dump());
    return;
  }

  // A bar for exact mode (Voxel Space takes milliseconds).
  std::optional<ProgressBar> bar;
  bar.emplace("terrain", ro.method == TerrainMethod::kExact && ProgressBar::wanted(opt.quiet || opt.json));
  ro.progress = bar->callback();
  const TerrainFrame frame = terrain.render(cam, ro);
  bar.reset();
  const std::string output =
      opt.output.empty()
          ? (opt.generate != 0 ? "terrain.png" : default_output(opt.map, ".png", "terrain.png"))
          : opt.output;
  write_terrain_png(output, frame);
  double depth_scale = 0;
  if (!opt.depth.empty()) depth_scale = write_terrain_depth(opt.depth, frame);
  const double rate = frame.seconds > 0 ? static_cast<double>(frame.rays) / frame.seconds : 0;
  if (opt.json) {
    nlohmann::ordered_json j{{"output", output},
                             {"size", {frame.width, frame.height}},
                             {"method", method_name(ro.method)},
                             {"seconds", frame.seconds},
                             {"rays", frame.rays},
                             {"rays_per_second", rate},
                             {"camera",
                              {{"at", {cam.position.x, cam.position.y, cam.position.z}},
                               {"facing", cam.heading_deg},
                               {"pitch", cam.pitch_deg},
                               {"roll", cam.roll_deg},
                               {"fov", cam.fov_deg}}},
                             {"map", map},
                             {"warnings", info.warnings}};
    if (!opt.depth.empty()) j["depth_scale"] = depth_scale;
    fmt::print(output == "-" ? stderr : stdout, "{}\n", j.dump());
  } else if (opt.verbose) {
    fmt::print(stderr,
               "raycast: {} {}x{} in {:.3f} s ({} rays, {:.2f} Mrays/s) -> {}; map loaded in {:.3f} s\n",
               method_name(ro.method), frame.width, frame.height, frame.seconds, frame.rays, rate / 1e6,
               output, load_s);
  }
}

}  // namespace

void add_terrain_command(CLI::App& app) {
  auto opt = std::make_shared<TerrainCliOptions>();
  CLI::App* cmd = app.add_subcommand(
      "terrain",
      "Draw a height map: Comanche's Voxel Space columns, or exact rays (--exact); --play flies over it");
  cmd->add_option("map", opt->map, "Height map: PNG (8/16-bit grey), GeoTIFF or SRTM .hgt");
  cmd->add_option("--generate", opt->generate,
                  "Make a SIZE x SIZE map (diamond-square) instead of reading one");
  cmd->add_option("--seed", opt->seed, "Seed for --generate (default 1)");
  cmd->add_option("--color", opt->color,
                  "Colour map (PNG of the map's size); default: height bands and slope");
  cmd->add_option("--cell", opt->cell, "Metres between samples of a PNG or --generate (default 1)");
  cmd->add_option("--height-scale", opt->height_scale, "Metres per PNG code (default 1)");
  cmd->add_option("-o,--output", opt->output, "Output PNG (- for standard output; default: MAP.png)");
  cmd->add_option("--size", opt->size, "Frame size WIDTHxHEIGHT (default 800x600)");
  cmd->add_option("--at", opt->at, "Eye X,Y,Z in metres (default: above the south edge's middle)");
  cmd->add_option("--facing", opt->facing,
                  "Heading, degrees counter-clockwise from +x (east); default 90 (north)");
  cmd->add_option("--pitch", opt->pitch, "Degrees, positive looks up (default 0)");
  cmd->add_option("--roll", opt->roll, "Degrees, positive banks right (default 0)");
  cmd->add_option("--fov", opt->fov, "Vertical field of view, degrees (default 60)");
  cmd->add_flag("--exact", opt->exact, "Exact rays against the bilinear surface, with sun shadows");
  cmd->add_option("--depth", opt->depth, "Write the distance along each pixel's ray (.pfm, or .png 16-bit)");
  cmd->add_option("--outside", opt->outside, "Beyond the map: void (nothing), clamp or wrap (default void)");
  cmd->add_option("--far", opt->far,
                  "Farthest horizontal distance drawn, metres (default 1.5 x the diagonal)");
  cmd->add_option("--fog", opt->fog, "on or off (default on)");
  cmd->add_option("--shadows", opt->shadows, "Sun shadows: on or off (default on)");
  cmd->add_option("--sun", opt->sun, "AZIMUTH,ELEVATION of the sun in degrees (default 135,35)");
  cmd->add_option("--step", opt->step, "Voxel Space: the first step along a column's ray, cells (default 1)");
  cmd->add_option("--lod", opt->lod, "Voxel Space: the step's growth per metre of distance (default 0.004)");
  cmd->add_option("--mipmaps", opt->mipmaps,
                  "Voxel Space: sample mip levels matched to the step (default on)");
  cmd->add_option("--frames", opt->frames,
                  "Benchmark: N frames of a flight (with --json, or in the --play window)");
  cmd->add_flag("--play", opt->play, "Fly over the map in a window (keys WASD/arrows, Q/E, mouse, X: exact)");
  cmd->add_option("--threads", opt->threads, "Threads (default: all cores)");
  cmd->add_option("--max-size", opt->max_size, "Largest width or height accepted (default 16384)");
  cmd->add_flag("--json", opt->json, "Print a JSON summary");
  cmd->add_flag("--verbose", opt->verbose, "Print a summary on stderr");
  cmd->add_flag("--quiet", opt->quiet, "No warnings on stderr");
  cmd->add_flag("--strict,--hardwarnings", opt->strict, "Warnings (nodata filled, flags ignored) are errors");
  // Choices: words in --help, checked before the command runs (cli_errors.hpp).
  choices(cmd->get_option("--outside"), {"void", "clamp", "wrap"});
  choices(cmd->get_option("--fog"), {"on", "off"});
  choices(cmd->get_option("--shadows"), {"on", "off"});
  choices(cmd->get_option("--mipmaps"), {"on", "off"});
  cmd->callback([opt, cmd] {
    opt->cell_given = cmd->count("--cell") > 0;
    opt->scale_given = cmd->count("--height-scale") > 0;
    run_terrain(*opt);
  });
}

}  // namespace raycast::cli
