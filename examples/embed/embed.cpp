// A program embedding raycast: load a scene from a string, cast a few rays.
// Build it against an installed raycast with find_package(raycast) and
// target_link_libraries(... raycast::raycast); see examples/embed/CMakeLists.txt.
#include <cstdio>
#include <raycast/scene.hpp>
#include <vector>

int main() {
  const raycast::Scene scene = raycast::Scene::from_string(R"(
    difference() {
      cube(10, center = true);
      cylinder(r = 3, h = 20, center = true);
    }
  )");
  // One ray along x through the middle: it crosses the wall, the hole, the wall.
  const raycast::Ray ray{{-20, 0, 0}, {1, 0, 0}};
  for (const raycast::Segment& s : scene.segments(ray))
    std::printf("inside from x = %g to x = %g (%s, then %s)\n", s.in.point.x, s.out.point.x,
                scene.face_name(s.in.primitive, s.in.face).c_str(),
                scene.face_name(s.out.primitive, s.out.face).c_str());
  // A batch of parallel rays, threaded: the first hit of each.
  std::vector<raycast::Ray> rays;
  for (int i = 0; i <= 10; ++i) rays.push_back({{-5.0 + i, 0, 20}, {0, 0, -1}});
  std::vector<raycast::Hit> hits(rays.size());
  scene.first_hits(rays, hits);
  for (size_t i = 0; i < rays.size(); ++i)
    std::printf("x = %4.1f: %s\n", rays[i].origin.x,
                hits[i].hit ? std::to_string(hits[i].surface.point.z).c_str() : "miss");
  return 0;
}
