// symdock CLI — the one way a command writes its output files: all of them, or none.
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace symdock::cli {

/// The files one command run writes into one directory. Construct it before the long work (the
/// directory is checked then), add() the rendered contents, then commit(): every file is written
/// atomically with writeFileAtomic (temporary + rename). If any write fails, the files this commit
/// already wrote are removed, and the directory too if commit() created it; then it throws
/// CliError(kExitOutput) naming the path.
class OutputSet {
 public:
  /// `--out DIR`: DIR is created by commit() if it does not exist. Checks now that it can be (its
  /// parent exists and is writable) or, when it exists, that it is a directory in which
  /// `probe_file` can be written. "dir/" is "dir". Throws CliError(kExitOutput).
  static OutputSet directory(const std::string& text, const std::string& probe_file);
  /// `--svg FILE`-style single files: `path` is written in its (existing, writable) directory,
  /// which is never created. Checks that now; throws CliError(kExitOutput). The file is add()ed
  /// later with path.filename().
  static OutputSet file(const std::filesystem::path& path);

  /// The output directory (empty for a bare file name).
  const std::filesystem::path& dir() const { return dir_; }
  /// Queues `content` for dir() / name (a plain file name).
  void add(const std::string& name, std::string content);
  /// Writes every queued file (see the class comment). Call once.
  void commit();

 private:
  OutputSet(std::filesystem::path dir, bool may_create) : dir_(std::move(dir)), may_create_(may_create) {}

  std::filesystem::path dir_;
  bool may_create_;
  std::vector<std::pair<std::string, std::string>> files_;
};

}  // namespace symdock::cli
