#include "io/nff_reader.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>
#include <system_error>

#include "io/text_cursor.hpp"

namespace raycast {
namespace {

constexpr int kMaxResolution = 16384;

// Within a line: NFF.TXT is line oriented, so '\n' is never a blank. '\r'
// is, which makes CRLF files read like LF ones.
bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

class Parser {
 public:
  Parser(std::string_view text, const std::string& file, const NffLimits& limits)
      : s_(text), file_(file), limits_(limits), pos_(text::bom_length(text)), line_start_(pos_) {}

  NffScene parse() {
    if (s_.size() > limits_.max_bytes)
      throw Error(FileLoc{file_, 0, 0}, fmt::format("file is {} bytes, more than the limit of {} bytes",
                                                    s_.size(), limits_.max_bytes));
    while (seek_content()) {
      const size_t start = pos_;
      entity_start_ = start;
      const std::string_view word = token();
      if (word == "s") {
        sphere();
      } else if (word == "p") {
        polygon(false);
      } else if (word == "pp") {
        polygon(true);
      } else if (word == "c") {
        cone();
      } else if (word == "f") {
        fill();
      } else if (word == "l") {
        light();
      } else if (word == "b") {
        background(start);
      } else if (word == "v") {
        view(start);
      } else {
        pos_ = start;
        throw error_here(fmt::format("unknown entity {} (NFF has v, b, l, f, c, s, p, pp and # comments)",
                                     describe_here()));
      }
    }
    return std::move(scene_);
  }

 private:
  // ---- positions and errors ----

  FileLoc loc_at(size_t pos) const {
    const auto clamp = [](uint64_t v) { return static_cast<int>(std::min<uint64_t>(v, INT_MAX)); };
    return FileLoc{file_, clamp(line_), clamp(pos - line_start_ + 1)};
  }
  Error error_at(size_t pos, const std::string& message) const { return Error(loc_at(pos), message); }
  Error error_here(const std::string& message) const { return error_at(pos_, message); }

  // What is at pos_, for "found ...": the token, quoted and shortened, with
  // unprintable bytes escaped.
  std::string describe_here() const {
    if (pos_ >= s_.size()) return "end of file";
    if (s_[pos_] == '\n') return "end of line";
    std::string out = "'";
    size_t i = pos_;
    for (; i < s_.size() && i < pos_ + 24 && !is_blank(s_[i]) && s_[i] != '\n'; ++i) {
      const auto c = static_cast<unsigned char>(s_[i]);
      if (c >= 0x20 && c < 0x7f) {
        out += static_cast<char>(c);
      } else {
        out += fmt::format("\\x{:02x}", c);
      }
    }
    if (i < s_.size() && i == pos_ + 24 && !is_blank(s_[i]) && s_[i] != '\n') out += "...";
    return out + "'";
  }

  // ---- lexing ----

  void skip_blanks() {
    while (pos_ < s_.size() && is_blank(s_[pos_])) ++pos_;
  }

  // True at the end of the current line's fields: '\n', a comment, or EOF.
  bool at_eol() {
    skip_blanks();
    return pos_ >= s_.size() || s_[pos_] == '\n' || s_[pos_] == '#';
  }

  // Moves to the next field, skipping blanks, comments and line ends; false at EOF.
  bool seek_content() {
    for (;;) {
      skip_blanks();
      if (pos_ >= s_.size()) return false;
      const char c = s_[pos_];
      if (c == '#') {
        const size_t nl = s_.find('\n', pos_);
        pos_ = nl == std::string_view::npos ? s_.size() : nl;
      } else if (c == '\n') {
        ++pos_;
        ++line_;
        line_start_ = pos_;
      } else {
        return true;
      }
    }
  }

  // A record's next line: NFF.TXT puts each vertex (and each view field) on
  // its own line. A file that stops early is truncated.
  void need_line(const std::string& what) {
    if (!seek_content()) throw error_here("unexpected end of file: expected " + what);
  }

  void end_of_line(const char* after) {
    if (!at_eol())
      throw error_here(fmt::format("expected end of line after {}, found {}", after, describe_here()));
  }

  std::string_view token() {
    skip_blanks();
    const size_t start = pos_;
    while (pos_ < s_.size() && !is_blank(s_[pos_]) && s_[pos_] != '\n' && s_[pos_] != '#') ++pos_;
    return s_.substr(start, pos_ - start);
  }

  bool at_delimiter(const char* p) const {
    return p == s_.data() + s_.size() || is_blank(*p) || *p == '\n' || *p == '#';
  }

  // `what` and `part` name the field ("sphere center" "x"); they are only
  // formatted on error, so the hot path allocates nothing.
  double number(const char* what, const char* part = nullptr) {
    skip_blanks();
    last_pos_ = pos_;
    const char* begin = s_.data() + pos_;
    const char* end = s_.data() + s_.size();
    // from_chars takes no '+', printf-style writers may emit one.
    if (begin != end && *begin == '+' && begin + 1 != end &&
        (std::isdigit(static_cast<unsigned char>(begin[1])) || begin[1] == '.'))
      ++begin;
    double v = 0;
    const auto [ptr, ec] = std::from_chars(begin, end, v);
    if (ec == std::errc::result_out_of_range && at_delimiter(ptr))
      throw error_here(fmt::format("number out of range ({}), found {}", field(what, part), describe_here()));
    if (ec != std::errc() || !at_delimiter(ptr))
      throw error_here(fmt::format("expected a number ({}), found {}", field(what, part), describe_here()));
    if (!std::isfinite(v))
      throw error_here(
          fmt::format("expected a finite number ({}), found {}", field(what, part), describe_here()));
    pos_ = static_cast<size_t>(ptr - s_.data());
    return v;
  }

  int64_t integer(const char* what) {
    skip_blanks();
    last_pos_ = pos_;
    const char* begin = s_.data() + pos_;
    const char* end = s_.data() + s_.size();
    if (begin != end && *begin == '+' && begin + 1 != end &&
        std::isdigit(static_cast<unsigned char>(begin[1])))
      ++begin;
    int64_t v = 0;
    const auto [ptr, ec] = std::from_chars(begin, end, v);
    if (ec == std::errc::result_out_of_range && at_delimiter(ptr))
      throw error_here(fmt::format("integer out of range ({}), found {}", what, describe_here()));
    if (ec != std::errc() || !at_delimiter(ptr))
      throw error_here(fmt::format("expected an integer ({}), found {}", what, describe_here()));
    pos_ = static_cast<size_t>(ptr - s_.data());
    return v;
  }

  static std::string field(const char* what, const char* part) {
    return part ? fmt::format("{} {}", what, part) : std::string(what);
  }

  Vec3 vec3(const char* what) {
    const double x = number(what, "x");
    const double y = number(what, "y");
    const double z = number(what, "z");
    return {x, y, z};
  }
  Vec3 color(const char* what) {
    const double r = number(what, "red");
    const double g = number(what, "green");
    const double b = number(what, "blue");
    return {r, g, b};
  }

  // ---- entities ----

  void count_objects(uint64_t n) {
    if (n > limits_.max_objects || objects_ > limits_.max_objects - n)
      throw error_at(entity_start_,
                     fmt::format("more than {} objects (lights, materials, primitives and polygon vertices)",
                                 limits_.max_objects));
    objects_ += n;
  }

  uint32_t material_for_primitive() {
    if (!material_) {
      // Primitives before any "f": NFF.TXT gives no default; see kNffDefaultMaterial.
      scene_.materials.push_back(kNffDefaultMaterial);
      material_ = static_cast<uint32_t>(scene_.materials.size() - 1);
    }
    return *material_;
  }

  void view(size_t start) {
    if (scene_.view.present)
      throw error_at(start, fmt::format("a second view (the first 'v' is at line {})", view_line_));
    view_line_ = line_;
    const FileLoc v_loc = loc_at(start);
    end_of_line("'v'");
    NffView& v = scene_.view;
    const auto keyword = [&](const char* name, const char* nth) {
      need_line(
          fmt::format("'{}' ({} line of the view block that 'v' at line {} starts)", name, nth, view_line_));
      const size_t at = pos_;
      if (token() != name) {
        pos_ = at;
        throw error_here(
            fmt::format("expected '{}' ({} line of the view block that 'v' at line {} starts), found {}",
                        name, nth, view_line_, describe_here()));
      }
    };
    keyword("from", "1st");
    v.from = vec3("view from");
    end_of_line("the view's 'from' point");
    keyword("at", "2nd");
    v.at = vec3("view at");
    end_of_line("the view's 'at' point");
    keyword("up", "3rd");
    skip_blanks();
    const FileLoc up_loc = loc_at(pos_);
    v.up = vec3("view up");
    end_of_line("the view's 'up' vector");
    keyword("angle", "4th");
    v.angle_deg = number("view angle in degrees");
    if (!(v.angle_deg > 0 && v.angle_deg < 180))
      throw error_at(last_pos_,
                     fmt::format("view angle must be between 0 and 180 degrees, found {}", v.angle_deg));
    end_of_line("the view angle");
    keyword("hither", "5th");
    v.hither = number("view hither distance");
    if (!(v.hither > 0))
      throw error_at(last_pos_, fmt::format("view hither must be positive, found {}", v.hither));
    end_of_line("the view's hither distance");
    keyword("resolution", "6th");
    v.width = resolution("resolution width");
    v.height = resolution("resolution height");
    end_of_line("the view's resolution");
    if (v.from == v.at) throw Error(v_loc, "view 'from' and 'at' are the same point: no view direction");
    const Vec3 side = cross(v.at - v.from, v.up);
    if (side == Vec3{}) throw Error(up_loc, "view 'up' is zero or parallel to the view direction");
    v.present = true;
  }

  int resolution(const char* what) {
    const int64_t n = integer(what);
    if (n < 1 || n > kMaxResolution)
      throw error_at(last_pos_, fmt::format("{} must be 1 to {}, found {}", what, kMaxResolution, n));
    return static_cast<int>(n);
  }

  void background(size_t start) {
    if (scene_.has_background)
      throw error_at(start,
                     fmt::format("a second background (the first 'b' is at line {})", background_line_));
    background_line_ = line_;
    scene_.background = color("background");
    end_of_line("the background color");
    scene_.has_background = true;
  }

  void light() {
    count_objects(1);
    NffLight l;
    l.position = vec3("light position");
    if (!at_eol()) l.color = color("light color");
    end_of_line("the light");
    scene_.lights.push_back(l);
  }

  void fill() {
    count_objects(1);
    if (scene_.materials.size() >= std::numeric_limits<uint32_t>::max())
      throw error_here("too many materials");
    NffMaterial m;
    m.color = color("fill color");
    m.kd = number("fill Kd (diffuse)");
    m.ks = number("fill Ks (specular)");
    m.shine = number("fill Shine (Phong exponent)");
    m.transmittance = number("fill T (transmittance)");
    m.ior = number("fill index of refraction");
    end_of_line("the fill material");
    scene_.materials.push_back(m);
    material_ = static_cast<uint32_t>(scene_.materials.size() - 1);
  }

  void sphere() {
    count_objects(1);
    NffSphere s;
    s.line = line_;
    s.center = vec3("sphere center");
    s.radius = number("sphere radius");
    if (!(s.radius > 0))
      throw error_at(
          last_pos_,
          fmt::format("sphere radius must be positive, found {}{}", s.radius,
                      s.radius < 0 ? " (NFF's inside-only negative radius is not supported)" : ""));
    end_of_line("the sphere radius");
    s.material = material_for_primitive();
    scene_.spheres.push_back(s);
  }

  void cone() {
    const uint64_t cone_line = line_;
    count_objects(1);
    NffCone c;
    c.line = cone_line;
    // NFF.TXT: base and apex on the two lines after "c"; SPD writes all eight
    // numbers on the "c" line. Either layout (or a mix) is read.
    if (at_eol()) need_line(fmt::format("the cone base (the line after 'c' at line {})", cone_line));
    c.base = vec3("cone base");
    c.base_radius = number("cone base radius");
    const size_t base_r_pos = last_pos_;
    const FileLoc base_r_loc = loc_at(base_r_pos);
    if (at_eol()) need_line(fmt::format("the cone apex (2nd line after 'c' at line {})", cone_line));
    const size_t apex_pos = pos_;
    c.apex = vec3("cone apex");
    c.apex_radius = number("cone apex radius");
    const size_t apex_r_pos = last_pos_;
    end_of_line("the cone apex radius");
    if (c.base_radius < 0 || c.apex_radius < 0) {
      // NFF.TXT: "a negative value for both radii" means only the inside is visible.
      if (c.base_radius > 0)
        throw error_at(apex_r_pos, "cone radii must have the same sign; apex radius is negative");
      if (c.apex_radius > 0)
        throw Error(base_r_loc, "cone radii must have the same sign; base radius is negative");
      c.base_radius = -c.base_radius;
      c.apex_radius = -c.apex_radius;
      c.inside_only = true;
    }
    if (c.base_radius == 0 && c.apex_radius == 0) throw error_at(apex_r_pos, "cone radii are both zero");
    if (c.base == c.apex)
      throw error_at(apex_pos, "cone base and apex are the same point (NFF.TXT forbids it)");
    c.material = material_for_primitive();
    scene_.cones.push_back(c);
  }

  void polygon(bool patch) {
    const uint64_t poly_line = line_;
    const char* kind = patch ? "patch" : "polygon";
    const int64_t n = integer(patch ? "patch vertex count" : "polygon vertex count");
    const size_t n_pos = last_pos_;
    if (n < 3) throw error_at(n_pos, fmt::format("a {} needs at least 3 vertices, found {}", kind, n));
    end_of_line(patch ? "the patch vertex count" : "the polygon vertex count");
    // Before reserving: each vertex line takes at least "0 0 0\n" (6 bytes;
    // 12 with a normal), so a count the rest of the file cannot hold is a lie
    // or a truncation, and never allocates.
    const uint64_t per_line = patch ? 12 : 6;
    const uint64_t room = (s_.size() - pos_ + 1) / per_line;
    if (static_cast<uint64_t>(n) > room)
      throw error_at(n_pos,
                     fmt::format("{} vertex count {} is more than the rest of the file can hold (at most {})",
                                 kind, n, room));
    count_objects(static_cast<uint64_t>(n) + 1);
    NffPolygon p;
    p.line = poly_line;
    p.vertices.reserve(static_cast<size_t>(n));
    if (patch) p.normals.reserve(static_cast<size_t>(n));
    for (int64_t i = 0; i < n; ++i) {
      if (at_eol()) need_line(fmt::format("vertex {} of {} of the {} at line {}", i + 1, n, kind, poly_line));
      p.vertices.push_back(vec3(patch ? "patch vertex" : "polygon vertex"));
      if (patch) {
        skip_blanks();
        const size_t normal_pos = pos_;
        const Vec3 nv = vec3("patch normal");
        if (nv == Vec3{}) throw error_at(normal_pos, "patch normal is zero");
        p.normals.push_back(nv);
      }
      end_of_line(patch ? "the patch vertex and normal" : "the polygon vertex");
    }
    p.material = material_for_primitive();
    scene_.polygons.push_back(std::move(p));
  }

  std::string_view s_;
  const std::string& file_;
  NffLimits limits_;
  size_t pos_;  // after a byte-order mark
  uint64_t line_ = 1;
  size_t line_start_;
  size_t entity_start_ = 0;
  size_t last_pos_ = 0;  // where the last number started, for range errors
  uint64_t objects_ = 0;
  uint64_t view_line_ = 0, background_line_ = 0;
  std::optional<uint32_t> material_;
  NffScene scene_;
};

}  // namespace

NffScene parse_nff(std::string_view text, const std::string& file_name, const NffLimits& limits) {
  return Parser(text, file_name, limits).parse();
}

}  // namespace raycast
