// raycast maze: grid ray casting (Wolfenstein 3D, ShadowCaster). A frame
// headless (-o, --depth, --json columns), the benchmark (--frames N --json)
// or the SDL2 window (--play).
#include <SDL.h>
#include <fmt/format.h>
#include <sys/resource.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <memory>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <raycast/error.hpp>
#include <raycast/maze.hpp>

#include "cli.hpp"
#include "sdl_library.hpp"

namespace raycast::cli {

namespace {

using Clock = std::chrono::steady_clock;
using maze::Map;
using maze::View;

struct MazeCliOptions {
  std::string map, output, depth, size = "800x600", at, write_textures;
  double facing = std::nan(""), hfov = 66, pitch = 0, open = -1;
  int frames = 0, threads = 0;
  bool json = false, play = false, verbose = false, quiet = false, strict = false;
};

void parse_at(const std::string& text, double& x, double& y) {
  const size_t comma = text.find(',');
  bool ok = comma != std::string::npos;
  if (ok) {
    try {
      size_t a = 0, b = 0;
      x = std::stod(text.substr(0, comma), &a);
      y = std::stod(text.substr(comma + 1), &b);
      ok = a == comma && b == text.size() - comma - 1 && std::isfinite(x) && std::isfinite(y);
    } catch (const std::exception&) {
      ok = false;
    }
  }
  if (!ok) throw UsageError(fmt::format("maze: --at: expected two finite numbers X,Y, found '{}'", text));
}

nlohmann::ordered_json hit_json(const maze::Hit& h) {
  return nlohmann::ordered_json{
      {"cell", {h.i, h.j}}, {"side", maze::side_name(h.side)}, {"distance", h.distance}, {"u", h.u}};
}

// The CPU time (user + system, all threads) this process has used, in seconds.
double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec) * 1e-6;
}

// The 2-thread (or --threads) bound the benchmark compares with: writing
// every pixel of the frame once.
double fill_seconds(std::vector<uint32_t>& pixels, int repeats) {
  const auto t0 = Clock::now();
  for (int r = 0; r < repeats; ++r) {
    const size_t n = pixels.size(), chunk = 1 << 16;
    tbb::parallel_for(size_t{0}, (n + chunk - 1) / chunk, [&](size_t k) {
      const size_t begin = k * chunk, end = std::min(n, begin + chunk);
      std::memset(pixels.data() + begin, r & 0xff, (end - begin) * sizeof(uint32_t));
    });
  }
  return std::chrono::duration<double>(Clock::now() - t0).count() / repeats;
}

// ---- the window -------------------------------------------------------

// A door the player opened: it opens, waits, and closes when the doorway is clear.
struct MovingDoor {
  int i, j;
  double wait = 0;
  bool opening = true;
};

void draw_minimap(const Map& map, const View& v, maze::Frame& frame) {
  const int cell = std::max(
      2, std::min(frame.width / 4 / std::max(1, map.width), frame.height / 3 / std::max(1, map.height)));
  for (int j = 0; j < map.height; ++j)
    for (int i = 0; i < map.width; ++i) {
      const maze::Cell& c = map.at(i, j);
      const uint32_t colour = c.kind == maze::CellKind::kEmpty  ? 0xff303030u
                              : c.kind == maze::CellKind::kDoor ? 0xffc08040u
                                                                : 0xffd0d0d0u;
      for (int y = j * cell; y < (j + 1) * cell && y < frame.height; ++y)
        for (int x = i * cell; x < (i + 1) * cell && x < frame.width; ++x)
          frame.rgba[static_cast<size_t>(y) * static_cast<size_t>(frame.width) + static_cast<size_t>(x)] =
              colour;
    }
  const double th = v.heading * std::numbers::pi / 180;
  for (int k = 0; k <= 2 * cell; ++k) {  // the player and where it looks
    const int x = static_cast<int>(v.x * cell + std::cos(th) * k * 0.5);
    const int y = static_cast<int>(v.y * cell + std::sin(th) * k * 0.5);
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int px = x + dx, py = y + dy;
        if (px >= 0 && py >= 0 && px < frame.width && py < frame.height)
          frame.rgba[static_cast<size_t>(py) * static_cast<size_t>(frame.width) + static_cast<size_t>(px)] =
              0xff2020ffu;
      }
  }
}

void play(Map map, View view, int width, int height) {
  outside_leak_check([&] {
    const SdlSession session("maze");
    struct Deleter {
      void operator()(SDL_Window* w) const { sdl().DestroyWindow(w); }
      void operator()(SDL_Renderer* r) const { sdl().DestroyRenderer(r); }
      void operator()(SDL_Texture* t) const { sdl().DestroyTexture(t); }
    };
    std::unique_ptr<SDL_Window, Deleter> window(sdl().CreateWindow(
        "raycast maze", SDL_WINDOWPOS_CENTERED, SDL_WINDOWPOS_CENTERED, width, height, SDL_WINDOW_SHOWN));
    if (!window) throw Error(fmt::format("maze: cannot open a window: {}", sdl().GetError()));
    std::unique_ptr<SDL_Renderer, Deleter> renderer(sdl().CreateRenderer(window.get(), -1, 0));
    if (!renderer) renderer.reset(sdl().CreateRenderer(window.get(), -1, SDL_RENDERER_SOFTWARE));
    if (!renderer) throw Error(fmt::format("maze: cannot draw in the window: {}", sdl().GetError()));
    // Our texels are R | G << 8 | B << 16 | A << 24: ABGR8888 in SDL's packed names.
    std::unique_ptr<SDL_Texture, Deleter> texture(sdl().CreateTexture(
        renderer.get(), SDL_PIXELFORMAT_ABGR8888, SDL_TEXTUREACCESS_STREAMING, width, height));
    if (!texture) throw Error(fmt::format("maze: cannot make a texture: {}", sdl().GetError()));
    sdl().SetRelativeMouseMode(SDL_TRUE);

    maze::Frame frame;
    frame.keep_depth = false;
    std::vector<MovingDoor> doors;
    bool minimap = false, quit = false;
    auto last = Clock::now(), title_time = last;
    int frames_since_title = 0;
    constexpr double kRadius = 0.2, kSpeed = 3.0, kTurn = 120.0, kMouse = 0.15;
    while (!quit && !g_interrupted) {
      SDL_Event e;
      double mouse_x = 0, mouse_y = 0;
      while (sdl().PollEvent(&e) != 0) {
        if (e.type == SDL_QUIT) quit = true;
        if (e.type == SDL_MOUSEMOTION) {
          mouse_x += e.motion.xrel;
          mouse_y += e.motion.yrel;
        }
        if (e.type == SDL_KEYDOWN && e.key.repeat == 0) {
          const SDL_Keycode k = e.key.keysym.sym;
          if (k == SDLK_ESCAPE || k == SDLK_q) quit = true;
          if (k == SDLK_TAB || k == SDLK_m) minimap = !minimap;
          if (k == SDLK_SPACE) {  // the door just ahead
            const double th = view.heading * std::numbers::pi / 180;
            for (double d = 0.3; d <= 1.5; d += 0.1) {
              const int i = static_cast<int>(std::floor(view.x + std::cos(th) * d));
              const int j = static_cast<int>(std::floor(view.y + std::sin(th) * d));
              if (!map.inside(i, j)) break;
              if (map.at(i, j).kind == maze::CellKind::kDoor) {
                bool known = false;
                for (MovingDoor& door : doors)
                  if (door.i == i && door.j == j) {
                    door.opening = true;
                    known = true;
                  }
                if (!known) doors.push_back({i, j, 0, true});
                break;
              }
              if (map.at(i, j).is_wall()) break;
            }
          }
        }
      }
      const auto now = Clock::now();
      const double dt = std::min(0.1, std::chrono::duration<double>(now - last).count());
      last = now;
      const Uint8* keys = sdl().GetKeyboardState(nullptr);
      const bool strafe_mod = keys[SDL_SCANCODE_LALT] || keys[SDL_SCANCODE_RALT];
      double turn = (keys[SDL_SCANCODE_RIGHT] - keys[SDL_SCANCODE_LEFT]) * kTurn * dt;
      double forward =
          (keys[SDL_SCANCODE_W] + keys[SDL_SCANCODE_UP] - keys[SDL_SCANCODE_S] - keys[SDL_SCANCODE_DOWN]);
      double strafe = keys[SDL_SCANCODE_D] - keys[SDL_SCANCODE_A];
      if (strafe_mod) {
        strafe += turn / (kTurn * dt);
        turn = 0;
      }
      view.heading = std::fmod(view.heading + turn + mouse_x * kMouse + 360, 360);
      view.pitch = std::clamp(view.pitch - mouse_y * kMouse, -60.0, 60.0);
      const double th = view.heading * std::numbers::pi / 180;
      const double len = std::hypot(forward, strafe);
      if (len > 0) {
        const double s = kSpeed * dt / len;
        // Right of the view is (-sin, cos): +y at heading 0, as column W-1 sees it.
        maze::move_player(map, view.x, view.y, (std::cos(th) * forward - std::sin(th) * strafe) * s,
                          (std::sin(th) * forward + std::cos(th) * strafe) * s, kRadius);
      }
      for (size_t k = 0; k < doors.size();) {
        MovingDoor& d = doors[k];
        maze::Cell& c = map.at(d.i, d.j);
        if (d.opening) {
          c.open = static_cast<float>(std::min(1.0, c.open + dt * 1.5));
          if (c.open >= 1) {
            d.opening = false;
            d.wait = 3;
          }
        } else if (d.wait > 0) {
          d.wait -= dt;
        } else {
          // Close only when the player's body is clear of the doorway.
          const bool clear = view.x + kRadius <= d.i || view.x - kRadius >= d.i + 1 ||
                             view.y + kRadius <= d.j || view.y - kRadius >= d.j + 1;
          if (clear) c.open = static_cast<float>(std::max(0.0, c.open - dt * 1.5));
          if (c.open <= 0) {
            doors.erase(doors.begin() + static_cast<std::ptrdiff_t>(k));
            continue;
          }
        }
        ++k;
      }
      maze::render(map, view, width, height, frame);
      if (minimap) draw_minimap(map, view, frame);
      sdl().UpdateTexture(texture.get(), nullptr, frame.rgba.data(), width * 4);
      sdl().RenderClear(renderer.get());
      sdl().RenderCopy(renderer.get(), texture.get(), nullptr, nullptr);
      sdl().RenderPresent(renderer.get());
      ++frames_since_title;
      const double since = std::chrono::duration<double>(now - title_time).count();
      if (since >= 0.5) {
        const std::string title =
            fmt::format("raycast maze {} - {:.0f} fps - {:.2f},{:.2f} facing {:.0f}", map.source,
                        frames_since_title / since, view.x, view.y, view.heading);
        sdl().SetWindowTitle(window.get(), title.c_str());
        title_time = now;
        frames_since_title = 0;
      }
    }
    sdl().SetRelativeMouseMode(SDL_FALSE);
  });
}

void run_maze(const MazeCliOptions& opt) {
  if (!opt.write_textures.empty()) {
    maze::write_builtin_textures(opt.write_textures);
    if (opt.map.empty()) return;
  }
  if (opt.map.empty()) throw UsageError("maze: a MAP file is required");
  int width = 0, height = 0;
  try {
    parse_size(opt.size, width, height);
  } catch (const UsageError& e) {
    throw UsageError(std::string("maze: ") + e.what());
  }
  if (width > 16384 || height > 16384) throw UsageError("maze: --size: at most 16384 pixels a side");
  if (!(opt.hfov > 0 && opt.hfov < 180))
    throw UsageError("maze: --hfov: expected an angle between 0 and 180");
  if (!(std::abs(opt.pitch) < 85)) throw UsageError("maze: --pitch: expected an angle between -85 and 85");
  if (opt.threads < 0) throw UsageError("maze: --threads: expected a positive count");
  if (opt.frames < 0) throw UsageError("maze: --frames: expected a positive count");
  if (opt.open != -1 && !(opt.open >= 0 && opt.open <= 1)) throw UsageError("maze: --open: expected 0 to 1");
  if (opt.play && opt.frames > 0) throw UsageError("maze: --play and --frames: choose one");
  if (!std::isnan(opt.facing) && !std::isfinite(opt.facing))
    throw UsageError("maze: --facing: expected a finite angle");
  double x = 0, y = 0;
  if (!opt.at.empty()) parse_at(opt.at, x, y);
  std::optional<tbb::global_control> limit;
  if (opt.threads > 0) limit.emplace(tbb::global_control::max_allowed_parallelism, opt.threads);

  Map map = maze::load_map(opt.map);
  for (const std::string& w : map.warnings) {
    if (opt.strict) throw Error(w + " (--strict)");
    if (!opt.quiet) fmt::print(stderr, "raycast: warning: {}\n", w);
  }
  if (opt.open >= 0)
    for (maze::Cell& c : map.cells)
      if (c.kind == maze::CellKind::kDoor) c.open = static_cast<float>(opt.open);
  View view;
  view.x = opt.at.empty() ? map.start.x : x;
  view.y = opt.at.empty() ? map.start.y : y;
  view.heading = std::isnan(opt.facing) ? map.start.heading : opt.facing;
  view.hfov = opt.hfov;
  view.pitch = opt.pitch;
  const int ci = static_cast<int>(std::floor(view.x)), cj = static_cast<int>(std::floor(view.y));
  if (!map.inside(ci, cj))
    throw UsageError(
        fmt::format("maze: --at: {},{} is outside the {}x{} map", view.x, view.y, map.width, map.height));
  if (map.at(ci, cj).kind == maze::CellKind::kSolid)
    throw UsageError(fmt::format("maze: --at: {},{} is inside a wall (cell {},{})", view.x, view.y, ci, cj));

  if (opt.play) {
    play(std::move(map), view, width, height);
    return;
  }
  maze::Frame frame;
  frame.keep_depth = !opt.depth.empty() || opt.frames == 0;
  if (opt.frames > 0) {                             // the benchmark: N frames turning once around, no files
    maze::render(map, view, width, height, frame);  // warm: pages touched, textures cached
    const auto t0 = Clock::now();
    const double cpu0 = cpu_seconds();
    for (int k = 0; k < opt.frames && !g_interrupted; ++k) {
      View v = view;
      v.heading = view.heading + 360.0 * k / opt.frames;
      maze::render(map, v, width, height, frame);
    }
    const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    const double cpu = cpu_seconds() - cpu0;
    const int fills = std::max(5, opt.frames);
    const double fill_cpu0 = cpu_seconds();
    const double fill = fill_seconds(frame.rgba, fills);
    const double fill_cpu = (cpu_seconds() - fill_cpu0) / fills;
    const double per_frame = seconds / opt.frames;
    const double pixels = static_cast<double>(width) * height;
    if (opt.json) {
      fmt::print("{}\n", nlohmann::ordered_json{{"frames", opt.frames},
                                                {"size", {width, height}},
                                                {"sprites", map.sprites.size()},
                                                {"seconds", seconds},
                                                {"fps", opt.frames / seconds},
                                                {"ms_per_frame", per_frame * 1e3},
                                                {"ns_per_column", per_frame * 1e9 / width},
                                                {"ns_per_pixel", per_frame * 1e9 / pixels},
                                                // CPU time of all threads: less disturbed by other load
                                                {"cpu_ms_per_frame", cpu * 1e3 / opt.frames},
                                                {"fill_ms", fill * 1e3},
                                                {"ratio_to_fill", per_frame / fill},
                                                // the same in CPU time (all threads), frame / memset
                                                {"fill_cpu_ms", fill_cpu * 1e3},
                                                {"cpu_ratio_to_fill", cpu / opt.frames / fill_cpu}}
                             .dump());
    } else {
      fmt::print(
          "{} frames of {}x{} in {:.3f} s: {:.1f} frames/s, {:.3f} ms a frame ({:.2f}x writing the frame "
          "once, "
          "{:.3f} ms)\n",
          opt.frames, width, height, seconds, opt.frames / seconds, per_frame * 1e3, per_frame / fill,
          fill * 1e3);
    }
    return;
  }

  const auto t0 = Clock::now();
  maze::render(map, view, width, height, frame);
  const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  const bool picture = !opt.output.empty() || !opt.json;
  const std::string output = opt.output.empty() ? default_output(opt.map, ".png", "maze.png") : opt.output;
  if (picture) maze::write_frame_png(output, frame);
  double depth_scale = 1;
  if (!opt.depth.empty()) depth_scale = maze::write_frame_depth(opt.depth, frame, view);
  if (opt.json) {
    nlohmann::ordered_json columns = nlohmann::ordered_json::array();
    for (const maze::ColumnHits& c : maze::cast_columns(map, view, width, height)) {
      nlohmann::ordered_json col;
      if (!c.hit) {
        col = {{"cell", nullptr},
               {"side", nullptr},
               {"distance", nullptr},
               {"u", nullptr},
               {"behind", nlohmann::ordered_json::array()}};
      } else {
        col = hit_json(c.first);
        col["behind"] = nlohmann::ordered_json::array();
        for (const maze::Hit& h : c.behind) col["behind"].push_back(hit_json(h));
      }
      columns.push_back(std::move(col));
    }
    nlohmann::ordered_json j{{"size", {width, height}}, {"at", {view.x, view.y}}, {"facing", view.heading},
                             {"hfov", view.hfov},       {"pitch", view.pitch},    {"seconds", seconds}};
    if (picture) j["output"] = output;
    if (!opt.depth.empty()) j["depth_scale"] = depth_scale;
    j["columns"] = std::move(columns);
    fmt::print(output == "-" && picture ? stderr : stdout, "{}\n", j.dump());
  } else if (opt.verbose) {
    fmt::print(stderr, "raycast: maze {}x{} cells, {} sprites: {}x{} frame in {:.3f} s -> {}\n", map.width,
               map.height, map.sprites.size(), width, height, seconds, output);
  }
}

}  // namespace

void add_maze_command(CLI::App& app) {
  auto opt = std::make_shared<MazeCliOptions>();
  CLI::App* cmd =
      app.add_subcommand("maze", "Grid ray casting (Wolfenstein 3D style): a frame, a benchmark or a game");
  cmd->add_option("map", opt->map, "Map: a text map, or a Tiled .tmj");
  cmd->add_option("-o,--output", opt->output, "Output PNG (- for standard output; default: MAP.png)");
  cmd->add_option("--size", opt->size, "Image size WIDTHxHEIGHT (default 800x600)");
  cmd->add_option("--at", opt->at, "Eye position X,Y in cells (default: the map's start)");
  cmd->add_option("--facing", opt->facing, "Heading in degrees: 0 = +x, 90 = +y (default: the map's start)");
  cmd->add_option("--hfov", opt->hfov, "Horizontal field of view, degrees (default 66)");
  cmd->add_option("--pitch", opt->pitch, "Look up (positive) or down, degrees, by shearing");
  cmd->add_option("--depth", opt->depth, "Write the depth along each pixel's ray (.pfm, or .png 16-bit)");
  cmd->add_option("--open", opt->open, "Open every door this far (0 closed to 1 open)");
  cmd->add_option("--frames", opt->frames, "Benchmark: render N frames (a full turn) and print the rate");
  cmd->add_option("--threads", opt->threads, "Threads (default: all cores)");
  cmd->add_option("--write-textures", opt->write_textures, "Write the built-in textures as PNGs into DIR");
  cmd->add_flag("--play", opt->play,
                "Open a window: WASD/arrows, mouse look, space opens doors, M the minimap");
  cmd->add_flag("--json", opt->json, "Print the columns' wall hits (or the benchmark's figures) as JSON");
  cmd->add_flag("--verbose", opt->verbose, "Print a summary on stderr");
  cmd->add_flag("--quiet", opt->quiet, "Print nothing but errors");
  cmd->add_flag("--strict,--hardwarnings", opt->strict, "Turn warnings into errors");
  cmd->callback([opt] { run_maze(*opt); });
}

}  // namespace raycast::cli
