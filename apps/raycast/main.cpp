// raycast: CSG ray casting from the command line.
#include <fmt/format.h>
#include <malloc.h>
#include <sys/mman.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cctype>
#include <charconv>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <iterator>
#include <sstream>

#include "cli.hpp"
#include "cli_errors.hpp"
#include "raycast/render.hpp"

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

// A command lives for a second or less and touches most of what it
// allocates once (a scene's primitives, a picture's pixels), so first-touch
// page faults are a large part of it: about 10 µs each on the VMs we
// measure on, 10,700 of them (0.1 s) in a 1024x1024 render of SPD balls 4
// (docs/benchmarks.md). glibc is told to take its memory from one heap that
// grows 256 MiB at a time (address space only; pages come as they are
// touched) and never hands back, and the kernel to back that heap with
// 2 MiB pages where it can (transparent huge pages), one fault per 512.
void tune_allocator() {
  constexpr size_t kPad = size_t{256} << 20, kHugePage = size_t{2} << 20;
  mallopt(M_MMAP_THRESHOLD, 32 << 20);  // glibc's largest: big blocks from the heap too
  mallopt(M_TOP_PAD, static_cast<int>(kPad));
  mallopt(M_TRIM_THRESHOLD, static_cast<int>(kPad));
  char* const old_top = static_cast<char*>(sbrk(0));
  void* volatile block = malloc(1 << 20);  // grows the heap, by the padding, now
  free(block);
  char* const top = static_cast<char*>(sbrk(0));
  // From the first 2 MiB boundary in the new part of the heap.
  char* const start = old_top + (kHugePage - reinterpret_cast<uintptr_t>(old_top) % kHugePage) % kHugePage;
  // A hint: where the kernel has no huge pages to give, nothing changes.
  if (top > start) madvise(start, static_cast<size_t>(top - start), MADV_HUGEPAGE);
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

std::string default_output(const std::string& scene, const std::string& extension,
                           const std::string& fallback) {
  if (scene == "-") return fallback;
  std::string base = scene.substr(scene.find_last_of('/') + 1);
  const size_t dot = base.find_last_of('.');
  if (dot != std::string::npos && dot > 0) base.resize(dot);
  return base + extension;
}

std::vector<std::string> g_defines;
Facets g_facets = Facets::kAuto;

// --strict / --hardwarnings of every subcommand (OpenSCAD's leniency, issue
// 23): a scene's warnings become errors.
std::vector<const CLI::Option*> g_strict_flags;

namespace {
Scene with_warnings(Scene scene) {
  for (const std::string& w : scene.warnings()) fmt::print(stderr, "raycast: warning: {}\n", w);
  return scene;
}
}  // namespace

Scene load_scene(const std::string& path, const std::string& colorscheme) {
  LoadOptions options;
  options.facets = g_facets;
  for (const CLI::Option* flag : g_strict_flags) options.strict |= flag->count() > 0;
  if (!colorscheme.empty()) {
    const auto colors = colorscheme_colors(colorscheme);
    if (!colors) throw UsageError(fmt::format("--colorscheme: unknown scheme '{}'", colorscheme));
    options.background = colors->first;
    options.default_color = colors->second;
  }
  if (path == "-") {
    std::string text{std::istreambuf_iterator<char>(std::cin), std::istreambuf_iterator<char>()};
    return with_warnings(Scene::from_string(text, "<stdin>", options));
  }
  if (!g_defines.empty()) {
    // The same test Scene::load_file makes: the extension, in any case.
    std::string ext = path.size() >= 5 ? path.substr(path.size() - 5) : "";
    for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (ext != ".scad") throw UsageError("--define: only a .scad model takes definitions");
    options.defines = g_defines;
  }
  return with_warnings(Scene::load_file(path, options));
}

void parse_size(const std::string& text, int& w, int& h) {
  const char* begin = text.data();
  const char* end = begin + text.size();
  auto [mid, e1] = std::from_chars(begin, end, w);
  bool ok = e1 == std::errc() && mid != end && *mid == 'x';
  if (ok) {
    auto [last, e2] = std::from_chars(mid + 1, end, h);
    ok = e2 == std::errc() && last == end;
  }
  if (!ok || w <= 0 || h <= 0)
    throw UsageError(fmt::format("--size: expected WIDTHxHEIGHT, found '{}'", text));
}

}  // namespace raycast::cli

int main(int argc, char** argv) {
  using namespace raycast;
  cli::tune_allocator();
  const std::string version = "raycast 0.1.0";
  CLI::App app{"raycast: CSG ray casting for solid modeling (after Roth, 1982)", "raycast"};
  app.require_subcommand(1);
  app.set_version_flag("--version", version);
  app.get_formatter()->column_width(36);
  cli::add_query_command(app);
  cli::add_info_command(app);
  cli::add_render_command(app);
  cli::add_edges_command(app);
  cli::add_bench_command(app);
  cli::add_mass_command(app);
  cli::add_view_command(app);
  cli::add_maze_command(app);
  cli::add_terrain_command(app);
  cli::add_volume_command(app);
  // Every command reads a scene, so every command takes definitions for a .scad.
  for (CLI::App* sub : app.get_subcommands({}))
    sub->add_option("-D,--define", cli::g_defines, "NAME=VALUE for a .scad model (passed to openscad as -D)")
        ->expected(1)
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  // Commands with their own --strict (mass, maze, terrain, volume) apply it
  // to the scene too; the others get one for the scene's warnings.
  for (CLI::App* sub : app.get_subcommands({})) {
    const CLI::Option* own = sub->get_option_no_throw("--strict");
    if (!own) {
      own = sub->add_flag_function(
          "--strict,--hardwarnings", [](std::int64_t) {},
          "Every warning is an error (what OpenSCAD skips with a warning: a 2-D object in a 3-D scene, a "
          "transform that is not finite, a cube of size 0, ...)");
    }
    cli::g_strict_flags.push_back(own);
  }
  const std::map<std::string, Facets> facets{
      {"auto", Facets::kAuto}, {"exact", Facets::kExact}, {"openscad", Facets::kOpenscad}};
  for (CLI::App* sub : app.get_subcommands({}))
    cli::choices(sub->add_option("--facets", cli::g_facets,
                                 fmt::format("round primitives: exact (always round), openscad (faceted as "
                                             "OpenSCAD meshes them), auto (round unless an explicit $fn of "
                                             "3..{} asks for a polygon; the default)",
                                             kMaxAutoFacets))
                     ->transform(CLI::CheckedTransformer(facets, CLI::ignore_case).description("")),
                 {"exact", "openscad", "auto"}, true);
  cli::prepare_options(app);
  // The build writes the man pages and the completions from these tables
  // (hidden: not in --help; docs/cli.md).
  if (argc == 3 && (std::string(argv[1]) == "--man-pages" || std::string(argv[1]) == "--completions")) {
    try {
      if (std::string(argv[1]) == "--man-pages")
        cli::write_man_pages(app, argv[2], version);
      else
        cli::write_completions(app, argv[2]);
    } catch (const std::exception& e) {
      fmt::print(stderr, "raycast: error: {}\n", e.what());
      return 1;
    }
    return 0;
  }
  struct sigaction action {};
  action.sa_handler = cli::on_signal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
  // The subcommand chosen, for "raycast: error: SUBCOMMAND: ..." on a usage error.
  std::string command;
  auto usage_error = [&](const std::string& message) {
    const bool named = !command.empty() && message.rfind(command + ": ", 0) == 0;
    fmt::print(stderr, "raycast: error: {}{}\n", command.empty() || named ? "" : command + ": ", message);
    return 2;
  };
  try {
    cli::check_arguments(app, argc, argv, command);
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    const std::string message = cli::describe_parse_error(app, command, e);
    command.clear();  // named already
    return usage_error(message);
  } catch (const cli::UsageError& e) {
    return usage_error(e.what());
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
