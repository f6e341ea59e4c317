#include "output_set.hpp"

#include "cli_common.hpp"

#include <fmt/format.h>

namespace symdock::cli {

namespace fs = std::filesystem;

OutputSet OutputSet::directory(const std::string& text, const std::string& probe_file) {
  fs::path out(text);
  if (!out.has_filename()) out = out.parent_path();  // "dir/" -> "dir"
  std::error_code ec;
  if (fs::exists(out, ec)) {
    if (!fs::is_directory(out, ec)) {
      throw CliError(kExitOutput, fmt::format("--out {}: exists and is not a directory", out.string()));
    }
    checkWritable(out / probe_file);
  } else {
    checkWritable(out);  // its parent must exist and be writable
  }
  return OutputSet(out, /*may_create=*/true);
}

OutputSet OutputSet::file(const fs::path& path) {
  checkWritable(path);
  return OutputSet(path.parent_path(), /*may_create=*/false);  // empty for a bare file name
}

void OutputSet::add(const std::string& name, std::string content) { files_.emplace_back(name, std::move(content)); }

void OutputSet::commit() {
  std::error_code ec;
  const bool created = may_create_ && !fs::exists(dir_, ec);
  if (created) {
    fs::create_directory(dir_, ec);
    if (ec) throw CliError(kExitOutput, fmt::format("cannot create {}: {}", dir_.string(), ec.message()));
  }
  std::vector<fs::path> written;
  try {
    for (const auto& [name, content] : files_) {
      const fs::path path = dir_ / name;
      writeFileAtomic(path, content);
      written.push_back(path);
    }
  } catch (...) {
    for (const fs::path& p : written) fs::remove(p, ec);
    if (created) fs::remove(dir_, ec);
    throw;
  }
  files_.clear();
}

}  // namespace symdock::cli
