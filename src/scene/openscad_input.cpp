// .scad models: OpenSCAD itself evaluates the program (variables, modules,
// loops) and writes its CSG tree, which raycast loads exactly
// (`openscad -o model.csg model.scad`).
#include <fcntl.h>
#include <fmt/format.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "io/mesh_io.hpp"
#include "scene/scene_impl.hpp"

extern char** environ;

namespace raycast {

namespace {

std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// A private directory for openscad's output, removed on the way out.
class TempDir {
 public:
  TempDir() {
    const char* base = std::getenv("TMPDIR");
    std::string pattern = std::string(base && *base ? base : "/tmp") + "/raycast-scad-XXXXXX";
    if (!::mkdtemp(pattern.data()))
      throw Error(fmt::format("cannot make a temporary directory: {}", std::strerror(errno)));
    path_ = pattern;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// Runs openscad with `args` (argv, not a shell: a file name or a
// definition is passed as it is), its output in `log`. Returns openscad's
// messages; throws when it cannot run (`what`: what it is run for) or
// fails (`failure` and its messages).
std::string run_openscad(std::vector<std::string> args, const std::string& log, const FileLoc& where,
                         std::string_view what, std::string_view failure) {
  std::vector<char*> argv;
  argv.reserve(args.size() + 1);
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  pid_t pid = 0;
  const int spawned = posix_spawnp(&pid, "openscad", &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (spawned == ENOENT)
    throw Error(where, fmt::format("{} by running OpenSCAD, and openscad is not installed (Debian: apt-get "
                                   "install openscad; scripts/build.sh installs it)",
                                   what));
  if (spawned != 0) throw Error(where, fmt::format("cannot run openscad: {}", std::strerror(spawned)));
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  // OpenSCAD's own messages name the .scad's lines ("ERROR: Parser error
  // in file ..., line 3: syntax error"): pass them on.
  std::string messages = slurp(log);
  while (!messages.empty() && (messages.back() == '\n' || messages.back() == '\r')) messages.pop_back();
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw Error(where, fmt::format("{}{}{}", failure, messages.empty() ? "" : ":\n", messages));
  return messages;
}

}  // namespace

std::shared_ptr<Scene::Impl> build_openscad_scene(const std::string& path,
                                                  const std::vector<std::string>& defines,
                                                  const BuildOptions& options) {
  if (!std::filesystem::exists(path))
    throw Error(FileLoc{path, 0, 0}, fmt::format("cannot open file: {}", std::strerror(ENOENT)));
  const TempDir dir;
  const std::string csg = (dir.path() / "model.csg").string(), log = (dir.path() / "openscad.log").string();
  std::vector<std::string> args{"openscad", "-o", csg};
  args.reserve(4 + 2 * defines.size());
  for (const std::string& d : defines) {
    args.push_back("-D");
    args.push_back(d);
  }
  args.push_back(path);
  run_openscad(std::move(args), log, FileLoc{path, 0, 0},
               "a .scad file is converted (`openscad -o model.csg model.scad`)",
               "openscad could not convert it");
  if (!std::filesystem::exists(csg))
    throw Error(FileLoc{path, 0, 0}, "openscad could not convert it (it wrote no CSG tree)");
  // Named after the .scad, so that import() paths resolve beside it and an
  // error says where the CSG tree came from.
  return build_scene(slurp(csg), path + " (as openscad's CSG tree)", options);
}

MeshData mesh_with_openscad(const std::string& csg_text, const FileLoc& where, std::string_view node) {
  const TempDir dir;
  const std::string in = (dir.path() / "part.csg").string(), off = (dir.path() / "part.off").string(),
                    log = (dir.path() / "openscad.log").string();
  {
    std::ofstream file(in, std::ios::binary);
    file << csg_text;
    if (!file) throw Error(where, fmt::format("cannot write {}", in));
  }
  const std::string messages = run_openscad({"openscad", "-o", off, in}, log, where,
               fmt::format("{}() cannot be exact, so raycast meshes it", node),
               fmt::format("openscad could not mesh {}()", node));
  // OpenSCAD exports nothing of an empty result ("Current top level object
  // is empty."): an empty mesh, which the caller warns of.
  if (!std::filesystem::exists(off)) {
    if (messages.find("object is empty") != std::string::npos) return MeshData{};
    throw Error(where, fmt::format("openscad made no mesh of {}() (is it 2-D?){}{}", node,
                                   messages.empty() ? "" : ":\n", messages));
  }
  try {
    return read_mesh_file(off);
  } catch (const Error& e) {
    throw Error(where, fmt::format("openscad's mesh of {}(): {}", node, e.message()));
  }
}

}  // namespace raycast
