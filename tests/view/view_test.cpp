// raycast view on a real X display: an Xvfb server per test, screenshots of
// its root window taken with xwd and decoded here, clicks sent with xdotool.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "io/image.hpp"
#include "support/shell.hpp"

namespace {

using raycast::testing::shell;
using raycast::testing::slurp;
using namespace std::chrono_literals;
const std::string kBinary = raycast::testing::kRaycast;

std::string tmp(const std::string& name) { return ::testing::TempDir() + name; }

void write_file(const std::string& path, const std::string& text) {
  // Written to a temporary and renamed, as editors save: the viewer never reads half a file.
  const std::string part = path + ".part";
  std::ofstream(part) << text;
  std::filesystem::rename(part, path);
}

struct Rgb {
  int r = 0, g = 0, b = 0;
};

// An X screenshot in XWD format (what xwd writes): a big-endian header of
// 25 32-bit fields, the window name, the colour map, then the pixels.
struct Screenshot {
  int width = 0, height = 0;
  std::vector<Rgb> pixels;
  Rgb at(int x, int y) const { return pixels[static_cast<size_t>(y) * width + x]; }
};

uint32_t be32(const std::string& s, size_t at) {
  uint32_t v = 0;
  for (size_t i = 0; i < 4; ++i) v = v << 8 | static_cast<uint8_t>(s[at + i]);
  return v;
}

// The value of `mask`'s bits of a pixel, scaled to 0..255.
int channel(uint32_t pixel, uint32_t mask) {
  if (mask == 0) return 0;
  int shift = 0;
  while (((mask >> shift) & 1) == 0) ++shift;
  const uint32_t max = mask >> shift;
  return static_cast<int>(((pixel & mask) >> shift) * 255 / max);
}

bool parse_xwd(const std::string& s, Screenshot& shot) {
  if (s.size() < 100) return false;
  const uint32_t header_size = be32(s, 0), version = be32(s, 4), format = be32(s, 8);
  const uint32_t width = be32(s, 16), height = be32(s, 20), byte_order = be32(s, 28);
  const uint32_t bpp = be32(s, 44), bytes_per_line = be32(s, 48);
  const uint32_t masks[3] = {be32(s, 56), be32(s, 60), be32(s, 64)};
  const uint32_t ncolors = be32(s, 76);
  // ZPixmap, true colour, 24 or 32 bits a pixel: what Xvfb -screen WxHx24 gives.
  if (version != 7 || format != 2 || (bpp != 32 && bpp != 24)) return false;
  const size_t data = header_size + static_cast<size_t>(ncolors) * 12;
  if (s.size() < data + static_cast<size_t>(bytes_per_line) * height) return false;
  shot.width = static_cast<int>(width);
  shot.height = static_cast<int>(height);
  shot.pixels.resize(static_cast<size_t>(width) * height);
  const size_t bytes = bpp / 8;  // 24: packed, 3 bytes a pixel (rows padded to bytes_per_line)
  for (uint32_t y = 0; y < height; ++y)
    for (uint32_t x = 0; x < width; ++x) {
      const size_t at = data + static_cast<size_t>(y) * bytes_per_line + x * bytes;
      uint32_t p = 0;
      for (size_t i = 0; i < bytes; ++i) {
        const uint32_t byte = static_cast<uint8_t>(s[at + i]);
        p |= byte_order == 0 ? byte << (8 * i) : byte << (8 * (bytes - 1 - i));  // 0: LSBFirst
      }
      shot.pixels[static_cast<size_t>(y) * width + x] = {channel(p, masks[0]), channel(p, masks[1]),
                                                         channel(p, masks[2])};
    }
  return true;
}

// A process started with fork/exec, killed and reaped at the end.
class Child {
 public:
  Child(const std::vector<std::string>& argv, const std::string& display, const std::string& out,
        const std::string& err) {
    pid_ = fork();
    if (pid_ == 0) {
      if (!display.empty()) setenv("DISPLAY", display.c_str(), 1);
      const int o = open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      const int e = open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      dup2(o, 1);
      dup2(e, 2);
      std::vector<char*> args;
      for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
      args.push_back(nullptr);
      execvp(args[0], args.data());
      _exit(127);
    }
  }
  ~Child() { stop(); }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;
  bool running() const {
    int status = 0;
    return pid_ > 0 && waitpid(pid_, &status, WNOHANG) == 0;
  }
  void stop() {
    if (pid_ <= 0) return;
    kill(pid_, SIGTERM);
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
  }

 private:
  pid_t pid_ = -1;
};

bool wait_until(const std::function<bool()>& ready, std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    if (ready()) return true;
    std::this_thread::sleep_for(100ms);
  }
  return ready();
}

// An Xvfb server on a display number it picks itself (-displayfd), so
// tests running side by side never race for one. Black root window (-br).
class XServer {
 public:
  // One server at a time, across test processes (ctest -j runs the window
  // tests side by side): with two Xvfb servers starting and stopping
  // together, a viewer was seen (about one run in five) to get no window on
  // its own display for 30 s. The lock is held for the server's life.
  // (Close-on-exec: Xvfb must not inherit, and so hold, the lock.)
  XServer() : lock_(open(tmp("raycast_xvfb.lock").c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0644)) {
    if (lock_ >= 0) flock(lock_, LOCK_EX);
    start();
  }
  void start() {
    int fds[2];
    if (pipe(fds) != 0) return;
    log_ = tmp("xvfb_" + std::to_string(getpid()) + ".log");
    const std::string& log = log_;
    pid_ = fork();
    if (pid_ == 0) {
      close(fds[0]);
      const int e = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      dup2(e, 1);
      dup2(e, 2);
      const std::string fd = std::to_string(fds[1]);
      execlp("Xvfb", "Xvfb", "-displayfd", fd.c_str(), "-screen", "0", "640x480x24", "-br", "-nolisten",
             "tcp", static_cast<char*>(nullptr));
      _exit(127);
    }
    close(fds[1]);
    std::string number;
    char c;
    while (read(fds[0], &c, 1) == 1 && c != '\n') number += c;
    close(fds[0]);
    if (!number.empty()) display_ = ":" + number;
  }
  ~XServer() {
    stop();
    if (lock_ >= 0) close(lock_);  // releases the lock
  }
  void stop() {
    if (pid_ > 0) {
      kill(pid_, SIGTERM);
      int status = 0;
      waitpid(pid_, &status, 0);
    }
    pid_ = -1;
    display_.clear();
  }
  /// A fresh server (the lock stays held).
  void restart() {
    stop();
    start();
  }
  XServer(const XServer&) = delete;
  XServer& operator=(const XServer&) = delete;

  const std::string& display() const { return display_; }
  const std::string& log() const { return log_; }

  bool screenshot(Screenshot& shot) const {
    const std::string file = tmp("shot_" + std::to_string(getpid()) + ".xwd");
    if (shell("xwd -root -silent -display " + display_ + " > " + file + " 2>/dev/null").status != 0)
      return false;
    return parse_xwd(slurp(file), shot);
  }

 private:
  int lock_ = -1;
  pid_t pid_ = -1;
  std::string display_, log_;
};

// Where the window is: the box of pixels that are not the black root.
struct Box {
  int x0 = 0, y0 = 0, x1 = -1, y1 = -1;  // inclusive
  int cx() const { return (x0 + x1) / 2; }
  int cy() const { return (y0 + y1) / 2; }
};
Box window_box(const Screenshot& s) {
  Box b{s.width, s.height, -1, -1};
  for (int y = 0; y < s.height; ++y)
    for (int x = 0; x < s.width; ++x) {
      const Rgb p = s.at(x, y);
      if (p.r + p.g + p.b == 0) continue;
      b.x0 = std::min(b.x0, x), b.y0 = std::min(b.y0, y);
      b.x1 = std::max(b.x1, x), b.y1 = std::max(b.y1, y);
    }
  return b;
}

bool reddish(Rgb p) { return p.r > 100 && p.r > 2 * p.g + 20 && p.r > 2 * p.b + 20; }
bool bluish(Rgb p) { return p.b > 100 && p.b > 2 * p.r + 20 && p.b > p.g + 20; }
// The scene's default background, linear (0.16, 0.17, 0.20) in sRGB.
bool background(Rgb p) {
  return std::abs(p.r - 111) < 12 && std::abs(p.g - 115) < 12 && std::abs(p.b - 124) < 12;
}
bool border_red(Rgb p) { return p.r > 200 && p.g < 60 && p.b < 60; }

void save_png(const Screenshot& s, const std::string& path) {
  std::vector<uint8_t> bytes;
  for (const Rgb& p : s.pixels)
    bytes.insert(bytes.end(),
                 {static_cast<uint8_t>(p.r), static_cast<uint8_t>(p.g), static_cast<uint8_t>(p.b)});
  raycast::write_png8(path, s.width, s.height, 3, bytes.data());
}

const char* kRedCube = "color(\"red\") cube([2, 2, 2], center = true);\n";
const char* kBlueCube = "color(\"blue\") cube([2, 2, 2], center = true);\n";

class ViewWindow : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_FALSE(x_.display().empty()) << "Xvfb did not start: " << slurp(x_.log()); }

  void start(const std::string& scene, const std::string& name) {
    out_ = tmp(name + ".out");
    err_ = tmp(name + ".err");
    // Now and then (under ctest -j2, about one run in ten on the 2-core
    // machine) a viewer starts, sleeps in its event loop, and Xvfb shows no
    // window of it at all, as if its map request were never served (why is
    // not known; a fresh server has always shown it): when no window shows
    // within 10 s, the server and the viewer are started again (twice at
    // most). Every check below still waits for the picture it asks for.
    for (int attempt = 0;; ++attempt) {
      viewer_ = std::make_unique<Child>(std::vector<std::string>{kBinary, "view", scene, "--size", "320x240"},
                                        x_.display(), out_, err_);
      Screenshot shot;
      const bool shown = wait_until(
          [&] {
            if (!x_.screenshot(shot)) return false;
            const Box b = window_box(shot);
            return b.x1 >= b.x0;  // something other than the black root
          },
          10s);
      if (shown || attempt == 2 || !viewer_->running()) return;
      std::fprintf(stderr, "%s: no window after 10 s on %s; starting Xvfb and the viewer again\n",
                   name.c_str(), x_.display().c_str());
      viewer_.reset();
      x_.restart();
    }
  }

  // Waits until the screenshot's window satisfies `ok`; keeps the last shot as a PNG.
  bool wait_for_screen(const std::string& name, const std::function<bool(const Screenshot&, const Box&)>& ok,
                       std::chrono::milliseconds timeout = 30s) {
    Screenshot shot;
    const bool seen = wait_until(
        [&] {
          if (!x_.screenshot(shot)) return false;
          // The window is where the non-black pixels make a 320x240 box. A
          // shot that shows black inside it (depth and normals draw misses
          // black) keeps the last box found; a clean one updates it, since
          // the window may be mapped in one place and moved to another.
          const Box b = window_box(shot);
          if (b.x1 - b.x0 + 1 == 320 && b.y1 - b.y0 + 1 == 240) window_ = b;
          if (!window_) return false;
          return ok(shot, *window_);
        },
        timeout);
    if (!shot.pixels.empty()) save_png(shot, tmp(name + ".png"));
    if (!seen && !shot.pixels.empty()) {
      // Kept apart from the next run's, for whoever reads a failed CI log.
      const std::string kept = tmp(name + "_failed_" + std::to_string(getpid()) + ".png");
      save_png(shot, kept);
      const Box b = window_.value_or(Box{});
      std::fprintf(stderr, "%s: no match in time; last shot %s, window box (%d, %d)-(%d, %d)\n", name.c_str(),
                   kept.c_str(), b.x0, b.y0, b.x1, b.y1);
    }
    return seen;
  }

  XServer x_;
  std::optional<Box> window_;
  std::unique_ptr<Child> viewer_;
  std::string out_, err_;
};

TEST_F(ViewWindow, DrawsTheModel) {
  const std::string scene = tmp("view_red.csg");
  write_file(scene, kRedCube);
  start(scene, "view_draws");
  const bool drawn = wait_for_screen("view_draws", [](const Screenshot& s, const Box& b) {
    return reddish(s.at(b.cx(), b.cy())) && background(s.at(b.x0 + 2, b.y0 + 2)) &&
           background(s.at(b.x1 - 2, b.y0 + 2)) && background(s.at(b.x0 + 2, b.y1 - 2)) &&
           background(s.at(b.x1 - 2, b.y1 - 2));
  });
  EXPECT_TRUE(drawn) << "screenshot: " << tmp("view_draws.png") << "\n" << slurp(err_);
  EXPECT_TRUE(viewer_->running()) << slurp(err_);
}

TEST_F(ViewWindow, ReloadsOnSaveAndKeepsTheLastGoodModelOnError) {
  const std::string scene = tmp("view_reload.csg");
  write_file(scene, kRedCube);
  start(scene, "view_reload");
  auto centre = [](const std::function<bool(Rgb)>& test) {
    return [test](const Screenshot& s, const Box& b) { return test(s.at(b.cx(), b.cy())); };
  };
  ASSERT_TRUE(wait_for_screen("view_reload_red", centre(reddish))) << slurp(err_);

  write_file(scene, kBlueCube);
  EXPECT_TRUE(wait_for_screen("view_reload_blue", centre(bluish), 30s)) << slurp(err_);

  // A mistake: the blue cube stays, a red border says so, the error goes to stderr.
  write_file(scene, "color(\"blue\") cubee([2, 2, 2]);\n");
  EXPECT_TRUE(wait_for_screen(
      "view_reload_error",
      [](const Screenshot& s, const Box& b) {
        return bluish(s.at(b.cx(), b.cy())) && border_red(s.at(b.x0 + 1, b.cy())) &&
               border_red(s.at(b.cx(), b.y1 - 1));
      },
      30s));
  EXPECT_TRUE(wait_until(
      [&] { return slurp(err_).find("raycast: error: " + scene + ":1:") != std::string::npos; }, 20s))
      << slurp(err_);

  // Fixed: the border goes.
  write_file(scene, kRedCube);
  EXPECT_TRUE(wait_for_screen(
      "view_reload_fixed",
      [](const Screenshot& s, const Box& b) {
        return reddish(s.at(b.cx(), b.cy())) && background(s.at(b.x0 + 1, b.y0 + 1));
      },
      30s));
  EXPECT_TRUE(viewer_->running());
}

// Numbers out: the words and their order must be those of raycast query.
std::string words(const std::string& text) {
  return std::regex_replace(text, std::regex("-?[0-9][0-9.e+-]*"), "#");
}

TEST_F(ViewWindow, ClickPrintsTheRaysSegmentsAsQueryDoes) {
  const std::string scene = tmp("view_click.csg");
  write_file(scene, kRedCube);
  start(scene, "view_click");
  Box box;
  ASSERT_TRUE(wait_for_screen("view_click", [&](const Screenshot& s, const Box& b) {
    box = b;
    return reddish(s.at(b.cx(), b.cy()));
  })) << slurp(err_);
  const std::string click = "DISPLAY=" + x_.display() + " xdotool mousemove " + std::to_string(box.cx()) +
                            " " + std::to_string(box.cy()) + " click 1";
  // With no window manager a click can reach the window before SDL takes it
  // as the mouse's: click again if nothing came (the first query is compared).
  bool answered = false;
  for (int attempt = 0; attempt < 3 && !answered; ++attempt) {
    ASSERT_EQ(shell(click).status, 0) << click;
    answered = wait_until([&] { return slurp(out_).find("out ") != std::string::npos; }, 10s);
  }
  ASSERT_TRUE(answered) << slurp(out_) << slurp(err_);
  std::string printed = slurp(out_);
  size_t end = 0;  // one segment: four lines
  for (int line = 0; line < 4 && end != std::string::npos; ++line) end = printed.find('\n', end + (line > 0));
  printed = printed.substr(0, end == std::string::npos ? end : end + 1);
  EXPECT_NE(printed.find(": 1 segment\n"), std::string::npos) << printed;
  EXPECT_NE(printed.find("cube #0 face"), std::string::npos) << printed;

  // The same ray (to the six digits printed) through raycast query.
  std::smatch m;
  ASSERT_TRUE(std::regex_search(printed, m, std::regex(R"(ray origin \(([^)]*)\) dir \(([^)]*)\))")));
  auto no_spaces = [](std::string s) {
    s.erase(std::remove(s.begin(), s.end(), ' '), s.end());
    return s;
  };
  const auto q =
      shell(kBinary + " query " + scene + " --origin " + no_spaces(m[1]) + " --dir " + no_spaces(m[2]));
  ASSERT_EQ(q.status, 0);
  EXPECT_EQ(q.out.substr(0, q.out.find('\n')), printed.substr(0, printed.find('\n')));
  EXPECT_EQ(words(q.out), words(printed)) << q.out << printed;
}

TEST_F(ViewWindow, KeysSwitchModesAndADragTurnsTheViewWithoutAQuery) {
  const std::string scene = tmp("view_keys.csg");
  write_file(scene, kRedCube);
  start(scene, "view_keys");
  Box box;
  ASSERT_TRUE(wait_for_screen("view_keys", [&](const Screenshot& s, const Box& b) {
    box = b;
    return reddish(s.at(b.cx(), b.cy()));
  })) << slurp(err_);
  const std::string xdo = "DISPLAY=" + x_.display() + " xdotool ";
  auto key = [&](const std::string& k) { ASSERT_EQ(shell(xdo + "key " + k).status, 0); };
  auto corner = [](const Screenshot& s, const Box& b) { return s.at(b.x0 + 3, b.y0 + 3); };
  auto gray = [](Rgb p) { return std::abs(p.r - p.g) < 4 && std::abs(p.g - p.b) < 4; };

  key("2");  // edges: black lines on white
  EXPECT_TRUE(wait_for_screen("view_keys_edges", [&](const Screenshot& s, const Box& b) {
    const Rgb c = corner(s, b);
    return c.r == 255 && c.g == 255 && c.b == 255;
  }));
  key("3");  // depth: gray where the cube is, black for the misses
  EXPECT_TRUE(wait_for_screen("view_keys_depth", [&](const Screenshot& s, const Box& b) {
    const Rgb c = corner(s, b), m = s.at(b.cx(), b.cy());
    return c.r + c.g + c.b == 0 && gray(m) && m.r > 40;
  }));
  key("4");  // normals: colours where the cube is
  EXPECT_TRUE(wait_for_screen("view_keys_normals", [&](const Screenshot& s, const Box& b) {
    const Rgb c = corner(s, b), m = s.at(b.cx(), b.cy());
    return c.r + c.g + c.b == 0 && !gray(m);
  }));
  key("1");
  ASSERT_TRUE(wait_for_screen("view_keys_shaded", [&](const Screenshot& s, const Box& b) {
    return reddish(s.at(b.cx(), b.cy())) && background(corner(s, b));
  }));

  // Drag the model off to one side (pan with the right button): the centre
  // shows the background, and a drag is not a click.
  const std::string x = std::to_string(box.cx()), y = std::to_string(box.cy());
  const std::string right = std::to_string(box.cx() + 150);
  ASSERT_EQ(shell(xdo + "mousemove " + x + " " + y + " mousedown 3 mousemove " +
                  std::to_string(box.cx() + 60) + " " + y + " mousemove " + right + " " + y + " mouseup 3")
                .status,
            0);
  EXPECT_TRUE(wait_for_screen("view_keys_panned", [&](const Screenshot& s, const Box& b) {
    return background(s.at(b.cx(), b.cy())) && reddish(s.at(std::min(b.x1 - 4, b.cx() + 150), b.cy()));
  }));
  key("r");  // back home
  EXPECT_TRUE(wait_for_screen(
      "view_keys_home", [&](const Screenshot& s, const Box& b) { return reddish(s.at(b.cx(), b.cy())); }));
  EXPECT_EQ(slurp(out_), "");
  key("q");
  EXPECT_TRUE(wait_until([&] { return !viewer_->running(); }, 20s));
}

TEST_F(ViewWindow, OrbitBenchmarkPrintsJson) {
  const std::string scene = tmp("view_bench.csg");
  write_file(scene, kRedCube);
  const auto r = shell("DISPLAY=" + x_.display() + " " + kBinary + " view " + scene +
                       " --size 160x120 --frames 8 --orbit --json");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(r.out.rfind("{\"frames\":8,\"seconds\":", 0), 0u) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_GT(j["seconds"].get<double>(), 0);
  EXPECT_GT(j["fps"].get<double>(), 0);
  EXPECT_EQ(j["size"], nlohmann::json::array({160, 120}));

  const auto still =
      shell("DISPLAY=" + x_.display() + " " + kBinary + " view " + scene + " --size 160x120 --still --json");
  ASSERT_EQ(still.status, 0) << still.out;
  const auto s = nlohmann::json::parse(still.out);
  EXPECT_EQ(s["levels"].size(), 4u);
  EXPECT_EQ(s["levels"][3]["size"], nlohmann::json::array({160, 120}));
}

TEST(ViewCli, UsageAndSceneErrorsComeBeforeAnyWindow) {
  const std::string scene = tmp("view_usage.csg");
  write_file(scene, kRedCube);
  EXPECT_EQ(shell("env -u DISPLAY " + kBinary + " view " + scene + " --frames 3 2>/dev/null").status, 2);
  EXPECT_EQ(shell("env -u DISPLAY " + kBinary + " view " + scene + " --size 0x3 2>/dev/null").status, 2);
  EXPECT_EQ(shell("env -u DISPLAY " + kBinary + " view " + scene + " --projection fish 2>/dev/null").status,
            2);
  const std::string bad = tmp("view_bad.csg");
  write_file(bad, "cube([1, 1, 1]);\nsphre(1);\n");
  const auto r = shell("env -u DISPLAY " + kBinary + " view " + bad + " 2>&1");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("raycast: error: " + bad + ":2:"), std::string::npos) << r.out;
  // No display: an error, not a crash.
  const auto nodisplay = shell("env -u DISPLAY SDL_VIDEODRIVER=x11 " + kBinary + " view " + scene + " 2>&1");
  EXPECT_EQ(nodisplay.status, 1);
  EXPECT_NE(nodisplay.out.find("raycast: error: view: cannot open a window"), std::string::npos)
      << nodisplay.out;
}

}  // namespace
