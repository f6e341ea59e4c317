#include "cli_common.hpp"

#include "dynamics/simulation.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <random>
#include <unistd.h>

namespace symdock::cli {

namespace fs = std::filesystem;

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

std::optional<Vec2> finitePoint(const std::string& text) {
  const auto comma = text.find(',');
  if (comma == std::string::npos) return std::nullopt;
  const auto x = finiteNumber(text.substr(0, comma));
  const auto y = finiteNumber(text.substr(comma + 1));
  if (!x || !y) return std::nullopt;
  return Vec2(*x, *y);
}

CLI::Validator decimalUnsigned() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        const bool digits = !text.empty() && text.size() <= 20 &&
                            std::all_of(text.begin(), text.end(), [](char c) { return c >= '0' && c <= '9'; });
        bool fits = digits;
        if (digits) {
          try {
            (void)std::stoull(text);
          } catch (const std::exception&) {
            fits = false;
          }
        }
        if (!fits) return fmt::format("expected a non-negative decimal integer, got '{}'", text);
        text.erase(0, std::min(text.find_first_not_of('0'), text.size() - 1));  // "010" -> "10", "00" -> "0"
        return std::string();
      },
      "");
}

CLI::Validator positiveFinite() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        const auto v = finiteNumber(text);
        return v && *v > 0.0 ? std::string() : fmt::format("expected a finite number > 0, got '{}'", text);
      },
      "POSITIVE");
}

CLI::Validator pointXY() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        return finitePoint(text) ? std::string() : fmt::format("expected X,Y with finite numbers, got '{}'", text);
      },
      "X,Y");
}

CLI::Validator oneOf(const std::vector<std::string>& names) {
  const std::string list = fmt::format("{}", fmt::join(names, ", "));
  return CLI::Validator(
      [names, list](std::string& text) -> std::string {
        return std::find(names.begin(), names.end(), text) != names.end()
                   ? std::string()
                   : fmt::format("expected one of {}, got '{}'", list, text);
      },
      "{" + fmt::format("{}", fmt::join(names, "|")) + "}");
}

std::vector<std::string> driveNames() { return {toString(Drive::Kinematic), toString(Drive::Torque)}; }

std::string oneLine(std::string s) {
  std::replace(s.begin(), s.end(), '\n', ' ');
  return s;
}

void progress(const std::string& line) { std::cerr << line << '\n'; }

std::string exitCodeHelp() {
  std::string s = "Exit codes (docs/exit-codes.md):";
  for (const ExitCodeInfo& e : kExitCodes) s += fmt::format("\n  {:>2}  {}: {}", static_cast<int>(e.code), e.name, e.description);
  return s;
}

namespace {
std::atomic<bool> g_interrupt{false};
static_assert(std::atomic<bool>::is_always_lock_free);

extern "C" void onInterrupt(int sig) {
  // A lock-free atomic store: async-signal-safe.
  g_interrupt.store(true, std::memory_order_relaxed);
  std::signal(sig, SIG_DFL);
}
}  // namespace

InterruptOnSignal::InterruptOnSignal() {
  g_interrupt.store(false);
  old_int_ = std::signal(SIGINT, onInterrupt);
  old_term_ = std::signal(SIGTERM, onInterrupt);
}

InterruptOnSignal::~InterruptOnSignal() {
  std::signal(SIGINT, old_int_);
  std::signal(SIGTERM, old_term_);
}

const std::atomic<bool>* InterruptOnSignal::flag() const { return &g_interrupt; }

int reportError(const std::string& program, bool json, int code, const std::string& text) {
  const std::string message = printable(oneLine(text));  // the error contract: one printable line, whatever the source
  std::cerr << program << ": error: " << message << '\n';
  if (json) {
    Json j;
    j["status"] = "error";
    j["exit_code"] = code;
    j["error"] = message;
    std::cout << j.dump(2) << '\n';
  }
  return code;
}

}  // namespace symdock::cli
