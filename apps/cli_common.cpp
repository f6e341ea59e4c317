#include "cli_common.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <random>
#include <unistd.h>

namespace symdock::cli {

namespace fs = std::filesystem;

void checkWritable(const fs::path& path) {
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw CliError(kExitOutput, fmt::format("cannot write {}: directory {} does not exist", path.string(), dir.string()));
  if (fs::is_directory(path, ec)) throw CliError(kExitOutput, fmt::format("cannot write {}: it is a directory", path.string()));
  if (::access(dir.c_str(), W_OK) != 0) {
    throw CliError(kExitOutput, fmt::format("cannot write {}: {}", path.string(), std::strerror(errno)));
  }
}

void writeFileAtomic(const fs::path& path, const std::string& content) {
  checkWritable(path);
  std::random_device rd;
  const fs::path tmp = path.string() + fmt::format(".tmp-{:08x}", rd());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw CliError(kExitOutput, fmt::format("cannot write {}: {}", path.string(), std::strerror(errno)));
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    out.flush();
    if (!out) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw CliError(kExitOutput, fmt::format("cannot write {}: write failed", path.string()));
    }
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignore;
    fs::remove(tmp, ignore);
    throw CliError(kExitOutput, fmt::format("cannot write {}: {}", path.string(), ec.message()));
  }
}

std::pair<double, double> parsePair(const std::string& text, const std::string& option) {
  const auto comma = text.find(',');
  if (comma == std::string::npos) throw CliError(kExitUsage, fmt::format("{}: expected X,Y, got '{}'", option, text));
  auto num = [&](const std::string& s) {
    std::size_t used = 0;
    double v = 0.0;
    try {
      v = std::stod(s, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != s.size() || !std::isfinite(v))
      throw CliError(kExitUsage, fmt::format("{}: expected X,Y with finite numbers, got '{}'", option, text));
    return v;
  };
  return {num(text.substr(0, comma)), num(text.substr(comma + 1))};
}

void progress(const std::string& line) { std::cerr << line << '\n'; }

double roundSig(double v, int digits) {
  if (v == 0.0 || !std::isfinite(v)) return v;
  const double mag = std::pow(10.0, digits - 1 - static_cast<int>(std::floor(std::log10(std::abs(v)))));
  return std::round(v * mag) / mag;
}

}  // namespace symdock::cli
