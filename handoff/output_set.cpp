#include "handoff/output_set.hpp"

#include "problems/errors.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <random>
#include <unistd.h>

namespace symdock {

namespace fs = std::filesystem;

void checkWritable(const fs::path& path) {
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw OutputError(fmt::format("cannot write {}: directory {} does not exist", path.string(), dir.string()));
  if (fs::is_directory(path, ec)) throw OutputError(fmt::format("cannot write {}: it is a directory", path.string()));
  if (::access(dir.c_str(), W_OK) != 0) {
    throw OutputError(fmt::format("cannot write {}: {}", path.string(), std::strerror(errno)));
  }
}

void writeFileAtomic(const fs::path& path, const std::string& content) {
  checkWritable(path);
  std::random_device rd;
  const fs::path tmp = path.string() + fmt::format(".tmp-{:08x}", rd());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw OutputError(fmt::format("cannot write {}: {}", path.string(), std::strerror(errno)));
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    out.flush();
    if (!out) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw OutputError(fmt::format("cannot write {}: write failed", path.string()));
    }
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignore;
    fs::remove(tmp, ignore);
    throw OutputError(fmt::format("cannot write {}: {}", path.string(), ec.message()));
  }
}


OutputSet OutputSet::directory(const std::string& text, const std::string& probe_file) {
  fs::path out(text);
  if (!out.has_filename()) out = out.parent_path();  // "dir/" -> "dir"
  std::error_code ec;
  if (fs::exists(out, ec)) {
    if (!fs::is_directory(out, ec)) {
      throw OutputError(fmt::format("--out {}: exists and is not a directory", out.string()));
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
    if (ec) throw OutputError(fmt::format("cannot create {}: {}", dir_.string(), ec.message()));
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

}  // namespace symdock
