#include "handoff/iso8601.hpp"

#include <fmt/format.h>

#include <cctype>
#include <chrono>
#include <ctime>

namespace symdock {

std::string utcNow() {
  const auto now = std::chrono::system_clock::now();
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(now.time_since_epoch()).count();
  const std::int64_t s = ns / 1000000000;
  const std::int64_t ms = (ns % 1000000000) / 1000000;
  return formatIso8601(s, ms * 1000000).substr(0, 23) + "Z";
}

std::optional<std::pair<std::int64_t, std::int64_t>> parseIso8601(const std::string& text) {
  // The fixed part "YYYY-MM-DDTHH:MM:SS", digit by digit (no signs, spaces or short fields).
  const char* pattern = "dddd-dd-ddTdd:dd:dd";
  if (text.size() < 19) return std::nullopt;
  for (std::size_t k = 0; k < 19; ++k) {
    const bool ok = pattern[k] == 'd' ? std::isdigit(static_cast<unsigned char>(text[k])) != 0 : text[k] == pattern[k];
    if (!ok) return std::nullopt;
  }
  auto field = [&text](std::size_t at, std::size_t len) {
    int v = 0;
    for (std::size_t k = at; k < at + len; ++k) v = 10 * v + (text[k] - '0');
    return v;
  };
  const int Y = field(0, 4), M = field(5, 2), D = field(8, 2), h = field(11, 2), m = field(14, 2), s = field(17, 2);
  if (Y < 1970 || M < 1 || M > 12 || D < 1 || D > 31 || h > 23 || m > 59 || s > 59) return std::nullopt;
  std::size_t i = 19;
  std::int64_t ns = 0;
  if (i < text.size() && text[i] == '.') {
    ++i;
    int digits = 0;
    while (i < text.size() && std::isdigit(static_cast<unsigned char>(text[i]))) {
      if (digits < 9) ns = ns * 10 + (text[i] - '0');
      ++digits;
      ++i;
    }
    if (digits == 0) return std::nullopt;
    for (int k = digits; k < 9; ++k) ns *= 10;
  }
  if (i < text.size() && text[i] == 'Z') ++i;
  if (i != text.size()) return std::nullopt;
  std::tm tm{};
  tm.tm_year = Y - 1900;
  tm.tm_mon = M - 1;
  tm.tm_mday = D;
  tm.tm_hour = h;
  tm.tm_min = m;
  tm.tm_sec = s;
  const std::time_t t = timegm(&tm);
  std::tm back{};
  gmtime_r(&t, &back);
  if (back.tm_mday != D || back.tm_mon != M - 1) return std::nullopt;  // 2026-02-31
  return std::make_pair(static_cast<std::int64_t>(t), ns);
}

std::string formatIso8601(std::int64_t seconds, std::int64_t nanoseconds) {
  seconds += nanoseconds / 1000000000;
  nanoseconds %= 1000000000;
  const std::time_t t = static_cast<std::time_t>(seconds);
  std::tm tm{};
  gmtime_r(&t, &tm);
  return fmt::format("{:04d}-{:02d}-{:02d}T{:02d}:{:02d}:{:02d}.{:09d}", tm.tm_year + 1900, tm.tm_mon + 1, tm.tm_mday,
                     tm.tm_hour, tm.tm_min, tm.tm_sec, nanoseconds);
}

}  // namespace symdock
