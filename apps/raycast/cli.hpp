// Shared pieces of the raycast command-line tool.
#pragma once

#include <CLI/CLI.hpp>
#include <atomic>
#include <string>

#include "raycast/scene.hpp"

namespace raycast::cli {

/// Bad usage: exits with status 2 (bad input files exit with 1).
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Parses "X,Y,Z" into a finite vector; throws UsageError naming the flag.
Vec3 parse_vec3(const std::string& text, const std::string& flag);

/// Loads the scene named on the command line ("-" reads standard input).
Scene load_scene(const std::string& path);

/// Set by SIGINT/SIGTERM; long jobs poll it and stop with "interrupted".
extern std::atomic<bool> g_interrupted;

/// Registers a subcommand; `run` is called when it was chosen.
void add_query_command(CLI::App& app);
void add_info_command(CLI::App& app);
void add_render_command(CLI::App& app);
void add_mass_command(CLI::App& app);

}  // namespace raycast::cli
