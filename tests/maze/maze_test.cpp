// raycast maze: the column walk against an independent brute force, corner
// rays, the fisheye check, sprites against the depth buffer, doors,
// collision, Tiled against text maps, and malformed maps.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "io/image.hpp"
#include "raycast/error.hpp"
#include "raycast/maze.hpp"

namespace raycast::maze {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
const std::string kExamples = RAYCAST_SOURCE_DIR "/examples/maze/";

// A map of the given cells ('#' solid, anything else empty), floors at 0,
// ceilings at `ceiling`, walls `height` high.
Map grid(const std::vector<std::string>& rows, double ceiling = 1) {
  Map m;
  m.height = static_cast<int>(rows.size());
  m.width = static_cast<int>(rows[0].size());
  m.cells.resize(static_cast<size_t>(m.width * m.height));
  m.texture_index("brick");
  for (int j = 0; j < m.height; ++j)
    for (int i = 0; i < m.width; ++i) {
      Cell& c = m.at(i, j);
      c.ceiling = static_cast<float>(ceiling);
      c.height = static_cast<float>(ceiling);
      if (rows[static_cast<size_t>(j)][static_cast<size_t>(i)] == '#') c.kind = CellKind::kSolid;
    }
  return m;
}

// ---- the brute force: every crossing of the ray with the grid lines -----

struct Crossing {
  double t;
  bool x;  // a line x = k (else y = k)
};

// The walls a ray meets and sees, found without stepping: all crossings of
// the lines x = k and y = k in the map, sorted (x first at equal t), the
// cell entered after each, and a wall seen when its top rises above every
// nearer wall's top edges (floors at 0, ceilings far above, eye at 0.5).
std::vector<Hit> brute_force(const Map& m, double px, double py, double rx, double ry) {
  std::vector<Crossing> cs;
  for (int k = 0; k <= m.width; ++k)
    if (rx != 0) {
      const double t = (k - px) / rx;
      if (t > 0) cs.push_back({t, true});
    }
  for (int k = 0; k <= m.height; ++k)
    if (ry != 0) {
      const double t = (k - py) / ry;
      if (t > 0) cs.push_back({t, false});
    }
  std::stable_sort(cs.begin(), cs.end(), [](const Crossing& a, const Crossing& b) {
    return a.t < b.t || (a.t == b.t && a.x && !b.x);
  });
  int i = static_cast<int>(std::floor(px)), j = static_cast<int>(std::floor(py));
  std::vector<Hit> out;
  double best = -kInf;  // the highest slope of a nearer wall's top edge
  for (size_t k = 0; k < cs.size(); ++k) {
    const Crossing& c = cs[k];
    if (c.x) i += rx > 0 ? 1 : -1;
    else j += ry > 0 ? 1 : -1;
    if (!m.inside(i, j)) break;
    const Cell& cell = m.at(i, j);
    if (cell.kind != CellKind::kSolid) continue;
    const double top = (cell.height - 0.5) / c.t;
    const double u = c.x ? py + c.t * ry : px + c.t * rx;
    if (out.empty() || top > best) out.push_back({i, j, c.x ? Side::kX : Side::kY, c.t, u - std::floor(u)});
    // The block's top hides what is below both its edges: the near one and,
    // for a block below the eye, the far one where the ray leaves the cell.
    best = std::max(best, top);
    if (k + 1 < cs.size()) best = std::max(best, (cell.height - 0.5) / cs[k + 1].t);
  }
  return out;
}

TEST(MazeDda, MatchesBruteForceOnRandomMapsAndPoses) {
  std::mt19937_64 rng(20261223);
  std::uniform_real_distribution<double> unit(0, 1);
  int rays = 0, walls = 0, behind = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const int w = 5 + static_cast<int>(unit(rng) * 30), h = 5 + static_cast<int>(unit(rng) * 30);
    Map m;
    m.width = w;
    m.height = h;
    m.cells.resize(static_cast<size_t>(w * h));
    const double density = 0.05 + 0.4 * unit(rng);
    for (Cell& c : m.cells) {
      c.ceiling = 100;  // never closes the view: every visible wall is listed
      if (unit(rng) < density) {
        c.kind = CellKind::kSolid;
        c.height = static_cast<float>(0.1 + 2.5 * unit(rng));
      }
    }
    for (int pose = 0; pose < 100; ++pose) {
      double px, py;
      do {
        px = unit(rng) * w;
        py = unit(rng) * h;
      } while (m.at(static_cast<int>(px), static_cast<int>(py)).kind == CellKind::kSolid);
      const double a = unit(rng) * 2 * std::numbers::pi;
      double rx = std::cos(a), ry = std::sin(a);
      if (pose % 10 == 0) rx = 0;  // axis-aligned rays too
      if (pose % 10 == 1) ry = 0;
      if (rx == 0 && ry == 0) rx = 1;
      const std::vector<Hit> got = cast_ray(m, px, py, rx, ry, 0.5, -kInf, kInf);
      const std::vector<Hit> want = brute_force(m, px, py, rx, ry);
      ++rays;
      ASSERT_EQ(got.size(), want.size()) << "trial " << trial << " pose " << pose;
      for (size_t k = 0; k < got.size(); ++k) {
        SCOPED_TRACE(testing::Message() << "trial " << trial << " pose " << pose << " wall " << k);
        EXPECT_EQ(got[k].i, want[k].i);
        EXPECT_EQ(got[k].j, want[k].j);
        EXPECT_EQ(got[k].side, want[k].side);
        EXPECT_NEAR(got[k].distance, want[k].distance, 1e-12 * want[k].distance);
        EXPECT_NEAR(got[k].u, want[k].u, 1e-12);
      }
      walls += got.empty() ? 0 : 1;
      behind += got.size() > 1 ? static_cast<int>(got.size() - 1) : 0;
    }
  }
  EXPECT_EQ(rays, 4000);
  EXPECT_GT(walls, 2000);   // most rays meet a wall
  EXPECT_GT(behind, 500);  // and many see taller walls behind lower ones
}

TEST(MazeDda, CornerRaysStepInXFirst) {
  // From the centre of (1, 1) along the diagonal: the corner (2, 2) at t = 0.5.
  Map m = grid({"....", "....", "....", "...."});
  m.at(2, 1).kind = CellKind::kSolid;
  m.at(1, 2).kind = CellKind::kSolid;
  m.at(2, 2).kind = CellKind::kSolid;
  std::vector<Hit> h = cast_ray(m, 1.5, 1.5, 1, 1, 0.5, -1, 1);
  ASSERT_FALSE(h.empty());
  EXPECT_EQ(h[0].i, 2);  // x first: into (2, 1)
  EXPECT_EQ(h[0].j, 1);
  EXPECT_EQ(h[0].side, Side::kX);
  EXPECT_EQ(h[0].distance, 0.5);
  EXPECT_EQ(h[0].u, 0.0);
  // Without (2, 1): through it (zero length) into (2, 2), a y side at the same t.
  m.at(2, 1).kind = CellKind::kEmpty;
  h = cast_ray(m, 1.5, 1.5, 1, 1, 0.5, -1, 1);
  ASSERT_FALSE(h.empty());
  EXPECT_EQ(h[0].i, 2);
  EXPECT_EQ(h[0].j, 2);
  EXPECT_EQ(h[0].side, Side::kY);
  EXPECT_EQ(h[0].distance, 0.5);
  // No gap between diagonal neighbours: only (2, 2) solid still stops the ray there.
  m.at(1, 2).kind = CellKind::kEmpty;
  h = cast_ray(m, 1.5, 1.5, 1, 1, 0.5, -1, 1);
  ASSERT_FALSE(h.empty());
  EXPECT_EQ(h[0].i, 2);
  EXPECT_EQ(h[0].j, 2);
  EXPECT_EQ(h[0].side, Side::kY);
  // The other way: to the corner (1, 1), x first into (0, 1).
  Map n = grid({"....", "....", "....", "...."});
  n.at(0, 1).kind = CellKind::kSolid;
  n.at(0, 0).kind = CellKind::kSolid;
  h = cast_ray(n, 1.5, 1.5, -2, -2, 0.5, -1, 1);
  ASSERT_FALSE(h.empty());
  EXPECT_EQ(h[0].i, 0);
  EXPECT_EQ(h[0].j, 1);
  EXPECT_EQ(h[0].side, Side::kX);
  EXPECT_EQ(h[0].distance, 0.25);
  EXPECT_EQ(h[0].u, 0.0);
}

TEST(MazeDda, LeavingTheMapIsNoHit) {
  const Map m = grid({"...", "...", "..."});
  bool left = false;
  EXPECT_TRUE(cast_ray(m, 1.5, 1.5, 1, 0.3, 0.5, -1, 1, &left).empty());
  EXPECT_TRUE(left);
}

// ---- frames ------------------------------------------------------------

// The rows of column c whose depth is `t`.
std::pair<int, int> band(const Frame& f, int c, float t) {
  int first = -1, last = -1;
  for (int y = 0; y < f.height; ++y)
    if (f.depth[static_cast<size_t>(y * f.width + c)] == t) {
      if (first < 0) first = y;
      last = y;
    }
  return {first, last + 1};
}

TEST(MazeRender, AFacingWallIsABandOfConstantHeight) {
  // A wide room; the far wall x = 20 faces the camera. Its perpendicular
  // distance is the same in every column, so its band must be too (a
  // Euclidean distance would bow it: the fisheye).
  std::vector<std::string> rows(41, std::string(21, '.'));
  for (auto& r : rows) r[20] = '#';
  Map m = grid(rows);
  View v;
  v.x = 2.5;
  v.y = 20.5;
  v.heading = 0;
  v.hfov = 90;
  Frame f;
  render(m, v, 320, 200, f);
  const float t = static_cast<float>(20 - 2.5);
  const auto [y0, y1] = band(f, 0, t);
  // Analytic: rows whose centre slope (horizon - y - 0.5) / f lies in (-0.5/t, 0.5/t].
  const double focal = 160, horizon = 100;
  int want0 = 0, want1 = 0;
  for (int y = 0; y < 200; ++y) {
    const double s = (horizon - y - 0.5) / focal;
    if (s > -0.5 / 17.5 && s <= 0.5 / 17.5) {
      if (want1 == 0) want0 = y;
      want1 = y + 1;
    }
  }
  EXPECT_EQ(y0, want0);
  EXPECT_EQ(y1, want1);
  EXPECT_GT(y1 - y0, 5);
  for (int c = 0; c < 320; ++c) {
    const auto [a, b] = band(f, c, t);
    EXPECT_EQ(a, y0) << "column " << c;
    EXPECT_EQ(b, y1) << "column " << c;
  }
}

TEST(MazeRender, PixelsDoNotDependOnTheThreadCount) {
  const Map m = load_map(kExamples + "level.txt");
  View v;
  v.x = m.start.x;
  v.y = m.start.y;
  v.heading = m.start.heading;
  v.pitch = 10;
  Frame one, two;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    render(m, v, 333, 211, one);
  }
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
    render(m, v, 333, 211, two);
  }
  EXPECT_EQ(one.rgba, two.rgba);
  EXPECT_EQ(one.depth, two.depth);
  // Nor on whether the depth is kept (without it, only the sprites' columns fill it in).
  Frame bare;
  bare.keep_depth = false;
  render(m, v, 333, 211, bare);
  EXPECT_EQ(one.rgba, bare.rgba);
  EXPECT_TRUE(bare.depth.empty());
}

TEST(MazeRender, SpritesAreClippedByTheDepthBuffer) {
  // A barrel at (9.5, 6.3), seen past the corner of a block at (6, 5) that
  // hides part of it. Without the block, the barrel's pixels are known;
  // with it, each of them shows the barrel where the block is farther (or
  // absent) and the block where it is nearer.
  std::vector<std::string> rows(11, std::string(14, '.'));
  Map open_map = grid(rows);
  rows[5][6] = '#';
  Map walled = grid(rows);
  View v;
  v.x = 1.5;
  v.y = 5.5;
  v.heading = 0;
  const Sprite barrel{9.5, 6.3, 1, open_map.texture_index("barrel")};
  walled.texture_index("barrel");
  Frame open_plain, open_sprite, wall_plain, wall_sprite;
  render(open_map, v, 240, 160, open_plain);
  render(walled, v, 240, 160, wall_plain);
  open_map.sprites.push_back(barrel);
  walled.sprites.push_back(barrel);
  render(open_map, v, 240, 160, open_sprite);
  render(walled, v, 240, 160, wall_sprite);
  const float ty = 9.5f - 1.5f;  // the barrel's perpendicular distance
  size_t shown = 0, hidden = 0;
  for (size_t k = 0; k < open_plain.rgba.size(); ++k) {
    const bool barrel_pixel = open_sprite.rgba[k] != open_plain.rgba[k];
    if (!barrel_pixel) {
      EXPECT_EQ(wall_sprite.rgba[k], wall_plain.rgba[k]) << k;
      continue;
    }
    EXPECT_EQ(open_sprite.depth[k], ty);
    if (wall_plain.depth[k] < ty) {  // the block is nearer: it stays
      EXPECT_EQ(wall_sprite.rgba[k], wall_plain.rgba[k]) << k;
      EXPECT_EQ(wall_sprite.depth[k], wall_plain.depth[k]);
      ++hidden;
    } else {
      EXPECT_EQ(wall_sprite.rgba[k], open_sprite.rgba[k]) << k;
      EXPECT_EQ(wall_sprite.depth[k], ty);
      ++shown;
    }
  }
  EXPECT_GT(shown, 50u);
  EXPECT_GT(hidden, 50u);
  Frame bare;  // the same pixels when the frame keeps no depth
  bare.keep_depth = false;
  render(walled, v, 240, 160, bare);
  EXPECT_EQ(bare.rgba, wall_sprite.rgba);
}

TEST(MazeRender, FloorsAndCeilingsShowTheTexelOfTheirPoint) {
  // Floors and ceilings are cast row by row (fixed-point steps across the
  // row), per cell texture, with a raised floor cell painted per column.
  // Each pixel whose depth is that of a floor or ceiling plane at its row
  // must show the texel of the point it sees, computed here directly:
  // t = (z - eye) f / (horizon - y - 0.5), point = eye + t ray(c).
  // No fog, so a texel is shown unshaded.
  const Map m = parse_text_map(
      "##############\n#............#\n#..gg....r...#\n#..gg........#\n#.......gg...#\n#....r..gg...#\n"
      "#............#\n#...g....rr..#\n#............#\n##############\n---\nfog=0\n"
      ". floor_texture=checker ceiling_texture=plaster\n"
      "g empty floor_texture=grass ceiling_texture=wood\nr empty floor=0.25 floor_texture=stone\n",
      "floors.txt");
  std::mt19937_64 rng(1919);
  std::uniform_real_distribution<double> unit(0, 1);
  size_t checked[3] = {0, 0, 0};
  for (int pose = 0; pose < 12; ++pose) {
    View v;
    do {
      v.x = 1 + unit(rng) * 12;
      v.y = 1 + unit(rng) * 8;
    } while (m.at(static_cast<int>(v.x), static_cast<int>(v.y)).floor != 0);
    v.heading = unit(rng) * 360;
    v.pitch = pose % 3 == 0 ? 0 : -20 + 40 * unit(rng);
    const int w = 257, h = 160;
    Frame f;
    render(m, v, w, h, f);
    const double k = std::tan(v.hfov * std::numbers::pi / 360), focal = (w / 2.0) / k;
    const double horizon = h / 2.0 + focal * std::tan(v.pitch * std::numbers::pi / 180);
    for (int y = 0; y < h; ++y)
      for (int c = 0; c < w; ++c) {
        const size_t at = static_cast<size_t>(y * w + c);
        double rx, ry;
        column_ray(v, c, w, rx, ry);
        const double heights[3] = {0, 0.25, 1};
        for (int z = 0; z < 3; ++z) {
          const double t = (heights[z] - 0.5) * focal / (horizon - y - 0.5);
          if (!(t > 0) || std::abs(f.depth[at] - t) > 1e-5 * t) continue;
          const double px = v.x + t * rx, py = v.y + t * ry;
          const int i = static_cast<int>(std::floor(px)), j = static_cast<int>(std::floor(py));
          if (!m.inside(i, j)) continue;
          const Cell& cell = m.at(i, j);
          if ((z == 2 ? cell.ceiling : cell.floor) != heights[z] || cell.kind != CellKind::kEmpty) continue;
          const double u = (px - i) * 64, w64 = (py - j) * 64;
          // Away from texel edges, where the rounding of either formula may pick the neighbour.
          if (std::abs(u - std::round(u)) < 1e-3 || std::abs(w64 - std::round(w64)) < 1e-3) continue;
          const Texture& tex = m.textures[static_cast<size_t>(z == 2 ? cell.ceiling_texture : cell.floor_texture)];
          const uint32_t want = tex.at(static_cast<int>(u), static_cast<int>(w64)) | 0xff000000u;
          ASSERT_EQ(f.rgba[at], want) << "pose " << pose << " pixel " << c << "," << y << " surface " << z;
          ++checked[z];
        }
      }
  }
  EXPECT_GT(checked[0], 50000u);  // the reference floor, row by row
  EXPECT_GT(checked[1], 200u);    // the raised cells, per column
  EXPECT_GT(checked[2], 50000u);  // the ceiling, row by row
}

TEST(MazeRender, DepthAlongThePixelsRay) {
  // Straight ahead at the centre of a frame with an even size: the pixel
  // just right of and below the centre looks along dir + plane/W, down 0.5/f.
  std::vector<std::string> rows(9, std::string(12, '.'));
  for (auto& r : rows) r[10] = '#';
  Map m = grid(rows);
  View v;
  v.x = 2.5;
  v.y = 4.5;
  v.heading = 0;
  Frame f;
  render(m, v, 200, 100, f);
  const std::vector<float> d = ray_depth(f, v);
  const double k = std::tan(33 * std::numbers::pi / 180), focal = 100 / k;
  const double cx = 2 * 100.5 / 200 - 1, s = -0.5 / focal;
  const double t = 10 - 2.5;
  EXPECT_NEAR(d[50 * 200 + 100], t * std::sqrt(1 + cx * k * cx * k + s * s), 1e-4);
  // Perpendicular in the frame itself.
  EXPECT_EQ(f.depth[50 * 200 + 100], static_cast<float>(t));
}

TEST(MazeRender, LowWallsShowTheWallsBehindThem) {
  // A half-high wall at x = 4, a full one at x = 8: the column's list has
  // both; the picture shows the far wall above the near one.
  std::vector<std::string> rows(7, std::string(10, '.'));
  for (auto& r : rows) r[8] = '#';
  Map m = grid(rows);
  Cell& low = m.at(4, 3);
  low.kind = CellKind::kSolid;
  low.height = 0.3f;
  View v;
  v.x = 1.5;
  v.y = 3.5;
  v.heading = 0;
  const std::vector<ColumnHits> cols = cast_columns(m, v, 64, 48);
  const ColumnHits& mid = cols[32];
  ASSERT_TRUE(mid.hit);
  EXPECT_EQ(mid.first.i, 4);
  EXPECT_DOUBLE_EQ(mid.first.distance, 2.5);
  ASSERT_EQ(mid.behind.size(), 1u);
  EXPECT_EQ(mid.behind[0].i, 8);
  EXPECT_DOUBLE_EQ(mid.behind[0].distance, 6.5);
  Frame f;
  render(m, v, 64, 48, f);
  bool near = false, far = false;
  for (int y = 0; y < 48; ++y) {
    near = near || f.depth[static_cast<size_t>(y * 64 + 32)] == 2.5f;
    far = far || f.depth[static_cast<size_t>(y * 64 + 32)] == 6.5f;
  }
  EXPECT_TRUE(near);
  EXPECT_TRUE(far);
}

// ---- doors ------------------------------------------------------------

TEST(MazeDoor, ClosedOpenAndHalfOpen) {
  // A corridor along x with a door in (4, 2) between walls above and below:
  // its panel lies on x = 4.5.
  Map m = parse_text_map("#########\n#########\n#...D...#\n#########\n#########\n---\nD door\n", "door.txt");
  const Cell& door = m.at(4, 2);
  ASSERT_EQ(door.kind, CellKind::kDoor);
  EXPECT_TRUE(door.door_along_y);
  EXPECT_TRUE(blocks(m, 4, 2));
  std::vector<Hit> h = cast_ray(m, 1.5, 2.25, 1, 0, 0.5, -1, 1);
  ASSERT_FALSE(h.empty());
  EXPECT_EQ(h[0].side, Side::kDoor);
  EXPECT_EQ(h[0].i, 4);
  EXPECT_EQ(h[0].distance, 3.0);  // inset half a cell
  EXPECT_EQ(h[0].u, 0.25);
  // Half open: the panel has slid to cover u in [0.5, 1).
  m.at(4, 2).open = 0.5f;
  h = cast_ray(m, 1.5, 2.25, 1, 0, 0.5, -1, 1);
  ASSERT_FALSE(h.empty());
  EXPECT_EQ(h[0].i, 8);  // through the gap to the end wall
  h = cast_ray(m, 1.5, 2.75, 1, 0, 0.5, -1, 1);
  ASSERT_FALSE(h.empty());
  EXPECT_EQ(h[0].i, 4);
  EXPECT_TRUE(blocks(m, 4, 2));
  m.at(4, 2).open = 1;
  EXPECT_FALSE(blocks(m, 4, 2));
  h = cast_ray(m, 1.5, 2.75, 1, 0, 0.5, -1, 1);
  ASSERT_FALSE(h.empty());
  EXPECT_EQ(h[0].i, 8);
  EXPECT_EQ(h[0].distance, 8 - 1.5);
}

TEST(MazeWalls, ThinAndDiagonalWalls) {
  Map m = parse_text_map("#######\n#.....#\n#.T.\\.#\n#.....#\n#######\n---\nT thin=e\n\\ diagonal=\\\n", "thin.txt");
  // A thin wall on the east edge of (2, 2): x = 3, seen from both sides.
  std::vector<Hit> h = cast_ray(m, 1.5, 2.5, 1, 0, 0.5, -1, 1);
  ASSERT_FALSE(h.empty());
  EXPECT_EQ(h[0].side, Side::kThin);
  EXPECT_EQ(h[0].i, 2);
  EXPECT_EQ(h[0].distance, 1.5);
  h = cast_ray(m, 3.5, 2.25, -1, 0, 0.5, -1, 1);
  ASSERT_FALSE(h.empty());
  EXPECT_EQ(h[0].side, Side::kThin);
  EXPECT_EQ(h[0].distance, 0.5);
  EXPECT_EQ(h[0].u, 0.25);
  // The diagonal '\' of (4, 2) joins (4, 2) and (5, 3): from (4.5, 1.5) down, it is met at y = 2.5.
  h = cast_ray(m, 4.5, 1.5, 0, 1, 0.5, -1, 1);
  ASSERT_FALSE(h.empty());
  EXPECT_EQ(h[0].side, Side::kDiagonal);
  EXPECT_EQ(h[0].i, 4);
  EXPECT_EQ(h[0].j, 2);
  EXPECT_DOUBLE_EQ(h[0].distance, 1.0);
  EXPECT_DOUBLE_EQ(h[0].u, 0.5);
}

// ---- collision --------------------------------------------------------

TEST(MazeCollision, ThePlayerNeverEntersAWall) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(0, 1);
  int moved = 0;
  for (int trial = 0; trial < 30; ++trial) {
    const int w = 6 + trial % 10, h = 6 + trial % 7;
    Map m;
    m.width = w;
    m.height = h;
    m.cells.resize(static_cast<size_t>(w * h));
    for (int j = 0; j < h; ++j)
      for (int i = 0; i < w; ++i)
        if (i == 0 || j == 0 || i == w - 1 || j == h - 1 || unit(rng) < 0.25) m.at(i, j).kind = CellKind::kSolid;
    int si = 1, sj = 1;
    m.at(si, sj).kind = CellKind::kEmpty;
    const double r = 0.1 + 0.3 * unit(rng);
    double x = si + 0.5, y = sj + 0.5;
    for (int step = 0; step < 500; ++step) {
      const double a = unit(rng) * 2 * std::numbers::pi;
      const double len = step % 50 == 0 ? 20 * unit(rng) : 0.5 * unit(rng);  // some far jumps
      const double ox = x, oy = y;
      move_player(m, x, y, len * std::cos(a), len * std::sin(a), r);
      moved += (x != ox || y != oy);
      for (int j = 0; j < h; ++j)
        for (int i = 0; i < w; ++i)
          if (blocks(m, i, j)) {
            ASSERT_FALSE(x - r < i + 1 && x + r > i && y - r < j + 1 && y + r > j)
                << "trial " << trial << " step " << step << ": at " << x << "," << y << " inside cell " << i << ","
                << j;
          }
    }
  }
  EXPECT_GT(moved, 5000);
}

// The segment (ax, ay)-(bx, by) meets the open square |x - cx| < h, |y - cy| < h
// (Liang and Barsky's clipping of the segment's parameter to the square).
bool segment_meets_square(double ax, double ay, double bx, double by, double cx, double cy, double h) {
  double t0 = 0, t1 = 1;
  const double d[2] = {bx - ax, by - ay}, lo[2] = {cx - h - ax, cy - h - ay}, hi[2] = {cx + h - ax, cy + h - ay};
  for (int k = 0; k < 2; ++k) {
    if (d[k] == 0) {
      if (!(lo[k] < 0 && 0 < hi[k])) return false;
      continue;
    }
    double a = lo[k] / d[k], b = hi[k] / d[k];
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
  }
  return t0 < t1;
}

// Whether the segments p0-p1 and q0-q1 cross (proper intersection or touching).
bool segments_cross(double p0x, double p0y, double p1x, double p1y, double q0x, double q0y, double q1x, double q1y) {
  const auto orient = [](double ax, double ay, double bx, double by, double cx, double cy) {
    const double v = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax);
    return v > 0 ? 1 : (v < 0 ? -1 : 0);
  };
  const int a = orient(p0x, p0y, p1x, p1y, q0x, q0y), b = orient(p0x, p0y, p1x, p1y, q1x, q1y);
  const int c = orient(q0x, q0y, q1x, q1y, p0x, p0y), d = orient(q0x, q0y, q1x, q1y, p1x, p1y);
  return a * b < 0 && c * d < 0;
}

TEST(MazeCollision, ThinAndDiagonalWallsBlockTheirSegmentOnly) {
  // Random maps of solid blocks, thin walls on random edges and diagonal
  // walls; random moves. The body never overlaps a wall segment (checked
  // by clipping, not by the mover's interval), its centre never crosses
  // one (no tunnelling through a thin wall on a long move), and it does
  // walk into the free part of thin and diagonal cells.
  std::mt19937_64 rng(19);
  std::uniform_real_distribution<double> unit(0, 1);
  int in_partial_cells = 0, moved = 0;
  for (int trial = 0; trial < 30; ++trial) {
    const int w = 6 + trial % 9, h = 6 + trial % 5;
    Map m;
    m.width = w;
    m.height = h;
    m.cells.resize(static_cast<size_t>(w * h));
    for (int j = 0; j < h; ++j)
      for (int i = 0; i < w; ++i) {
        Cell& c = m.at(i, j);
        const double u = unit(rng);
        if (i == 0 || j == 0 || i == w - 1 || j == h - 1 || u < 0.1) {
          c.kind = CellKind::kSolid;
        } else if (u < 0.35) {
          c.kind = CellKind::kThin;
          c.edge = static_cast<Edge>(static_cast<int>(unit(rng) * 4) & 3);
        } else if (u < 0.55) {
          c.kind = CellKind::kDiagonal;
          c.slash = unit(rng) < 0.5;
        }
      }
    m.at(1, 1) = Cell{};
    std::vector<std::array<double, 4>> segments;
    for (int j = 0; j < h; ++j)
      for (int i = 0; i < w; ++i) {
        double ax, ay, bx, by;
        if (wall_segment(m, i, j, ax, ay, bx, by)) segments.push_back({ax, ay, bx, by});
      }
    const double r = 0.1 + 0.25 * unit(rng);
    double x = 1.5, y = 1.5;
    for (int step = 0; step < 500; ++step) {
      const double a = unit(rng) * 2 * std::numbers::pi;
      const double len = step % 50 == 0 ? 20 * unit(rng) : 0.5 * unit(rng);
      const double ox = x, oy = y;
      move_player(m, x, y, len * std::cos(a), len * std::sin(a), r);
      moved += (x != ox || y != oy);
      SCOPED_TRACE(testing::Message() << "trial " << trial << " step " << step << ": " << ox << "," << oy << " -> "
                                      << x << "," << y << " r " << r);
      for (const auto& sg : segments) {
        ASSERT_FALSE(segment_meets_square(sg[0], sg[1], sg[2], sg[3], x, y, r - 1e-12))
            << "overlaps the wall " << sg[0] << "," << sg[1] << " - " << sg[2] << "," << sg[3];
        // The centre moved along x, then along y.
        ASSERT_FALSE(segments_cross(ox, oy, x, oy, sg[0], sg[1], sg[2], sg[3]));
        ASSERT_FALSE(segments_cross(x, oy, x, y, sg[0], sg[1], sg[2], sg[3]));
      }
      for (int j = 0; j < h; ++j)
        for (int i = 0; i < w; ++i)
          if (blocks(m, i, j)) {
            ASSERT_FALSE(x - r < i + 1 && x + r > i && y - r < j + 1 && y + r > j) << "inside cell " << i << "," << j;
          }
      const CellKind k = m.at(static_cast<int>(std::floor(x)), static_cast<int>(std::floor(y))).kind;
      in_partial_cells += k == CellKind::kThin || k == CellKind::kDiagonal;
    }
  }
  EXPECT_GT(moved, 5000);
  EXPECT_GT(in_partial_cells, 1000);  // the free parts of those cells are walkable
}

TEST(MazeCollision, StopsAtTheSegmentNotTheCell) {
  // A '\' wall in (1, 1) from (1, 1) to (2, 2); a body of half-side 0.2 at
  // y = 1.5 meets it where the segment passes y in (1.3, 1.7): centres x in
  // (1.1, 1.9). From the left it stops at 1.1, inside the cell's free half.
  Map m = grid({"...", "...", "..."});
  m.at(1, 1).kind = CellKind::kDiagonal;
  m.at(1, 1).slash = false;
  double x = 0.5, y = 1.5;
  move_player(m, x, y, 1.0, 0, 0.2);
  EXPECT_NEAR(x, 1.1, 1e-8);
  EXPECT_LT(x, 1.1);
  // From the right it stops at 1.9.
  x = 2.5;
  move_player(m, x, y, -1.0, 0, 0.2);
  EXPECT_NEAR(x, 1.9, 1e-8);
  EXPECT_GT(x, 1.9);
  // Along the wall, beside it, nothing stops the body.
  x = 1.8;
  y = 1.1;
  move_player(m, x, y, 0.05, 0, 0.1);
  EXPECT_DOUBLE_EQ(x, 1.85);
  // A thin wall on the west edge of (1, 1): from the east the body enters the cell up to x = 1.2.
  m.at(1, 1).kind = CellKind::kThin;
  m.at(1, 1).edge = Edge::kWest;
  x = 2.5;
  y = 1.5;
  move_player(m, x, y, -2.0, 0, 0.2);
  EXPECT_NEAR(x, 1.2, 1e-8);
  EXPECT_GT(x, 1.2);
  x = 0.5;
  move_player(m, x, y, 2.0, 0, 0.2);
  EXPECT_NEAR(x, 0.8, 1e-8);
  // Past the wall's end (y = 2.3, the body clear of y <= 2) it goes on.
  y = 2.3;
  x = 0.5;
  move_player(m, x, y, 1.0, 0, 0.2);
  EXPECT_DOUBLE_EQ(x, 1.5);
}

TEST(MazeCollision, SlidesAlongAWall) {
  Map m = grid({"#####", "#...#", "#...#", "#####"});
  m.at(0, 0).kind = CellKind::kSolid;
  double x = 1.5, y = 1.5;
  // Into the top wall at 45 degrees: y stops at the wall, x goes on.
  move_player(m, x, y, 0.5, -0.5, 0.25);
  EXPECT_DOUBLE_EQ(x, 2.0);
  EXPECT_LE(y - 0.25, 1.0 + 1e-15);
  EXPECT_GE(y - 0.25, 1.0 - 1e-12);
}

// ---- Tiled ------------------------------------------------------------

TEST(MazeTiled, TheTiledLevelRendersTheSameFramesAsTheTextLevel) {
  const Map text = load_map(kExamples + "level.txt");
  const Map tiled = load_map(kExamples + "level.tmj");
  ASSERT_EQ(text.width, tiled.width);
  ASSERT_EQ(text.height, tiled.height);
  EXPECT_EQ(text.sprites.size(), tiled.sprites.size());
  EXPECT_EQ(text.start.x, tiled.start.x);
  EXPECT_EQ(text.start.heading, tiled.start.heading);
  const View views[] = {{text.start.x, text.start.y, text.start.heading, 66, 0},
                        {11.5, 5.5, 0, 66, 20},
                        {5.5, 7.5, 0, 80, -10},
                        {3.5, 7.5, 200, 66, 0},
                        {12.5, 12.5, 180, 66, 5}};
  for (const View& v : views) {
    Frame a, b;
    render(text, v, 160, 100, a);
    render(tiled, v, 160, 100, b);
    EXPECT_EQ(a.rgba, b.rgba) << v.x << "," << v.y;
    EXPECT_EQ(a.depth, b.depth);
  }
}

std::string write_file(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

// A 3x3 map: walls around one open cell, from an atlas tileset image.
std::string small_tmj(const std::string& data_fields) {
  return R"({"type":"map","orientation":"orthogonal","infinite":false,"width":3,"height":3,
    "tilewidth":32,"tileheight":32,
    "tilesets":[{"firstgid":1,"name":"t","tilewidth":64,"tileheight":64,"tilecount":2,"columns":2,
                 "tiles":[{"id":0,"properties":[{"name":"texture","type":"string","value":"brick"}]},
                          {"id":1,"properties":[{"name":"texture","type":"string","value":"stone"}]}]}],
    "layers":[{"type":"tilelayer","name":"walls","width":3,"height":3,)" +
         data_fields + R"(}]})";
}

TEST(MazeTiled, CsvAndBase64WithFlipBitsGiveTheSameMap) {
  // gids: 1 = brick, 2 = stone; the centre empty; flip bits on two cells.
  const uint32_t gids[9] = {1, 2 | 0x80000000u, 1, 2, 0, 1 | 0x20000000u, 1, 1, 2 | 0x10000000u};
  std::string csv = "\"data\":[";
  std::string raw;
  for (int k = 0; k < 9; ++k) {
    csv += std::to_string(gids[k]) + (k < 8 ? "," : "]");
    for (int b = 0; b < 4; ++b) raw.push_back(static_cast<char>(gids[k] >> (8 * b) & 0xff));
  }
  static const char* kB64 = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string b64;
  for (size_t k = 0; k < raw.size(); k += 3) {
    uint32_t v = static_cast<uint8_t>(raw[k]) << 16;
    if (k + 1 < raw.size()) v |= static_cast<uint8_t>(raw[k + 1]) << 8;
    if (k + 2 < raw.size()) v |= static_cast<uint8_t>(raw[k + 2]);
    b64 += kB64[v >> 18 & 63];
    b64 += kB64[v >> 12 & 63];
    b64 += k + 1 < raw.size() ? kB64[v >> 6 & 63] : '=';
    b64 += k + 2 < raw.size() ? kB64[v & 63] : '=';
  }
  const Map a = load_map(write_file("csv.tmj", small_tmj(csv)));
  const Map b = load_map(write_file("b64.tmj", small_tmj("\"encoding\":\"base64\",\"data\":\"" + b64 + "\"")));
  for (const Map* m : {&a, &b}) {
    EXPECT_EQ(m->at(1, 1).kind, CellKind::kEmpty);
    EXPECT_EQ(m->at(0, 0).kind, CellKind::kSolid);
    EXPECT_EQ(m->textures[static_cast<size_t>(m->at(1, 0).wall_texture)].name, "stone (flipped h)");
    EXPECT_EQ(m->textures[static_cast<size_t>(m->at(2, 1).wall_texture)].name, "brick (flipped d)");
    EXPECT_EQ(m->start.x, 1.5);
  }
  View v{1.5, 1.5, 30, 66, 0};
  Frame fa, fb;
  render(a, v, 40, 30, fa);
  render(b, v, 40, 30, fb);
  EXPECT_EQ(fa.rgba, fb.rgba);
}

TEST(MazeTiled, FlipBitsFlipTheTilesImage) {
  // A 4 x 2 tile of distinct texels, placed with each of the eight
  // combinations of Tiled's flip bits. Each cell's texture must be the
  // image transformed step by step as Tiled documents it: the diagonal flip
  // (x and y swapped) first, then the horizontal, then the vertical one.
  constexpr int kW = 4, kH = 2;
  std::vector<uint8_t> px(kW * kH * 4);
  using Image = std::vector<std::vector<uint32_t>>;  // [y][x]
  Image image(kH, std::vector<uint32_t>(kW));
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const uint32_t c = 0xff000000u | static_cast<uint32_t>(40 * x + 1) | static_cast<uint32_t>(90 * y + 7) << 8;
      image[static_cast<size_t>(y)][static_cast<size_t>(x)] = c;
      for (int b = 0; b < 4; ++b) px[static_cast<size_t>((y * kW + x) * 4 + b)] = static_cast<uint8_t>(c >> (8 * b));
    }
  write_png8(::testing::TempDir() + "flip_tile.png", kW, kH, 4, px.data());
  const uint32_t flags[8] = {0,           0x80000000u, 0x40000000u, 0xC0000000u,
                             0x20000000u, 0xA0000000u, 0x60000000u, 0xE0000000u};
  std::string data;
  for (int k = 0, f = 0; k < 9; ++k) {
    const uint32_t gid = k == 4 ? 0 : (1u | flags[f++]);
    data += std::to_string(gid) + (k < 8 ? "," : "");
  }
  const Map m = load_map(write_file(
      "flips.tmj", R"({"width":3,"height":3,"tilewidth":16,"tileheight":16,"tilesets":[
        {"firstgid":1,"name":"f","tilewidth":4,"tileheight":2,"tilecount":1,"columns":1,
         "image":"flip_tile.png","imagewidth":4,"imageheight":2}],
        "layers":[{"type":"tilelayer","name":"walls","width":3,"height":3,"data":[)" +
                       data + "]}]}"));
  for (int f = 0; f < 8; ++f) {
    Image want = image;
    if (flags[f] & 0x20000000u) {  // transpose
      Image t(want[0].size(), std::vector<uint32_t>(want.size()));
      for (size_t y = 0; y < want.size(); ++y)
        for (size_t x = 0; x < want[0].size(); ++x) t[x][y] = want[y][x];
      want = t;
    }
    if (flags[f] & 0x80000000u)
      for (auto& row : want) std::reverse(row.begin(), row.end());
    if (flags[f] & 0x40000000u) std::reverse(want.begin(), want.end());
    const int cell = f < 4 ? f : f + 1;
    const Texture& got = m.textures[static_cast<size_t>(m.at(cell % 3, cell / 3).wall_texture)];
    SCOPED_TRACE(testing::Message() << "flags " << std::hex << flags[f] << " " << got.name);
    ASSERT_EQ(got.height, static_cast<int>(want.size()));
    ASSERT_EQ(got.width, static_cast<int>(want[0].size()));
    for (int y = 0; y < got.height; ++y)
      for (int x = 0; x < got.width; ++x)
        EXPECT_EQ(got.at(x, y), want[static_cast<size_t>(y)][static_cast<size_t>(x)]) << x << "," << y;
  }
  // Horizontal and vertical together are a half turn; diagonal and horizontal a quarter turn clockwise.
  const Texture& half = m.textures[static_cast<size_t>(m.at(0, 1).wall_texture)];  // flags[3]
  EXPECT_EQ(half.at(0, 0), image[kH - 1][kW - 1]);
  const Texture& quarter = m.textures[static_cast<size_t>(m.at(0, 2).wall_texture)];  // flags[5]
  EXPECT_EQ(quarter.at(kH - 1, 0), image[0][0]);  // the top-left texel goes to the top right
}

TEST(MazeTiled, AtlasTilesetsAreCutIntoTiles) {
  // brick and stone side by side in one image, with a margin of 2 and a
  // spacing of 4, as an embedded tileset and as an external .tsx.
  const Texture brick = builtin_texture("brick"), stone = builtin_texture("stone");
  const int w = 2 + 64 + 4 + 64 + 2, h = 2 + 64 + 2;
  std::vector<uint8_t> px(static_cast<size_t>(w * h * 4), 0);
  for (int k = 0; k < 2; ++k) {
    const Texture& t = k == 0 ? brick : stone;
    for (int v = 0; v < 64; ++v)
      for (int u = 0; u < 64; ++u) {
        const uint32_t c = t.at(u, v);
        uint8_t* p = px.data() + static_cast<size_t>(((2 + v) * w + 2 + k * 68 + u) * 4);
        for (int b = 0; b < 4; ++b) p[b] = static_cast<uint8_t>(c >> (8 * b) & 0xff);
      }
  }
  write_png8(::testing::TempDir() + "atlas.png", w, h, 4, px.data());
  write_file("atlas.tsx",
             "<?xml version=\"1.0\"?>\n<tileset name=\"a\" tilewidth=\"64\" tileheight=\"64\" tilecount=\"2\" "
             "columns=\"2\" margin=\"2\" spacing=\"4\">\n <image source=\"atlas.png\" width=\"138\" height=\"68\"/>\n"
             " <tile id=\"1\"><properties><property name=\"height\" type=\"float\" value=\"0.5\"/></properties></tile>\n"
             "</tileset>\n");
  const std::string layer = R"("layers":[{"type":"tilelayer","name":"walls","width":3,"height":3,
      "data":[1,1,1,2,0,2,1,1,1]}]})";
  const std::string head = R"({"width":3,"height":3,"tilewidth":16,"tileheight":16,"tilesets":[)";
  const Map embedded = load_map(write_file(
      "atlas_embedded.tmj",
      head + R"({"firstgid":1,"name":"a","tilewidth":64,"tileheight":64,"tilecount":2,"columns":2,"margin":2,
        "spacing":4,"image":"atlas.png","imagewidth":138,"imageheight":68,
        "tiles":[{"id":1,"properties":[{"name":"height","type":"float","value":0.5}]}]}],)" +
          layer));
  const Map external = load_map(write_file("atlas_external.tmj", head + R"({"firstgid":1,"source":"atlas.tsx"}],)" + layer));
  for (const Map* m : {&embedded, &external}) {
    EXPECT_EQ(m->textures[static_cast<size_t>(m->at(0, 0).wall_texture)].texels, brick.texels);
    EXPECT_EQ(m->textures[static_cast<size_t>(m->at(0, 1).wall_texture)].texels, stone.texels);
    EXPECT_FLOAT_EQ(m->at(0, 1).height, 0.5f);
    EXPECT_FLOAT_EQ(m->at(0, 0).height, 1.0f);
  }
}

void expect_error(const std::string& path, const std::string& where, const std::string& what) {
  try {
    load_map(path);
    ADD_FAILURE() << path << " loaded; expected an error at " << where;
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(where), std::string::npos) << m;
    EXPECT_NE(m.find(what), std::string::npos) << m;
  }
}

TEST(MazeErrors, MalformedTextMapsNameTheLineAndColumn) {
  struct Case {
    const char* text;
    const char* where;
    const char* what;
  };
  const Case cases[] = {
      {"###\n#.#\n###\n---\n# hieght=2\n", ":5:3:", "unknown key 'hieght'"},
      {"###\n#.#\n###\n---\n# height=tall\n", ":5:3:", "expected a number"},
      {"###\n#.#\n###\n---\n# height=-1\n", ":5:3:", "height"},
      {"###\n#.#\n###\n---\nstart=0.5,0.5,0\n", ":5:1:", "inside a wall"},
      {"###\n#.#\n###\n---\nstart=9,1.5,0\n", ":5:1:", "outside"},
      {"###\n#.#\n###\n---\nstart=1,2\n", ":5:1:", "expected 3 comma-separated numbers"},
      {"###\n#.#\n###\n---\n# texture=nosuch\n", ":5:3:", "unknown texture 'nosuch'"},
      {"###\n#.#\n###\n---\n# texture=missing.png\n", ":5:3:", "texture missing.png: "},
      {"###\n#.#\n###\n---\nX door\nX empty\n", ":6:1:", "described already on line 5"},
      {"###\n#.#\n###\n---\nX thin=up\n", ":5:3:", "expected n, s, e or w"},
      {"###\n#\x01#\n###\n", ":2:2:", "printable"},
      {"\n\n", ":1:1:", "no rows"},
      {"###\n###\n", "", "no open cell"},
      {"#X#\n#.#\n---\nX empty floor=2\n", ":1:2:", "the ceiling (1) must be above the floor (2)"},
      {"###\n#.#\n###\n---\nwhatever=1\n", ":5:1:", "unknown setting 'whatever'"},
  };
  int k = 0;
  for (const Case& c : cases) {
    const std::string path = write_file("bad" + std::to_string(k++) + ".txt", c.text);
    SCOPED_TRACE(c.text);
    expect_error(path, path + std::string(c.where), c.what);
  }
}

TEST(MazeErrors, MalformedTiledMapsNameTheJsonPath) {
  const std::string good_data = "\"data\":[1,1,1,1,0,1,1,1,1]";
  struct Case {
    std::string text, where, what;
  };
  const std::vector<Case> cases = {
      {"{\"width\": 3,\n \"height\": }", ":2:12:", "invalid JSON"},
      {small_tmj("\"data\":[1,1,1,1,0,1,1,1]"), "layers[0].data", "expected 9 tile ids"},
      {small_tmj("\"data\":[1,1,1,1,0,1,1,1,7]"), "layers[0].data[8]", "tile id 7 is past the end"},
      {small_tmj("\"data\":[1,1,1,1,0,1,1,1,-1]"), "layers[0].data[8]", "unsigned"},
      {small_tmj("\"encoding\":\"base64\",\"compression\":\"zstd\",\"data\":\"AAAA\""), "layers[0].compression",
       "zstd"},
      {small_tmj("\"encoding\":\"base64\",\"compression\":\"zlib\",\"data\":\"AAAA\""), "layers[0].data",
       "corrupt or truncated zlib"},
      {small_tmj("\"encoding\":\"base64\",\"data\":\"AA*A\""), "layers[0].data", "invalid base64"},
      {small_tmj("\"encoding\":\"xml\",\"data\":\"\""), "layers[0].encoding", "expected csv or base64"},
      {R"({"infinite":true,"width":3,"height":3,"tilewidth":8,"tileheight":8,"tilesets":[],"layers":[]})",
       "infinite", "not supported"},
      {R"({"width":3,"height":3,"tilewidth":8,"tileheight":8,"tilesets":[],"layers":[]})", "layers",
       "no tile layer named \"walls\""},
      {R"({"width":0,"height":3,"tilewidth":8,"tileheight":8,"tilesets":[],"layers":[]})", "width",
       "expected an integer from 1 to 4096"},
      {R"({"width":3,"height":3,"tilewidth":8,"tileheight":8,"tilesets":[{"firstgid":1,"source":"nope.tsx"}],
          "layers":[]})",
       "nope.tsx", "cannot read"},
  };
  int k = 0;
  for (const Case& c : cases) {
    const std::string path = write_file("bad" + std::to_string(k++) + ".tmj", c.text);
    SCOPED_TRACE(c.text);
    expect_error(path, c.where, c.what);
  }
  // A malformed .tsx: its line.
  write_file("bad.tsx", "<?xml version=\"1.0\"?>\n<tileset tilewidth=\"8\" tileheight=\"8\">\n<tile id=\"0\">\n</tileset>\n");
  const std::string tmj = write_file(
      "badtsx.tmj", R"({"width":3,"height":3,"tilewidth":8,"tileheight":8,"tilesets":[{"firstgid":1,"source":"bad.tsx"}],
          "layers":[{"type":"tilelayer","name":"walls",)" + good_data + "}]}");
  expect_error(tmj, "bad.tsx:", "invalid XML");
}

TEST(MazeTextMap, LegendAndPaddingAndLineEndings) {
  // A BOM, CRLF, a short row padded with empty cells, heights and sprites.
  const Map m = parse_text_map("\xEF\xBB\xBF#####\r\n#.b\r\n#..L#\r\n#####\r\n---\r\nL height=0.5 texture=metal\r\n"
                               "b sprite=barrel sprite_size=0.5\r\nstart=1.5,2.5,90\r\n",
                               "m.txt");
  EXPECT_EQ(m.width, 5);
  EXPECT_EQ(m.height, 4);
  EXPECT_EQ(m.at(3, 1).kind, CellKind::kEmpty);  // padded
  EXPECT_EQ(m.at(4, 1).kind, CellKind::kEmpty);
  EXPECT_EQ(m.at(3, 2).kind, CellKind::kSolid);
  EXPECT_FLOAT_EQ(m.at(3, 2).height, 0.5f);
  EXPECT_EQ(m.textures[static_cast<size_t>(m.at(3, 2).wall_texture)].name, "metal");
  ASSERT_EQ(m.sprites.size(), 1u);
  EXPECT_EQ(m.sprites[0].x, 2.5);
  EXPECT_EQ(m.sprites[0].y, 1.5);
  EXPECT_EQ(m.sprites[0].size, 0.5);
  EXPECT_EQ(m.start.heading, 90);
}

}  // namespace
}  // namespace raycast::maze
