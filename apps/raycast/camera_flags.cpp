// The view flags of render, edges and view, with OpenSCAD's habits for
// OpenSCAD input (.scad, .csg): its field of view, its gimbal camera, its
// spellings (--imgsize, --viewall, --autocenter, --projection=o|p,
// --colorscheme) and the $vpt/$vpr/$vpd/$vpf a model sets.
//
// OpenSCAD 2021.01's camera, as its manual ("Using OpenSCAD in a command
// line environment") and its export behaviour show it:
// - the vertical field of view is 22.5 degrees;
// - the gimbal form TX,TY,TZ,RX,RY,RZ,DIST looks at (TX,TY,TZ) from DIST
//   away; with rotation (0,0,0) it looks straight down with +y up, and the
//   view turns by RX about x, then RY about y, then RZ about z (the model
//   turned the other way: Rx(90-RX) Ry(-RY) Rz(-RZ) in the view transform);
// - --viewall moves the eye along its line of sight until the bounding
//   sphere of the model's box, seen from the centre, fits the vertical
//   field of view; --autocenter first moves the centre to the box's centre;
//   the box is the preview's (Scene::preview_bounds: the positive leaves'
//   boxes, whole operands of intersections, '%' parts too);
// - an orthographic view is as high as the perspective one at the centre;
// - a model that sets any of $vpt, $vpr, $vpd, $vpf is viewed by the gimbal
//   camera they make (unset ones at their defaults [0,0,0], [0,0,0], 500,
//   22.5), unless --camera is given.
#include <fmt/format.h>
#include <unistd.h>

#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <optional>
#include <string_view>

#include "cli.hpp"
#include "raycast/error.hpp"
#include "raycast/render.hpp"

namespace raycast::cli {

namespace {

constexpr double kOpenscadFov = 22.5;  // degrees, vertical

// Comma-separated finite numbers; throws UsageError naming `flag`.
std::vector<double> parse_numbers(const std::string& text, const std::string& flag,
                                  const std::string& expected) {
  std::vector<double> v;
  size_t pos = 0;
  while (pos <= text.size()) {
    const size_t comma = std::min(text.find(',', pos), text.size());
    const std::string part = text.substr(pos, comma - pos);
    size_t used = 0;
    double x = 0;
    try {
      x = std::stod(part, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (part.empty() || used != part.size() || !std::isfinite(x))
      throw UsageError(fmt::format("{}: expected {}, found '{}'", flag, expected, text));
    v.push_back(x);
    pos = comma + 1;
  }
  return v;
}

double radians(double degrees) { return degrees * std::numbers::pi / 180; }

// Rotations about the axes, applied to a vector.
Vec3 rotate_x(const Vec3& p, double deg) {
  const double c = std::cos(radians(deg)), s = std::sin(radians(deg));
  return {p.x, c * p.y - s * p.z, s * p.y + c * p.z};
}
Vec3 rotate_y(const Vec3& p, double deg) {
  const double c = std::cos(radians(deg)), s = std::sin(radians(deg));
  return {c * p.x + s * p.z, p.y, -s * p.x + c * p.z};
}
Vec3 rotate_z(const Vec3& p, double deg) {
  const double c = std::cos(radians(deg)), s = std::sin(radians(deg));
  return {c * p.x - s * p.y, s * p.x + c * p.y, p.z};
}

// Z up, unless the view is straight up or down.
Vec3 z_up_for(const Vec3& eye, const Vec3& center) {
  return length(cross(center - eye, Vec3{0, 0, 1})) > 1e-9 * length(center - eye) ? Vec3{0, 0, 1}
                                                                                  : Vec3{0, 1, 0};
}

// OpenSCAD's viewpoint variables, as a model sets them (or their defaults).
struct Viewpoint {
  Vec3 vpt{0, 0, 0}, vpr{0, 0, 0};
  double vpd = 500, vpf = kOpenscadFov;
  bool operator==(const Viewpoint& o) const {
    return vpt.x == o.vpt.x && vpt.y == o.vpt.y && vpt.z == o.vpt.z && vpr.x == o.vpr.x && vpr.y == o.vpr.y &&
           vpr.z == o.vpr.z && vpd == o.vpd && vpf == o.vpf;
  }
};

// The numbers of an openscad echo line "ECHO: RAYCAST_VIEWPOINT = [[..], [..], d, f]".
std::optional<Viewpoint> parse_viewpoint_echo(const std::string& log) {
  const std::string_view key = "RAYCAST_VIEWPOINT = ";
  const size_t at = log.find(key);
  if (at == std::string::npos) return std::nullopt;
  std::vector<double> v;
  const char* p = log.c_str() + at + key.size();
  const char* const end = log.c_str() + log.size();
  while (p < end && *p != '\n' && v.size() < 8) {
    if (std::isdigit(static_cast<unsigned char>(*p)) || *p == '-' || *p == '.') {
      char* next = nullptr;
      v.push_back(std::strtod(p, &next));
      p = next;
    } else {
      ++p;
    }
  }
  if (v.size() != 8) return std::nullopt;
  for (double x : v)
    if (!std::isfinite(x)) return std::nullopt;
  Viewpoint vp;
  vp.vpt = {v[0], v[1], v[2]};
  vp.vpr = {v[3], v[4], v[5]};
  vp.vpd = v[6];
  vp.vpf = v[7];
  return vp;
}

// The $vp* variables a .scad model sets, read by a second openscad run
// that includes the model and echoes them (the .csg export drops top-level
// assignments). Nothing when the model sets none of them, or openscad
// cannot tell.
std::optional<Viewpoint> model_viewpoint(const std::string& scad_path) {
  std::error_code ec;
  const std::filesystem::path model = std::filesystem::absolute(scad_path, ec);
  if (ec) return std::nullopt;
  char dir_template[] = "/tmp/raycast-vp-XXXXXX";
  if (!mkdtemp(dir_template)) return std::nullopt;
  const std::filesystem::path dir = dir_template;
  const std::filesystem::path wrapper = dir / "viewpoint.scad", echo = dir / "viewpoint.echo";
  std::ofstream(wrapper) << "include <" << model.string() << ">\n"
                         << "echo(RAYCAST_VIEWPOINT = [$vpt, $vpr, $vpd, $vpf]);\n";
  std::string command = "openscad -o '" + echo.string() + "' '" + wrapper.string() + "'";
  for (const std::string& d : g_defines) {
    std::string quoted;
    for (char c : d) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
    command += " -D '" + quoted + "'";
  }
  command += " >/dev/null 2>&1";
  std::string log;
  if (std::system(command.c_str()) == 0) {
    std::ifstream in(echo);
    log.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  std::filesystem::remove_all(dir, ec);
  const std::optional<Viewpoint> vp = parse_viewpoint_echo(log);
  if (!vp || *vp == Viewpoint{}) return std::nullopt;
  return vp;
}

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}
bool is_scad(const std::string& path) { return lower_extension(path) == ".scad"; }
bool has_openscad_extension(const std::string& path) {
  return is_scad(path) || lower_extension(path) == ".csg";
}

// OpenSCAD's colour schemes (its color-schemes/render/*.json): the
// background and the front face colour, sRGB.
struct Scheme {
  std::string_view name;
  uint32_t background, face;
};
constexpr Scheme kSchemes[] = {
    {"Cornfield", 0xffffe5, 0xf9d72c},  {"Metallic", 0xaaaaff, 0xddddff},
    {"Sunset", 0xaa4444, 0xffaaaa},     {"Starnight", 0x000000, 0xffffe0},
    {"BeforeDawn", 0x333333, 0xcccccc}, {"Nature", 0xfafafa, 0x16a085},
    {"DeepOcean", 0x333333, 0xeeeeee},  {"Solarized", 0xfdf6e3, 0xb58800},
    {"Tomorrow", 0xf8f8f8, 0x4271ae},   {"Tomorrow Night", 0x1d1f21, 0x81a2be},
    {"Monotone", 0xffffe5, 0xf9d72c},
};

// A scheme's sRGB code as the linear colour the renderer works in (the
// IEC 61966-2-1 curve), so that the picture shows the scheme's own codes.
Color from_hex(uint32_t rgb) {
  auto linear = [](uint32_t code) {
    const double c = code / 255.0;
    return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
  };
  return {linear((rgb >> 16) & 0xff), linear((rgb >> 8) & 0xff), linear(rgb & 0xff), 1};
}

}  // namespace

void add_camera_options(CLI::App* cmd, CameraFlags& flags, std::string& size) {
  cmd->add_option("--camera", flags.camera,
                  "EYE_X,EYE_Y,EYE_Z,CENTER_X,CENTER_Y,CENTER_Z, or OpenSCAD's gimbal "
                  "TX,TY,TZ,RX,RY,RZ,DIST");
  cmd->add_option("--projection", flags.projection, "perspective|ortho (OpenSCAD's p|o too)");
  cmd->add_option("--fov", flags.fov,
                  "Vertical field of view, degrees (perspective; default 22.5 for .scad/.csg as in OpenSCAD, "
                  "else 45)");
  cmd->add_flag("--viewall", flags.viewall,
                "Move the eye back until the whole model is in view (OpenSCAD's)");
  cmd->add_flag("--autocenter", flags.autocenter, "Look at the centre of the model's box (OpenSCAD's)");
  cmd->add_option_function<std::string>(
      "--imgsize",
      [&size](const std::string& v) {
        const std::vector<double> n = parse_numbers(v, "--imgsize", "WIDTH,HEIGHT");
        if (n.size() != 2 || n[0] < 1 || n[1] < 1 || n[0] != std::floor(n[0]) || n[1] != std::floor(n[1]))
          throw UsageError(
              fmt::format("--imgsize: expected WIDTH,HEIGHT (positive integers), found '{}'", v));
        size = fmt::format("{}x{}", static_cast<long long>(n[0]), static_cast<long long>(n[1]));
      },
      "Image size WIDTH,HEIGHT (OpenSCAD's spelling of --size)");
  std::string names;
  for (const Scheme& s : kSchemes) names += (names.empty() ? "" : ", ") + std::string(s.name);
  cmd->add_option("--colorscheme", flags.colorscheme, "OpenSCAD's colours: " + names);
}

// "" (as the camera says), "perspective" or "ortho", from any of the
// spellings raycast and OpenSCAD accept.
std::string projection_name(const std::string& p) {
  if (p == "p") return "perspective";
  if (p == "o" || p == "orthogonal") return "ortho";
  return p;
}

void check_camera_flags(const CameraFlags& flags) {
  const std::string p = projection_name(flags.projection);
  if (p != "" && p != "perspective" && p != "ortho")
    throw UsageError(fmt::format(
        "--projection: expected perspective or ortho (or OpenSCAD's p, o), found '{}'", flags.projection));
  if (flags.fov != 0 && !(flags.fov > 0 && flags.fov < 180))
    throw UsageError("--fov: expected an angle between 0 and 180");
  if (!flags.camera.empty()) {
    const size_t n = parse_numbers(flags.camera, "--camera", "6 or 7 numbers").size();
    if (n != 6 && n != 7)
      throw UsageError(
          fmt::format("--camera: expected EYE_X,EYE_Y,EYE_Z,CENTER_X,CENTER_Y,CENTER_Z (6 numbers) "
                      "or OpenSCAD's TX,TY,TZ,RX,RY,RZ,DIST (7), found {} numbers",
                      n));
  }
  if (!flags.colorscheme.empty() && !colorscheme_colors(flags.colorscheme))
    throw UsageError(
        fmt::format("--colorscheme: unknown scheme '{}' (OpenSCAD's: Cornfield, Metallic, Sunset, "
                    "Starnight, BeforeDawn, Nature, DeepOcean, Solarized, Tomorrow, Tomorrow "
                    "Night, Monotone)",
                    flags.colorscheme));
}

std::optional<std::pair<Color, Color>> colorscheme_colors(const std::string& name) {
  for (const Scheme& s : kSchemes) {
    bool same = s.name.size() == name.size();
    for (size_t i = 0; same && i < name.size(); ++i)
      same = std::tolower(static_cast<unsigned char>(s.name[i])) ==
             std::tolower(static_cast<unsigned char>(name[i]));
    if (same) return std::pair{from_hex(s.background), from_hex(s.face)};
  }
  return std::nullopt;
}

void parse_camera(const std::string& text, Camera& c) {
  const std::string expected = "six numbers EYE_X,EYE_Y,EYE_Z,CENTER_X,CENTER_Y,CENTER_Z";
  const std::vector<double> v = parse_numbers(text, "--camera", expected);
  if (v.size() != 6)
    throw UsageError(fmt::format("--camera: expected {}, found {} numbers", expected, v.size()));
  c.eye = {v[0], v[1], v[2]};
  c.center = {v[3], v[4], v[5]};
  if (!(dot(c.center - c.eye, c.center - c.eye) > 0))
    throw UsageError("--camera: the eye and the centre must differ");
  c.up = z_up_for(c.eye, c.center);
}

Camera openscad_gimbal_camera(const Vec3& vpt, const Vec3& vpr, double vpd) {
  // The view transform is Rx(90 - RX) Ry(-RY) Rz(-RZ) after moving vpt to
  // the origin, with the eye at (0, -DIST, 0) and z up; its inverse places
  // the eye and the up direction in the world.
  auto to_world = [&](const Vec3& p) { return rotate_z(rotate_y(rotate_x(p, vpr.x - 90), vpr.y), vpr.z); };
  Camera c;
  c.present = true;
  c.center = vpt;
  c.eye = vpt + to_world(Vec3{0, -vpd, 0});
  c.up = to_world(Vec3{0, 0, 1});
  c.fov = kOpenscadFov;
  return c;
}

Camera choose_camera(const Scene& scene, double aspect, const CameraFlags& flags) {
  check_camera_flags(flags);
  const bool openscad = has_openscad_extension(flags.scene_path);
  const std::string projection = projection_name(flags.projection);
  const bool ortho_flag = projection == "ortho";
  const double default_fov = openscad ? kOpenscadFov : 45;
  std::optional<Camera> chosen;
  bool openscad_view = false;  // placed as OpenSCAD places its camera (for its ortho height)
  if (!flags.camera.empty()) {
    const std::vector<double> v = parse_numbers(flags.camera, "--camera", "6 or 7 numbers");
    // From the automatic camera, so that an orthographic view of raycast's
    // own scenes keeps the height that frames the model.
    Camera c = automatic_camera(scene, aspect, ortho_flag, flags.fov > 0 ? flags.fov : default_fov);
    if (v.size() == 7) {
      if (!(v[6] > 0)) throw UsageError("--camera: the gimbal distance DIST must be positive");
      c = openscad_gimbal_camera({v[0], v[1], v[2]}, {v[3], v[4], v[5]}, v[6]);
      c.fov = flags.fov > 0 ? flags.fov : default_fov;
    } else {
      parse_camera(flags.camera, c);
    }
    chosen = c;
    openscad_view = openscad || v.size() == 7;
  } else if (!scene.camera().present && is_scad(flags.scene_path)) {
    if (const std::optional<Viewpoint> vp = model_viewpoint(flags.scene_path)) {
      if (!(vp->vpd > 0) || !(vp->vpf > 0 && vp->vpf < 180))
        throw UsageError(
            fmt::format("{}: $vpd must be positive and $vpf between 0 and 180", flags.scene_path));
      Camera c = openscad_gimbal_camera(vp->vpt, vp->vpr, vp->vpd);
      c.fov = vp->vpf;
      chosen = c;
      openscad_view = true;
    }
  }
  Camera cam;
  if (chosen) {
    cam = *chosen;
  } else if (scene.camera().present) {
    cam = scene.camera();
  } else {
    // raycast's own framing, from OpenSCAD's default direction.
    cam = automatic_camera(scene, aspect, ortho_flag, flags.fov > 0 ? flags.fov : default_fov);
  }
  if (flags.fov > 0) cam.fov = flags.fov;
  if (!projection.empty())
    cam.orthographic = ortho_flag;
  else if (chosen)
    cam.orthographic = false;
  // OpenSCAD frames its preview's box; raycast's own scenes their solid's.
  const Bounds b = openscad ? scene.preview_bounds() : scene.bounds();
  if ((flags.viewall || flags.autocenter) && !b.empty && b.bounded) {
    const Vec3 box_center = (b.lo + b.hi) * 0.5;
    const Vec3 line = cam.center - cam.eye;
    if (flags.autocenter) {
      cam.center = box_center;
      cam.eye = cam.center - line;
    }
    if (flags.viewall) {
      const double radius = length(box_center - cam.center) + 0.5 * length(b.hi - b.lo);
      const double distance = radius / std::sin(radians(cam.fov / 2));
      cam.eye = cam.center - line * (distance / length(line));
    }
    openscad_view = true;
  }
  // OpenSCAD's orthographic view is as high as its perspective one at the
  // centre; raycast's automatic camera sets its own height.
  if (cam.orthographic && openscad_view)
    cam.height = 2 * length(cam.center - cam.eye) * std::tan(radians(cam.fov / 2));
  return cam;
}

}  // namespace raycast::cli
