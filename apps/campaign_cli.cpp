#include "campaign_cli.hpp"

#include "cli_common.hpp"

#include <fmt/format.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>

namespace symdock::cli {

namespace {

std::atomic<StopSource*> g_stop{nullptr};
static_assert(std::atomic<StopSource*>::is_always_lock_free);

extern "C" void onSignal(int sig) {
  // Lock-free atomic loads and stores only: async-signal-safe.
  if (StopSource* s = g_stop.load()) s->requestStop();
  std::signal(sig, SIG_DFL);
}

std::string duration(double s) {
  if (!std::isfinite(s)) return "?";
  if (s < 90.0) return fmt::format("{:.0f} s", s);
  if (s < 5400.0) return fmt::format("{:.1f} min", s / 60.0);
  return fmt::format("{:.1f} h", s / 3600.0);
}

}  // namespace

ProgressCallback progressPrinter(const std::string& label) {
  auto last = std::make_shared<std::chrono::steady_clock::time_point>(std::chrono::steady_clock::now() - std::chrono::seconds(10));
  return [label, last](const CampaignProgress& p) {
    const auto now = std::chrono::steady_clock::now();
    if (!p.finished && now - *last < std::chrono::seconds(1)) return;
    *last = now;
    const std::string who = p.ranks > 1 ? fmt::format("{} (rank {} of {})", label, p.rank, p.ranks) : label;
    progress(fmt::format("{}: {}/{} runs, {:.2f} runs/s, elapsed {}, ETA {}", who, p.done, p.total, p.rate,
                         duration(p.elapsed), p.finished ? "0 s" : duration(p.eta)));
    if (p.interrupted) progress(fmt::format("{}: interrupted after {} of {} runs", who, p.done, p.total));
  };
}

StopOnSignal::StopOnSignal() {
  g_stop.store(&stop_);
  old_int_ = std::signal(SIGINT, onSignal);
  old_term_ = std::signal(SIGTERM, onSignal);
}

StopOnSignal::~StopOnSignal() {
  std::signal(SIGINT, old_int_);
  std::signal(SIGTERM, old_term_);
  g_stop.store(nullptr);
}

std::optional<OutputSet> campaignOutputOf(const std::string& out, const std::string& probe_file, Distribution& distribution) {
  if (out.empty()) return std::nullopt;
  return campaignOutput(out, probe_file, distribution);
}

}  // namespace symdock::cli
