// Runs the symdock binary for end-to-end CLI tests: exit code, stdout and stderr.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <iterator>
#include <vector>
#include <sys/wait.h>
#include <unistd.h>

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

/// The lines of a text (no line breaks).
inline std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  std::string l;
  while (std::getline(ss, l)) out.push_back(l);
  return out;
}

/// The comma-separated cells of one csv line (a trailing comma gives a last empty cell).
inline std::vector<std::string> cells(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string c;
  while (std::getline(ss, c, ',')) out.push_back(c);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

/// Runs a shell command: exit code, stdout, stderr.
inline RunResult shell(const std::string& cmd) {
  static int counter = 0;
  const std::filesystem::path base = std::filesystem::temp_directory_path() /
                                     ("symdock_sh_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
  const int status = std::system(("(" + cmd + ") >'" + base.string() + ".out' 2>'" + base.string() + ".err'").c_str());
  RunResult r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = readFile(base.string() + ".out");
  r.err = readFile(base.string() + ".err");
  std::filesystem::remove(base.string() + ".out");
  std::filesystem::remove(base.string() + ".err");
  return r;
}

/// The DT_NEEDED entries of an ELF file (readelf -d), one a line.
inline std::string needed(const std::filesystem::path& file) {
  const RunResult r = shell("readelf -d '" + file.string() + "' | grep NEEDED");
  EXPECT_EQ(r.code, 0) << file << ": " << r.err;
  return r.out;
}

/// The binaries that hold symdock's core, beside the executable `binary`: it, symdock-mpi and the
/// Python extension (python/symdock/_core*.so) when they are built.
inline std::vector<std::filesystem::path> coreBinaries(const std::filesystem::path& binary) {
  namespace fs = std::filesystem;
  std::vector<fs::path> binaries{binary};
  if (fs::exists(binary.parent_path() / "symdock-mpi")) binaries.push_back(binary.parent_path() / "symdock-mpi");
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(binary.parent_path() / ".." / "python" / "symdock", ec)) {
    if (e.path().filename().string().rfind("_core", 0) == 0 && e.path().extension() == ".so") binaries.push_back(e.path());
  }
  return binaries;
}

/// No core binary (coreBinaries) loads a library whose file name contains one of `libraries`:
/// neither by its own NEEDED entries nor through another library (ldd).
inline void expectNoCoreBinaryLoads(const std::filesystem::path& binary, const std::vector<std::string>& libraries) {
  for (const std::filesystem::path& b : coreBinaries(binary)) {
    const std::string own = needed(b);
    EXPECT_NE(own.find("libc.so"), std::string::npos) << b;  // the check reads NEEDED at all
    const RunResult ldd = shell("ldd '" + b.string() + "'");
    EXPECT_EQ(ldd.code, 0) << ldd.err;
    for (const std::string& library : libraries) {
      EXPECT_EQ(own.find(library), std::string::npos) << b << " links " << library << ":\n" << own;
      EXPECT_EQ(ldd.out.find(library), std::string::npos) << b << " loads " << library << ":\n" << ldd.out;
    }
  }
}

/// Whether a file whose name starts with `library` ("libhdf5") is mapped into this process.
inline bool mapped(const std::string& library) {
  return readFile("/proc/self/maps").find("/" + library) != std::string::npos;
}

/// The last stderr line (the earlier ones are progress).
inline std::string lastLine(const std::string& err) {
  const std::vector<std::string> l = lines(err);
  return l.empty() ? std::string() : l.back();
}

inline int lineCount(const std::string& s) {
  int n = 0;
  for (char c : s) n += (c == '\n');
  return n;
}

/// A fresh, empty scratch directory <tmp>/symdock_<tag>_test_<pid>_<name>.
inline std::filesystem::path scratchDir(const std::string& tag, const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() /
                 ("symdock_" + tag + "_test_" + std::to_string(::getpid()) + "_" + name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

/// `symdock <command> --out FILE` where FILE is an existing regular file: refused with exit code 4
/// and one error line before any work; the file is left untouched and nothing else is created.
inline void expectOutFileRefused(const std::string& command) {
  const auto base = scratchDir("out_file", "file");
  const auto file = base / "not_a_dir";
  std::ofstream(file) << "keep";
  const RunResult f = runSymdock(command + " --out '" + file.string() + "'");
  EXPECT_EQ(f.code, 4) << command;
  EXPECT_EQ(lineCount(f.err), 1) << f.err;
  EXPECT_EQ(readFile(file), "keep");
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(base), std::filesystem::directory_iterator{}), 1);
  std::filesystem::remove_all(base);
}

/// OutputSet's rollback: `symdock <command> --json --out DIR` into an existing DIR in which the output
/// file `blocked` is a directory, so that writing it fails after the files before it were written.
/// Exit code 4, the last stderr line (earlier ones are progress) and the JSON error name the blocked
/// path; every file this run wrote is removed again, and what DIR held before is left untouched.
inline void expectOutputRollback(const std::string& command, const std::string& blocked) {
  namespace fs = std::filesystem;
  const auto dir = scratchDir("rollback", blocked);
  fs::create_directory(dir / blocked);
  std::ofstream(dir / "keep.txt") << "keep";
  const RunResult r = runSymdock(command + " --json --out '" + dir.string() + "'");
  EXPECT_EQ(r.code, 4) << command << "\n" << r.err;
  ASSERT_FALSE(r.err.empty()) << command;
  const std::string last = r.err.substr(r.err.rfind('\n', r.err.size() - 2) + 1);
  EXPECT_EQ(last.rfind("symdock: error: ", 0), 0u) << r.err;
  EXPECT_NE(last.find((dir / blocked).string()), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("\"exit_code\": 4"), std::string::npos) << r.out;
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"keep.txt", blocked})) << command;
  EXPECT_TRUE(fs::is_empty(dir / blocked));
  EXPECT_EQ(readFile(dir / "keep.txt"), "keep");
  fs::remove_all(dir);
}

}  // namespace symdock::testing
