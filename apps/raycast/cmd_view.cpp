// raycast view: an interactive window (SDL2) for modeling. The event loop
// never waits for a render: a worker thread renders progressively better
// frames (view_worker.hpp) and the loop shows the newest one.
#include <SDL.h>
#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <numbers>
#include <raycast/render.hpp>

#include "cli.hpp"
#include "cli_errors.hpp"
#include "sdl_library.hpp"
#include "view_worker.hpp"

namespace raycast::cli {

namespace {

using Clock = std::chrono::steady_clock;

struct ViewCliOptions {
  std::string scene;
  std::string size = "800x600";
  CameraFlags camera;
  int frames = 0;
  bool orbit = false, still = false, json = false;
};

const char* mode_name(ViewMode m) {
  switch (m) {
    case ViewMode::kShaded:
      return "shaded";
    case ViewMode::kEdges:
      return "edges";
    case ViewMode::kDepth:
      return "depth";
    case ViewMode::kNormals:
      return "normals";
  }
  return "";
}

class Viewer {
 public:
  Viewer(const ViewCliOptions& opt, Scene scene, const Camera& camera, int width, int height)
      : path_(opt.scene),
        width_(width),
        height_(height),
        scene_(std::make_shared<const Scene>(std::move(scene))),
        home_(Orbit::from_camera(camera)),
        orbit_(home_),
        frame_event_(sdl().RegisterEvents(1)),
        worker_([this] { wake(); }) {
    window_.reset(sdl().CreateWindow("raycast view", SDL_WINDOWPOS_CENTERED, SDL_WINDOWPOS_CENTERED, width,
                                     height, SDL_WINDOW_SHOWN));
    if (!window_) throw Error(fmt::format("view: cannot open a window: {}", sdl().GetError()));
    renderer_.reset(sdl().CreateRenderer(window_.get(), -1, 0));
    if (!renderer_) renderer_.reset(sdl().CreateRenderer(window_.get(), -1, SDL_RENDERER_SOFTWARE));
    if (!renderer_) throw Error(fmt::format("view: cannot draw in the window: {}", sdl().GetError()));
    // Reduced-size frames are blown up to the window with nearest neighbour: blocky, but honest.
    sdl().SetHint(SDL_HINT_RENDER_SCALE_QUALITY, "nearest");
    watch_stamp(stamp_);
    update_title();
  }

  void run_interactive() {
    submit(kMotionLevel);
    Clock::time_point last_poll = Clock::now();
    while (!quit_ && !g_interrupted) {
      SDL_Event e;
      // The timeout keeps the file watch and the refinement going when idle.
      if (sdl().WaitEventTimeout(&e, 25) != 0) {
        handle(e);
        while (sdl().PollEvent(&e) != 0) handle(e);
      }
      if (view_changed_) new_view();
      collect();
      refine();
      if (Clock::now() - last_poll >= std::chrono::milliseconds(250)) {
        last_poll = Clock::now();
        reload_if_changed();
      }
      if (redraw_) present();
    }
  }

  // N frames of a turn about the centre, each at the in-motion level.
  void run_orbit(int frames, bool json) {
    const Orbit start = orbit_;
    const auto t0 = Clock::now();
    for (int i = 0; i < frames; ++i) {
      orbit_.yaw = start.yaw + 2 * std::numbers::pi * i / frames;
      new_view();
      wait_for(generation_, kMotionLevel);
    }
    const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    const double fps = seconds > 0 ? frames / seconds : 0;
    if (json)
      fmt::print("{}\n",
                 nlohmann::ordered_json{
                     {"frames", frames}, {"seconds", seconds}, {"fps", fps}, {"size", {width_, height_}}}
                     .dump());
    else
      fmt::print("{} frames in {:.3f} s: {:.1f} frames/s at {}x{} (in motion: 1/4 size, no shadows)\n",
                 frames, seconds, fps, width_, height_);
  }

  // From a view at rest, every level in turn, as the window refines it.
  void run_still(bool json) {
    nlohmann::json levels = nlohmann::json::array();
    const auto t0 = Clock::now();
    for (int level = 0; level <= last_level(mode_); ++level) {
      submit(level);
      const ViewFrame& f = wait_for(generation_, level);
      levels.push_back({{"level", level},
                        {"size", {f.width, f.height}},
                        {"seconds", f.seconds},
                        {"elapsed", std::chrono::duration<double>(Clock::now() - t0).count()}});
    }
    const double total = std::chrono::duration<double>(Clock::now() - t0).count();
    if (json) {
      fmt::print("{}\n",
                 nlohmann::json{{"size", {width_, height_}}, {"levels", levels}, {"seconds", total}}.dump());
      return;
    }
    for (const auto& l : levels)
      fmt::print("level {}: {}x{} in {:.3f} s ({:.3f} s since the start)\n", l["level"].get<int>(),
                 l["size"][0].get<int>(), l["size"][1].get<int>(), l["seconds"].get<double>(),
                 l["elapsed"].get<double>());
    fmt::print("full quality in {:.3f} s\n", total);
  }

 private:
  struct Stamp {
    std::filesystem::file_time_type time{};
    uintmax_t size = 0;
    bool operator==(const Stamp&) const = default;
  };

  void wake() {
    SDL_Event e{};
    e.type = frame_event_;
    sdl().PushEvent(&e);  // thread-safe: the worker only wakes the loop
  }

  void submit(int level) {
    worker_.submit(ViewJob{generation_, scene_, orbit_.camera(), mode_, level, width_, height_});
  }

  void new_view() {
    view_changed_ = false;
    ++generation_;
    last_change_ = Clock::now();
    submit(kMotionLevel);
    update_title();
  }

  // Takes the worker's frame; a frame of an older view is still shown while
  // nothing newer is on screen, so a drag shows its progress.
  void collect() {
    std::optional<ViewFrame> f = worker_.take();
    if (!f) return;
    if (!f->error.empty()) {
      failed_generation_ = f->generation;
      report_error(f->error);
      render_error_ = true;
      return;
    }
    if (render_error_) {  // a render failed (not the file): a view that renders clears it
      render_error_ = false;
      error_.clear();
      update_title();
    }
    if (f->generation < shown_generation_ || (f->generation == shown_generation_ && f->level <= shown_level_))
      return;
    upload(*f);
    shown_generation_ = f->generation;
    shown_level_ = f->level;
  }

  // After the view has rested a moment, the next level.
  void refine() {
    if (shown_generation_ != generation_ || failed_generation_ == generation_) return;
    if (shown_level_ >= last_level(mode_) || !worker_.idle()) return;
    if (Clock::now() - last_change_ < std::chrono::milliseconds(150)) return;
    submit(shown_level_ + 1);
  }

  // Waits (pumping events) for a frame of this generation and level.
  const ViewFrame& wait_for(uint64_t generation, int level) {
    for (;;) {
      SDL_Event e;
      if (sdl().WaitEventTimeout(&e, 10) != 0 && e.type == SDL_QUIT) g_interrupted = true;
      while (sdl().PollEvent(&e) != 0)
        if (e.type == SDL_QUIT) g_interrupted = true;
      if (g_interrupted) throw Error("interrupted");
      std::optional<ViewFrame> f = worker_.take();
      if (!f) continue;
      if (!f->error.empty()) throw Error(f->error);
      if (f->generation != generation || f->level != level) continue;
      upload(*f);
      present();
      last_frame_ = std::move(*f);
      return last_frame_;
    }
  }

  void upload(const ViewFrame& f) {
    if (f.width != texture_w_ || f.height != texture_h_) {
      texture_.reset(sdl().CreateTexture(renderer_.get(), SDL_PIXELFORMAT_RGB24, SDL_TEXTUREACCESS_STREAMING,
                                         f.width, f.height));
      if (!texture_) throw Error(fmt::format("view: cannot make a texture: {}", sdl().GetError()));
      texture_w_ = f.width;
      texture_h_ = f.height;
    }
    sdl().UpdateTexture(texture_.get(), nullptr, f.rgb.data(), f.width * 3);
    redraw_ = true;
  }

  void present() {
    redraw_ = false;
    sdl().SetRenderDrawColor(renderer_.get(), 0, 0, 0, 255);
    sdl().RenderClear(renderer_.get());
    if (texture_) sdl().RenderCopy(renderer_.get(), texture_.get(), nullptr, nullptr);
    if (!error_.empty()) {
      // SDL has no text: the message is in the title and on stderr; the
      // red border says the picture is the last model that loaded.
      const int b = 6;
      const SDL_Rect bars[4] = {
          {0, 0, width_, b}, {0, height_ - b, width_, b}, {0, 0, b, height_}, {width_ - b, 0, b, height_}};
      sdl().SetRenderDrawColor(renderer_.get(), 230, 20, 20, 255);
      sdl().RenderFillRects(renderer_.get(), bars, 4);
    }
    sdl().RenderPresent(renderer_.get());
  }

  void update_title() {
    const std::string title = error_.empty()
                                  ? fmt::format("raycast view: {} ({}, {})", path_, mode_name(mode_),
                                                orbit_.orthographic ? "orthographic" : "perspective")
                                  : fmt::format("raycast view: error: {}", error_);
    if (title != title_) {
      title_ = title;
      sdl().SetWindowTitle(window_.get(), title_.c_str());
    }
  }

  void report_error(const std::string& message) {
    fmt::print(stderr, "raycast: error: {}\n", message);
    error_ = message;
    update_title();
    redraw_ = true;
  }

  bool watch_stamp(Stamp& s) const {
    if (path_ == "-") return false;
    std::error_code ec;
    s.time = std::filesystem::last_write_time(path_, ec);
    if (ec) return false;
    s.size = std::filesystem::file_size(path_, ec);
    return !ec;
  }

  // The file is polled (4 times a second): cheap, and it follows editors
  // that save by renaming a new file over the old one.
  void reload_if_changed() {
    Stamp now;
    if (!watch_stamp(now) || now == stamp_) return;
    stamp_ = now;
    try {
      scene_ = std::make_shared<const Scene>(load_scene(path_));
    } catch (const Error& e) {
      report_error(e.what());  // the last good model stays on screen
      render_error_ = false;
      return;
    }
    if (!error_.empty()) fmt::print(stderr, "raycast: {} loads again\n", path_);
    error_.clear();
    render_error_ = false;
    redraw_ = true;
    new_view();
  }

  void pick(int x, int y) const {
    Vec3 origin, dir;
    pixel_ray(orbit_.camera(), width_, height_, x, y, origin, dir);
    print_segments(*scene_, origin, dir, scene_->segments(Ray{origin, dir}));
    std::fflush(stdout);
  }

  void key(SDL_Keycode k) {
    constexpr double kStep = 10 * std::numbers::pi / 180 / 0.01;  // 10 degrees in Orbit::rotate's pixels
    bool changed = true;
    switch (k) {
      case SDLK_q:
      case SDLK_ESCAPE:
        quit_ = true, changed = false;
        break;
      case SDLK_LEFT:
        orbit_.rotate(-kStep, 0);
        break;
      case SDLK_RIGHT:
        orbit_.rotate(kStep, 0);
        break;
      case SDLK_UP:
        orbit_.rotate(0, -kStep);
        break;
      case SDLK_DOWN:
        orbit_.rotate(0, kStep);
        break;
      case SDLK_PLUS:
      case SDLK_EQUALS:
      case SDLK_KP_PLUS:
        orbit_.zoom(1 / 1.2);
        break;
      case SDLK_MINUS:
      case SDLK_KP_MINUS:
        orbit_.zoom(1.2);
        break;
      case SDLK_r:
        orbit_ = home_;
        break;
      case SDLK_1:
        mode_ = ViewMode::kShaded;
        break;
      case SDLK_2:
        mode_ = ViewMode::kEdges;
        break;
      case SDLK_3:
        mode_ = ViewMode::kDepth;
        break;
      case SDLK_4:
        mode_ = ViewMode::kNormals;
        break;
      case SDLK_o:
        orbit_.set_orthographic(true);
        break;
      case SDLK_p:
        orbit_.set_orthographic(false);
        break;
      default:
        changed = false;
    }
    view_changed_ = view_changed_ || changed;
  }

  void handle(const SDL_Event& e) {
    switch (e.type) {
      case SDL_QUIT:
        quit_ = true;
        break;
      case SDL_WINDOWEVENT:
        redraw_ = true;
        break;
      case SDL_KEYDOWN:
        key(e.key.keysym.sym);
        break;
      case SDL_MOUSEBUTTONDOWN:
        press_x_ = e.button.x;
        press_y_ = e.button.y;
        dragging_ = false;
        break;
      case SDL_MOUSEMOTION: {
        if (e.motion.state == 0) break;
        // A few pixels of slack so that a click is not a tiny drag.
        if (!dragging_ && std::abs(e.motion.x - press_x_) + std::abs(e.motion.y - press_y_) <= 3) break;
        dragging_ = true;
        const bool pan = (e.motion.state & SDL_BUTTON_LMASK) == 0 || (sdl().GetModState() & KMOD_SHIFT) != 0;
        if (pan)
          orbit_.pan(e.motion.xrel, e.motion.yrel, height_);
        else
          orbit_.rotate(e.motion.xrel, e.motion.yrel);
        view_changed_ = true;
        break;
      }
      case SDL_MOUSEBUTTONUP:
        if (e.button.button == SDL_BUTTON_LEFT && !dragging_) pick(e.button.x, e.button.y);
        dragging_ = false;
        break;
      case SDL_MOUSEWHEEL:
        if (e.wheel.y != 0) {
          orbit_.zoom(std::pow(0.9, e.wheel.y));
          view_changed_ = true;
        }
        break;
      default:
        break;
    }
  }

  std::string path_;
  int width_, height_;
  std::shared_ptr<const Scene> scene_;
  Orbit home_, orbit_;
  ViewMode mode_ = ViewMode::kShaded;
  uint64_t generation_ = 1, shown_generation_ = 0, failed_generation_ = 0;
  int shown_level_ = -1;
  Clock::time_point last_change_ = Clock::now();
  bool view_changed_ = false, redraw_ = true, quit_ = false, dragging_ = false, render_error_ = false;
  int press_x_ = 0, press_y_ = 0;
  std::string error_, title_;
  Stamp stamp_;
  ViewFrame last_frame_;
  uint32_t frame_event_;
  std::unique_ptr<SDL_Window, SdlDeleter> window_;
  std::unique_ptr<SDL_Renderer, SdlDeleter> renderer_;
  std::unique_ptr<SDL_Texture, SdlDeleter> texture_;
  int texture_w_ = 0, texture_h_ = 0;
  RenderWorker worker_;  // last: destroyed first, while the window still exists
};

void run_view(const ViewCliOptions& opt) {
  int width = 0, height = 0;
  parse_size(opt.size, width, height);
  if (width > 8192 || height > 8192) throw UsageError("--size: a window up to 8192x8192");
  CameraFlags camera_flags = opt.camera;
  camera_flags.scene_path = opt.scene;
  check_camera_flags(camera_flags);
  if (opt.frames < 0) throw UsageError("--frames: expected a positive count");
  if ((opt.frames > 0) != opt.orbit) throw UsageError("--frames N and --orbit go together");
  if (opt.still && opt.orbit) throw UsageError("--still and --orbit are separate benchmarks");
  if (opt.json && !opt.orbit && !opt.still)
    throw UsageError("--json goes with --frames N --orbit or --still");

  Scene scene = load_scene(opt.scene, camera_flags.colorscheme);
  const Camera camera = choose_camera(scene, static_cast<double>(width) / height, camera_flags);
  outside_leak_check([&] {
    const SdlSession session("view");
    Viewer viewer(opt, std::move(scene), camera, width, height);
    if (opt.orbit)
      viewer.run_orbit(opt.frames, opt.json);
    else if (opt.still)
      viewer.run_still(opt.json);
    else
      viewer.run_interactive();
  });
}

}  // namespace

void add_view_command(CLI::App& app) {
  auto opt = std::make_shared<ViewCliOptions>();
  CLI::App* cmd = app.add_subcommand(
      "view", "Open a window on the scene: orbit, pan, zoom; reloads the file when it is saved");
  cmd->add_option("scene", opt->scene, "Scene file (- for standard input: no reloading)")->required();
  cmd->add_option("--size", opt->size, "Window size WIDTHxHEIGHT (default 800x600)");
  add_camera_options(cmd, opt->camera, opt->size);
  cmd->add_option("--frames", opt->frames,
                  "Benchmark: render N frames of an orbit (with --orbit), then exit");
  cmd->add_flag("--orbit", opt->orbit, "Benchmark: turn once about the model's centre in --frames frames");
  cmd->add_flag("--still", opt->still, "Benchmark: time each refinement level of a view at rest, then exit");
  cmd->add_flag("--json", opt->json, "Benchmark: print the figures as JSON");
  // Choices: words in --help, checked before the command runs (cli_errors.hpp).
  choices(cmd->get_option("--projection"),
          {"perspective", "ortho", "p", "o", "orthogonal"});  // OpenSCAD spells them p, o
  cmd->callback([opt] { run_view(*opt); });
}

}  // namespace raycast::cli
