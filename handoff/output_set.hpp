// symdock — the one way output files are written: each atomically, and a set of them all or none.
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace symdock {

/// Checks up front that `path` can be created (its directory exists and is writable), so that long
/// work does not run only to fail at the end. Throws OutputError.
void checkWritable(const std::filesystem::path& path);

/// Writes `content` to `path` atomically: a temporary file in the same directory, then rename.
/// Nothing is left behind on failure. Throws OutputError naming the path and the cause.
void writeFileAtomic(const std::filesystem::path& path, const std::string& content);


/// The files one command run writes into one directory. Construct it before the long work (the
/// directory is checked then), add() the rendered contents, then commit(): every file is written
/// atomically with writeFileAtomic (temporary + rename). If any write fails, the files this commit
/// already wrote are removed, and the directory too if commit() created it; then it throws
/// OutputError naming the path.
class OutputSet {
 public:
  /// `--out DIR`: DIR is created by commit() if it does not exist. Checks now that it can be (its
  /// parent exists and is writable) or, when it exists, that it is a directory in which
  /// `probe_file` can be written. "dir/" is "dir". Throws OutputError.
  static OutputSet directory(const std::string& text, const std::string& probe_file);
  /// `--svg FILE`-style single files: `path` is written in its (existing, writable) directory,
  /// which is never created. Checks that now; throws OutputError. The file is add()ed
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

}  // namespace symdock
