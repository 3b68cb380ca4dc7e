// Shared pieces of the raycast command-line tool.
#pragma once

#include <CLI/CLI.hpp>
#include <atomic>
#include <string>
#include <vector>

#include "raycast/scene.hpp"

namespace raycast::cli {

/// Bad usage: exits with status 2 (bad input files exit with 1).
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Parses "X,Y,Z" into a finite vector; throws UsageError naming the flag.
Vec3 parse_vec3(const std::string& text, const std::string& flag);

/// The output file a command writes when -o is left out: the scene's name
/// with `extension` (".png"), in the current directory; `fallback` for stdin.
std::string default_output(const std::string& scene, const std::string& extension,
                           const std::string& fallback);

/// -D/--define NAME=VALUE, for a .scad model.
extern std::vector<std::string> g_defines;
/// --facets, on every subcommand.
extern Facets g_facets;

/// Loads the scene named on the command line ("-" reads standard input; a
/// .scad goes through openscad with g_defines).
Scene load_scene(const std::string& path);

/// Parses WIDTHxHEIGHT (positive integers); throws UsageError naming --size.
void parse_size(const std::string& text, int& width, int& height);

/// Parses OpenSCAD's --camera EYE_X,EYE_Y,EYE_Z,CENTER_X,CENTER_Y,CENTER_Z
/// into c's eye, centre and up (Z, or Y looking straight up or down);
/// throws UsageError naming --camera.
void parse_camera(const std::string& text, Camera& c);

/// The view flags shared by render and edges.
struct CameraFlags {
  std::string camera;      // --camera EYE_X,EYE_Y,EYE_Z,CENTER_X,CENTER_Y,CENTER_Z (OpenSCAD's)
  std::string projection;  // --projection perspective|ortho ("" = as the camera says)
  double fov = 0;          // --fov DEG (0 = as the camera says)
};
/// Checks --projection and --fov; throws UsageError. Call it before loading
/// the scene, so that bad usage is reported first.
void check_camera_flags(const CameraFlags& flags);
/// The view: --camera, else the scene's camera, else automatic_camera();
/// --projection and --fov adjust whichever it is. Throws UsageError.
Camera choose_camera(const Scene& scene, double aspect, const CameraFlags& flags);

/// Prints one ray's segments in `raycast query`'s text format (also what a
/// click in `raycast view` prints).
void print_segments(const Scene& scene, const Vec3& origin, const Vec3& dir,
                    const std::vector<Segment>& segments);

/// Set by SIGINT/SIGTERM; long jobs poll it and stop with "interrupted".
extern std::atomic<bool> g_interrupted;

/// Registers a subcommand; `run` is called when it was chosen.
void add_query_command(CLI::App& app);
void add_info_command(CLI::App& app);
void add_render_command(CLI::App& app);
void add_mass_command(CLI::App& app);
void add_edges_command(CLI::App& app);
void add_bench_command(CLI::App& app);
void add_view_command(CLI::App& app);
void add_maze_command(CLI::App& app);     // cmd_maze.cpp
void add_terrain_command(CLI::App& app);  // cmd_terrain.cpp
void add_volume_command(CLI::App& app);   // cmd_volume.cpp

}  // namespace raycast::cli
