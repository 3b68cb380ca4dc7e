// Shared pieces of the raycast command-line tool.
#pragma once

#include <CLI/CLI.hpp>
#include <atomic>
#include <optional>
#include <string>
#include <utility>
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
/// .scad goes through openscad with g_defines); `colorscheme` (OpenSCAD's
/// name, "" for none) sets the background and the default face colour.
Scene load_scene(const std::string& path, const std::string& colorscheme = "");

/// Parses WIDTHxHEIGHT (positive integers); throws UsageError naming --size.
void parse_size(const std::string& text, int& width, int& height);

/// Parses OpenSCAD's --camera EYE_X,EYE_Y,EYE_Z,CENTER_X,CENTER_Y,CENTER_Z
/// into c's eye, centre and up (Z, or Y looking straight up or down);
/// throws UsageError naming --camera.
void parse_camera(const std::string& text, Camera& c);

/// The view flags shared by render, edges and view (camera_flags.cpp).
struct CameraFlags {
  std::string camera;       // --camera: EYE,CENTER (6 numbers) or OpenSCAD's gimbal TRANSLATE,ROTATE,DIST (7)
  std::string projection;   // --projection perspective|ortho|p|o ("" = as the camera says)
  double fov = 0;           // --fov DEG (0 = as the camera says; 22.5 for .scad/.csg, else 45)
  bool viewall = false;     // --viewall: back off until the model's bounding sphere fits
  bool autocenter = false;  // --autocenter: look at the centre of the model's box
  std::string colorscheme;  // --colorscheme: OpenSCAD's scheme name ("" = raycast's colours)
  std::string scene_path;   // the scene file: .scad/.csg take OpenSCAD's habits
};
/// Declares --camera, --projection, --fov, --viewall, --autocenter,
/// --colorscheme and --imgsize (OpenSCAD's W,H, written into `size` as WxH).
void add_camera_options(CLI::App* cmd, CameraFlags& flags, std::string& size);
/// Checks the view flags; throws UsageError. Call it before loading the
/// scene, so that bad usage is reported first.
void check_camera_flags(const CameraFlags& flags);
/// The view: --camera, else the scene's camera, else (a .scad) the $vpt,
/// $vpr, $vpd, $vpf the model sets, else automatic_camera(); --projection,
/// --fov, --autocenter and --viewall adjust whichever it is. Throws UsageError.
Camera choose_camera(const Scene& scene, double aspect, const CameraFlags& flags);
/// OpenSCAD's gimbal camera: looking at `vpt` from `vpd` away, turned by
/// `vpr` (degrees about x, then y, then z; (0,0,0) looks down, +y up).
Camera openscad_gimbal_camera(const Vec3& vpt, const Vec3& vpr, double vpd);
/// OpenSCAD's colour scheme `name` (any case): {background, face colour}.
std::optional<std::pair<Color, Color>> colorscheme_colors(const std::string& name);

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
