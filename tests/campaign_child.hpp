// A campaign command run as a child process whose stderr is a pipe, signalled once its progress
// shows enough finished runs: the interruption tests of bench and montecarlo (--resume). The test
// blocks on the pipe (no sleeping, no polling) and sends the signal right after the progress line
// "k/n runs" with k >= the target, then reads on to the end of the output.
#pragma once

#include "cli_runner.hpp"

#include <gtest/gtest.h>

#include <cerrno>
#include <csignal>
#include <cstddef>
#include <filesystem>
#include <functional>
#include <regex>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

namespace symdock::testing {

struct ChildRun {
  int status = 0;          ///< waitpid's status
  std::string err;         ///< everything the child printed on stderr
  bool signalled = false;  ///< the signal was sent (the progress reached the target)
  std::size_t resumed = 0; ///< "R resumed from the journal" of its progress lines (0 without)

  bool killedBy(int sig) const { return WIFSIGNALED(status) && WTERMSIG(status) == sig; }
  int exitCode() const { return WIFEXITED(status) ? WEXITSTATUS(status) : -1; }
};

/// Runs the shell command `cmd` (its stderr is the pipe; `exec` it so that the child is the
/// command) and calls `act(pid)` once a progress line shows >= `target` finished runs (target 0:
/// never).
inline ChildRun runAndAct(const std::string& cmd, std::size_t target, const std::function<void(pid_t)>& act) {
  ChildRun r;
  int fds[2];
  if (::pipe(fds) != 0) {
    ADD_FAILURE() << "pipe";
    return r;
  }
  const pid_t pid = ::fork();
  if (pid < 0) {
    ADD_FAILURE() << "fork";
    return r;
  }
  if (pid == 0) {
    ::dup2(fds[1], 2);
    ::close(fds[0]);
    ::close(fds[1]);
    ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ::close(fds[1]);
  const std::regex progress(": ([0-9]+)/[0-9]+ runs,[^\n]*?(, ([0-9]+) resumed from the journal)?\n");
  std::size_t scanned = 0;
  char buf[4096];
  for (ssize_t got; (got = ::read(fds[0], buf, sizeof buf)) != 0;) {
    if (got < 0) {
      if (errno == EINTR) continue;
      ADD_FAILURE() << "read: " << errno;
      break;
    }
    r.err.append(buf, static_cast<std::size_t>(got));
    // Complete lines only.
    for (std::size_t end; (end = r.err.find('\n', scanned)) != std::string::npos; scanned = end + 1) {
      const std::string line = r.err.substr(scanned, end + 1 - scanned);
      std::smatch m;
      if (!std::regex_search(line, m, progress)) continue;
      if (m[3].matched) r.resumed = std::stoul(m[3].str());
      if (!r.signalled && target > 0 && std::stoul(m[1].str()) >= target) {
        r.signalled = true;
        act(pid);
      }
    }
  }
  ::close(fds[0]);
  if (::waitpid(pid, &r.status, 0) != pid) ADD_FAILURE() << "waitpid";
  return r;
}

/// Runs `args` of SYMDOCK_BINARY (stdout to `stdout_file`, or discarded) and sends `sig` once a
/// progress line shows >= `target` finished runs (target 0: never).
inline ChildRun runAndSignal(const std::string& args, std::size_t target, int sig, const std::filesystem::path& stdout_file = {}) {
  const std::string cmd = "exec '" SYMDOCK_BINARY "' " + args + " >'" +
                          (stdout_file.empty() ? std::string("/dev/null") : stdout_file.string()) + "'";
  return runAndAct(cmd, target, [sig](pid_t pid) { ::kill(pid, sig); });
}

/// The complete run lines of a journal folder's files (their header lines not counted).
inline std::size_t journalRuns(const std::filesystem::path& journal_dir) {
  std::size_t n = 0;
  if (!std::filesystem::is_directory(journal_dir)) return 0;
  for (const auto& e : std::filesystem::directory_iterator(journal_dir)) {
    const std::string t = readFile(e.path());
    const std::size_t complete = static_cast<std::size_t>(std::count(t.begin(), t.end(), '\n'));
    n += complete > 0 ? complete - 1 : 0;
  }
  return n;
}

/// A CSV text without the columns whose header cell starts with one of `drop` (timings).
inline std::string withoutColumns(const std::string& csv, const std::vector<std::string>& drop) {
  std::string out;
  std::vector<bool> keep;
  for (const std::string& line : lines(csv)) {
    const std::vector<std::string> c = cells(line);
    if (keep.empty()) {
      for (const std::string& h : c) {
        bool k = true;
        for (const std::string& d : drop) k = k && h.rfind(d, 0) != 0;
        keep.push_back(k);
      }
    }
    if (c.size() != keep.size()) {
      ADD_FAILURE() << "ragged CSV line: " << line;
      return out;
    }
    for (std::size_t i = 0; i < c.size(); ++i) {
      if (keep[i]) out += c[i] + ",";
    }
    out += "\n";
  }
  return out;
}

}  // namespace symdock::testing
