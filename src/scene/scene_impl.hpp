// The data behind raycast::Scene: the flattened CSG tree and what the scene
// file said about materials, lights and the camera.
#pragma once

#include <string>
#include <vector>

#include "csg/csg_tree.hpp"
#include "geometry/mesh_data.hpp"
#include "io/image.hpp"
#include "raycast/scene.hpp"
#include "scene/texture_data.hpp"

namespace raycast {

namespace scad {
struct Ast;
}
struct NffScene;

struct Scene::Impl {
  CsgTree tree;
  std::vector<PrimitiveInfo> primitive_info;  // parallel to tree.primitives
  std::vector<Material> materials;            // [0] is the default
  std::vector<Texture> textures;              // parallel to materials
  std::vector<ImageF> images;                 // image textures, by Texture::image
  std::vector<Light> lights;
  Camera camera;
  Color background{0.16, 0.17, 0.20, 1.0};  // a dark slate: models of any colour stand out
  std::vector<std::string> regions;
  SceneStats stats;
  Bounds bounds;
  // What was ignored or skipped as OpenSCAD ignores it, each "FILE:LINE:COL:
  // message" (BuildOptions::strict makes each an error instead).
  std::vector<std::string> warnings;
};

struct BuildOptions {
  bool union_bvh = true;  // false: unions scan their children in order (tests compare the two)
  Facets facets = Facets::kAuto;
  bool strict = false;  // every warning (what OpenSCAD would skip with a warning) is an error
};

/// Builds a scene from scene-language text (src/scene/scene_builder.cpp).
std::shared_ptr<Scene::Impl> build_scene(std::string_view text, const std::string& file_name,
                                         const BuildOptions& options = {});
/// The same from the text's syntax tree (what scad::parse makes of it).
std::shared_ptr<Scene::Impl> build_scene(const scad::Ast& ast, const BuildOptions& options = {});
/// The same, freeing the tree once it is no longer needed (before the
/// unions' hierarchies are built).
std::shared_ptr<Scene::Impl> build_scene(scad::Ast&& ast, const BuildOptions& options = {});

/// Builds a scene from a .scad file by running openscad (src/scene/openscad_input.cpp);
/// `defines` are NAME=VALUE, passed on as -D.
std::shared_ptr<Scene::Impl> build_openscad_scene(const std::string& path,
                                                  const std::vector<std::string>& defines,
                                                  const BuildOptions& options = {});

/// Meshes CSG-tree text with openscad (`openscad -o part.off part.csg`), for
/// the nodes that cannot be exact (hull, minkowski, offset, text, ...);
/// errors are located at `where` and name `node`; an empty result (openscad
/// exports nothing of it) is an empty mesh.
MeshData mesh_with_openscad(const std::string& csg_text, const FileLoc& where, std::string_view node);

/// Builds a scene from NFF text (src/scene/nff_scene.cpp); the text is
/// freed once read.
std::shared_ptr<Scene::Impl> build_nff_scene(std::string text, const std::string& file_name);
/// The scene-language tree of a parsed NFF scene, its nodes located at
/// their NFF records (tests compare it with the text it stands for).
scad::Ast nff_to_ast(const NffScene& nff, const std::string& file_name);

/// Looks up an SVG/CSS colour name as OpenSCAD's color("name") accepts it
/// (case-insensitive). Returns false when the name is unknown.
bool lookup_color_name(std::string_view name, Color& out);

}  // namespace raycast
