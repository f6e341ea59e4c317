#include "cli_common.hpp"

#include <fmt/format.h>

#include <algorithm>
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

fs::path checkOutputDir(const std::string& text, const std::string& probe_file) {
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
  return out;
}

std::optional<double> finiteNumber(const std::string& text) {
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    return std::nullopt;
  }
  if (used == 0 || used != text.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

double parseNumber(const std::string& text, const std::string& option) {
  const auto v = finiteNumber(text);
  if (!v) throw CliError(kExitUsage, fmt::format("{}: expected a finite number, got '{}'", option, text));
  return *v;
}

std::pair<double, double> parsePair(const std::string& text, const std::string& option) {
  const auto comma = text.find(',');
  const auto x = comma == std::string::npos ? std::nullopt : finiteNumber(text.substr(0, comma));
  const auto y = comma == std::string::npos ? std::nullopt : finiteNumber(text.substr(comma + 1));
  if (!x || !y) throw CliError(kExitUsage, fmt::format("{}: expected X,Y with finite numbers, got '{}'", option, text));
  return {*x, *y};
}

std::string oneLine(std::string s) {
  std::replace(s.begin(), s.end(), '\n', ' ');
  return s;
}

void progress(const std::string& line) { std::cerr << line << '\n'; }

double roundSig(double v, int digits) {
  if (v == 0.0 || !std::isfinite(v)) return v;
  const double mag = std::pow(10.0, digits - 1 - static_cast<int>(std::floor(std::log10(std::abs(v)))));
  return std::round(v * mag) / mag;
}

Json vecJson(const VecX& v, double scale) {
  Json a = Json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(roundSig(scale * v(i)));
  return a;
}

Json pointJson(const Vec2& p) { return Json::array({roundSig(p.x()), roundSig(p.y())}); }

}  // namespace symdock::cli
