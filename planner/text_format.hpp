// symdock planner — printf-style formatting of progress lines and messages (the planner library does
// not link fmt; GCC 12 has no std::format).
#pragma once

#include <cstdarg>
#include <cstdio>
#include <string>

namespace symdock {

[[gnu::format(printf, 1, 2)]] inline std::string strf(const char* f, ...) {
  va_list a, b;
  va_start(a, f);
  va_copy(b, a);
  const int len = std::vsnprintf(nullptr, 0, f, a);
  va_end(a);
  std::string s(static_cast<std::size_t>(len > 0 ? len : 0), '\0');
  if (len > 0) std::vsnprintf(s.data(), s.size() + 1, f, b);
  va_end(b);
  return s;
}

}  // namespace symdock
