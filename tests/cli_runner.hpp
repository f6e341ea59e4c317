// Runs the symdock binary for end-to-end CLI tests: exit code, stdout and stderr.
#pragma once

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>

namespace symdock::testing {

struct RunResult {
  int code = -1;
  std::string out, err;
};

inline std::string readFile(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Runs `SYMDOCK_BINARY args` in `cwd` (default: the source tree's root).
inline RunResult runSymdock(const std::string& args, const std::filesystem::path& cwd = SYMDOCK_PROBLEMS_DIR "/..") {
  static int counter = 0;
  const auto tmp = std::filesystem::temp_directory_path() /
                   ("symdock_cli_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
  const std::string cmd = "cd '" + cwd.string() + "' && '" SYMDOCK_BINARY "' " + args + " >'" + tmp.string() +
                          ".out' 2>'" + tmp.string() + ".err'";
  const int status = std::system(cmd.c_str());
  RunResult r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = readFile(tmp.string() + ".out");
  r.err = readFile(tmp.string() + ".err");
  std::filesystem::remove(tmp.string() + ".out");
  std::filesystem::remove(tmp.string() + ".err");
  return r;
}

inline int lineCount(const std::string& s) {
  int n = 0;
  for (char c : s) n += (c == '\n');
  return n;
}

}  // namespace symdock::testing
