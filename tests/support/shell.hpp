// Running the raycast binary (or any shell command) from a test.
#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

namespace raycast::testing {

struct ShellResult {
  int status;       // the exit status, or -1 when killed by a signal
  std::string out;  // what the command wrote to stdout
};

/// Runs `cmd` with /bin/sh and collects its standard output.
inline ShellResult shell(const std::string& cmd) {
  FILE* pipe = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) out.append(buf.data(), n);
  const int st = pclose(pipe);
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, out};
}

/// A whole file's bytes ("" when it cannot be read).
inline std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The raycast binary under test.
inline const std::string kRaycast = RAYCAST_BINARY;

}  // namespace raycast::testing
