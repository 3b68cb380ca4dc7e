// The C++ API's answer for the Python tests: loads a scene (argv[1]), reads
// rays "ox oy oz dx dy dz" from standard input, one per line, and prints
// each ray's segments from Scene::segments(const Ray&) — the one-ray call,
// not the batch the Python module uses — as one line per ray:
//   COUNT then per segment t_in t_out in_primitive in_face out_primitive out_face material
// Numbers in the shortest form that reads back to the same double.
#include <fmt/format.h>

#include <cstdio>
#include <iostream>
#include <raycast/scene.hpp>

int main(int argc, char** argv) {
  if (argc != 2) {
    fmt::print(stderr, "usage: raycast_segments_dump SCENE < rays\n");
    return 2;
  }
  try {
    const raycast::Scene scene = raycast::Scene::load_file(argv[1]);
    raycast::Ray ray;
    while (std::cin >> ray.origin.x >> ray.origin.y >> ray.origin.z >> ray.dir.x >> ray.dir.y >> ray.dir.z) {
      const std::vector<raycast::Segment> segs = scene.segments(ray);
      std::string line = fmt::format("{}", segs.size());
      for (const raycast::Segment& s : segs)
        line += fmt::format(" {} {} {} {} {} {} {}", s.in.t, s.out.t, s.in.primitive, s.in.face, s.out.primitive,
                            s.out.face, s.material);
      fmt::print("{}\n", line);
    }
  } catch (const std::exception& e) {
    fmt::print(stderr, "raycast_segments_dump: {}\n", e.what());
    return 1;
  }
  return 0;
}
