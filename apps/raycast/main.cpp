// raycast: CSG ray casting from the command line.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <iterator>
#include <sstream>

#include "cli.hpp"

namespace raycast::cli {

std::atomic<bool> g_interrupted{false};
namespace {
volatile std::sig_atomic_t g_signal = 0;
// Only sets flags: the job polls them, stops, and leaves no partial file
// (outputs are written to a temporary and renamed only when complete).
void on_signal(int sig) {
  g_signal = sig;
  g_interrupted.store(true);
}
}  // namespace

Vec3 parse_vec3(const std::string& text, const std::string& flag) {
  double v[3];
  size_t pos = 0;
  for (int i = 0; i < 3; ++i) {
    const size_t comma = text.find(',', pos);
    const std::string part = text.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
    size_t used = 0;
    bool ok = !part.empty();
    if (ok) {
      try {
        v[i] = std::stod(part, &used);
      } catch (const std::exception&) {
        ok = false;
      }
    }
    if (!ok || used != part.size() || !std::isfinite(v[i]) || (i < 2) != (comma != std::string::npos))
      throw UsageError(fmt::format("{}: expected three finite numbers X,Y,Z, found '{}'", flag, text));
    pos = comma + 1;
  }
  return {v[0], v[1], v[2]};
}

Scene load_scene(const std::string& path) {
  if (path == "-") {
    std::string text{std::istreambuf_iterator<char>(std::cin), std::istreambuf_iterator<char>()};
    return Scene::from_string(text, "<stdin>");
  }
  return Scene::load_file(path);
}

}  // namespace raycast::cli

int main(int argc, char** argv) {
  using namespace raycast;
  CLI::App app{"raycast: CSG ray casting for solid modeling (after Roth, 1982)", "raycast"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "raycast 0.1.0");
  cli::add_query_command(app);
  cli::add_info_command(app);
  cli::add_render_command(app);
  cli::add_mass_command(app);
  struct sigaction action {};
  action.sa_handler = cli::on_signal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  } catch (const cli::UsageError& e) {
    fmt::print(stderr, "raycast: error: {}\n", e.what());
    return 2;
  } catch (const Error& e) {
    if (cli::g_interrupted) {
      fmt::print(stderr, "raycast: interrupted\n");
      return 128 + cli::g_signal;
    }
    fmt::print(stderr, "raycast: error: {}\n", e.what());
    return 1;
  } catch (const std::bad_alloc&) {
    fmt::print(stderr, "raycast: error: out of memory\n");
    return 1;
  } catch (const std::exception& e) {
    fmt::print(stderr, "raycast: error: {}\n", e.what());
    return 1;
  }
  return 0;
}
