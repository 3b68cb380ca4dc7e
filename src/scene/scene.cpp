#include <fmt/format.h>
#include <tbb/parallel_for.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "scene/scene_impl.hpp"

namespace raycast {

namespace {

// Each thread keeps its stacks across calls so that a warm query allocates
// nothing (the per-ray path is sacred).
CsgEvaluator& thread_evaluator() {
  thread_local CsgEvaluator evaluator;
  return evaluator;
}

// Whether the path ends in `ext` (".nff"), in any case.
bool has_extension(const std::string& path, std::string_view ext) {
  if (path.size() <= ext.size()) return false;
  for (size_t i = 0; i < ext.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(path[path.size() - ext.size() + i])) != ext[i]) return false;
  return true;
}

RayD to_internal(const Ray& r) { return RayD{r.origin, r.dir, r.t_min, r.t_max}; }

// Normals point out of the solid: against the ray where it enters, along it
// where it leaves. Orienting by role covers the flipped surfaces that a
// difference exposes without tracking a flip bit.
SurfacePoint resolve(const Scene::Impl& s, const RayD& ray, double t, const SurfaceRef& ref, bool entering) {
  SurfacePoint sp;
  sp.t = t;
  sp.point = ray.origin + t * ray.dir;
  if (!ref.is_surface()) return sp;
  sp.primitive = static_cast<int>(ref.primitive);
  sp.face = static_cast<int>(ref.face);
  Vec3 n = primitive_normal(s.tree.primitives[ref.primitive], s.tree.shapes(), ref.face, sp.point);
  const double along = dot(n, ray.dir);
  if ((entering && along > 0) || (!entering && along < 0)) n = -n;
  sp.normal = n + Vec3{0, 0, 0};  // + 0 turns -0 into 0 for printing
  return sp;
}

int material_of(const Scene::Impl& s, const SurfaceRef& ref) {
  return ref.is_surface() ? static_cast<int>(s.tree.primitives[ref.primitive].material) : 0;
}

void collect_segments(const Scene::Impl& s, const Ray& ray, SpanList& spans, std::vector<Segment>& out) {
  const RayD r = to_internal(ray);
  thread_evaluator().all_spans(s.tree, r, spans);
  for (const Span& span : spans) {
    Segment seg;
    seg.in = resolve(s, r, span.t_in, span.in, true);
    seg.out = resolve(s, r, span.t_out, span.out, false);
    // A segment that starts inside takes the material of what it leaves by.
    seg.material = span.in.is_surface() ? material_of(s, span.in) : material_of(s, span.out);
    out.push_back(seg);
  }
}

}  // namespace

Scene::Scene(std::shared_ptr<const Impl> impl) : impl_(std::move(impl)) {}

Scene Scene::from_string(std::string_view text, const std::string& name) {
  return from_string(text, name, LoadOptions{});
}

namespace {
// LoadOptions' colours, over what the scene file set.
std::shared_ptr<Scene::Impl> with_colors(std::shared_ptr<Scene::Impl> impl, const LoadOptions& options) {
  if (options.background) impl->background = *options.background;
  if (options.default_color) impl->materials.front().color = *options.default_color;
  return impl;
}
}  // namespace

Scene Scene::from_string(std::string_view text, const std::string& name, const LoadOptions& options) {
  BuildOptions build;
  build.facets = options.facets;
  build.strict = options.strict;
  return Scene(with_colors(build_scene(text, name, build), options));
}

Scene Scene::load_openscad(const std::string& path, const std::vector<std::string>& defines) {
  return Scene(build_openscad_scene(path, defines));
}

Scene Scene::load_file(const std::string& path) { return load_file(path, LoadOptions{}); }

Scene Scene::load_file(const std::string& path, const LoadOptions& options) {
  BuildOptions build;
  build.facets = options.facets;
  build.strict = options.strict;
  if (has_extension(path, ".scad"))
    return Scene(with_colors(build_openscad_scene(path, options.defines, build), options));
  if (!options.defines.empty())
    throw Error(FileLoc{path, 0, 0}, "definitions (-D) are only for a .scad model");
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw Error(FileLoc{path, 0, 0}, "cannot read file: it is a directory");
  errno = 0;
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw Error(FileLoc{path, 0, 0}, errno ? fmt::format("cannot open file: {}", std::strerror(errno))
                                           : std::string("cannot open file"));
  // Parsing takes roughly 30 bytes of memory per byte of scene text: refuse
  // a file that could not fit before reading it.
  in.seekg(0, std::ios::end);
  const auto size = static_cast<double>(in.tellg());
  in.seekg(0, std::ios::beg);
  in.clear();  // a pipe cannot seek: it is read from where it is
  constexpr double kMaxSceneBytes = 1024.0 * 1024 * 1024;
  if (size > kMaxSceneBytes)
    throw Error(
        FileLoc{path, 0, 0},
        fmt::format("the scene file is {:.0f} MiB, more than the limit of 1024 MiB", size / (1 << 20)));
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGESIZE);
  if (pages > 0 && page > 0 && 30 * size > 0.8 * static_cast<double>(pages) * page)
    throw Error(FileLoc{path, 0, 0}, fmt::format("the scene file is {:.0f} MiB: too large to load in this "
                                                 "machine's memory",
                                                 size / (1 << 20)));
  // Read into one string of the file's size (a string stream would hold a
  // second copy); a pipe has no size and grows it as it goes.
  std::string text;
  if (size > 0) text.reserve(static_cast<size_t>(size));
  char chunk[1 << 16];
  while (in.read(chunk, sizeof chunk) || in.gcount() > 0)
    text.append(chunk, static_cast<size_t>(in.gcount()));
  if (in.bad()) throw Error(FileLoc{path, 0, 0}, "cannot read file");
  // Eric Haines' NFF (the SPD benchmark scenes) by its extension.
  if (has_extension(path, ".nff")) return Scene(with_colors(build_nff_scene(std::move(text), path), options));
  return from_string(text, path, options);
}

namespace {
Hit first_hit_with(const Scene::Impl& s, CsgEvaluator& eval, const Ray& ray) {
  const RayD r = to_internal(ray);
  Span span;
  Hit hit;
  if (!eval.first_hit(s.tree, r, span)) return hit;
  hit.hit = true;
  hit.surface = resolve(s, r, span.t_in, span.in, true);
  hit.material = material_of(s, span.in);
  return hit;
}
}  // namespace

Hit Scene::first_hit(const Ray& ray) const { return first_hit_with(*impl_, thread_evaluator(), ray); }

std::vector<Segment> Scene::segments(const Ray& ray) const {
  thread_local SpanList spans;
  std::vector<Segment> out;
  collect_segments(*impl_, ray, spans, out);
  return out;
}

void Scene::first_hits(std::span<const Ray> rays, std::span<Hit> hits) const {
  if (hits.size() != rays.size()) throw Error("first_hits: hits.size() must equal rays.size()");
  tbb::parallel_for(
      tbb::blocked_range<size_t>(0, rays.size(), 256), [&](const tbb::blocked_range<size_t>& range) {
        CsgEvaluator& eval = thread_evaluator();  // once a block: a thread_local's guard is per use
        for (size_t i = range.begin(); i < range.end(); ++i) hits[i] = first_hit_with(*impl_, eval, rays[i]);
      });
}

void Scene::segments(std::span<const Ray> rays, std::vector<Segment>& segments,
                     std::vector<size_t>& offsets) const {
  // Each block of rays fills its own vector; they are joined in ray order.
  constexpr size_t kBlock = 256;
  const size_t blocks = (rays.size() + kBlock - 1) / kBlock;
  std::vector<std::vector<Segment>> block_segments(blocks);
  std::vector<std::vector<size_t>> block_counts(blocks);
  tbb::parallel_for(size_t{0}, blocks, [&](size_t b) {
    thread_local SpanList spans;
    const size_t end = std::min(rays.size(), (b + 1) * kBlock);
    for (size_t i = b * kBlock; i < end; ++i) {
      const size_t before = block_segments[b].size();
      collect_segments(*impl_, rays[i], spans, block_segments[b]);
      block_counts[b].push_back(block_segments[b].size() - before);
    }
  });
  segments.clear();
  offsets.assign(1, 0);
  for (size_t b = 0; b < blocks; ++b) {
    segments.insert(segments.end(), block_segments[b].begin(), block_segments[b].end());
    for (size_t c : block_counts[b]) offsets.push_back(offsets.back() + c);
  }
}

Bounds Scene::bounds() const { return impl_->bounds; }

Bounds Scene::preview_bounds() const {
  const CsgTree& tree = impl_->tree;
  Box box;
  // The enclosing operations of the node being read, with whether the
  // node's place is subtracted: a later operand of an odd number of
  // differences.
  struct Open {
    uint32_t index, end;
    bool subtracted;
  };
  std::vector<Open> open;
  for (uint32_t i = 0; i < tree.nodes.size(); ++i) {
    while (!open.empty() && open.back().end <= i) open.pop_back();
    bool subtracted = false;
    if (!open.empty()) {
      const Open& parent = open.back();
      subtracted = parent.subtracted != (tree.nodes[parent.index].kind == CsgKind::kDifference && i != parent.index + 1);
    }
    const CsgNode& node = tree.nodes[i];
    if (node.kind == CsgKind::kPrimitive) {
      const Box& b = tree.primitives[node.primitive].world_box;
      if (!subtracted && b.bounded()) box.extend(b);
    } else {
      open.push_back({i, node.end, subtracted});
    }
  }
  for (size_t p = 0; p < impl_->primitive_info.size(); ++p)
    if (impl_->primitive_info[p].background && tree.primitives[p].world_box.bounded())
      box.extend(tree.primitives[p].world_box);
  Bounds out;
  if (box.empty()) return out;
  out.lo = box.lo;
  out.hi = box.hi;
  out.empty = false;
  return out;
}
SceneStats Scene::stats() const { return impl_->stats; }
int Scene::primitive_count() const { return static_cast<int>(impl_->tree.primitives.size()); }
const PrimitiveInfo& Scene::primitive(int index) const {
  return impl_->primitive_info.at(static_cast<size_t>(index));
}
std::string Scene::face_name(int primitive, int face) const {
  const Primitive& prim = impl_->tree.primitives.at(static_cast<size_t>(primitive));
  return raycast::face_name(prim, impl_->tree.shapes(), static_cast<uint32_t>(face));
}
const std::vector<Material>& Scene::materials() const { return impl_->materials; }
const std::vector<Light>& Scene::lights() const { return impl_->lights; }
const Camera& Scene::camera() const { return impl_->camera; }
const Color& Scene::background() const { return impl_->background; }
const std::vector<std::string>& Scene::regions() const { return impl_->regions; }
const std::vector<std::string>& Scene::warnings() const { return impl_->warnings; }

}  // namespace raycast
