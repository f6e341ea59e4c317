#include "campaign_common.hpp"

#include "cli_common.hpp"

#include "kinematics/chain.hpp"
#include "kinematics/symmetric_model.hpp"
#include "planner/collision.hpp"

#include <boost/math/distributions/normal.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <csignal>
#include <exception>
#include <filesystem>
#include <limits>
#include <mutex>
#include <sstream>
#include <thread>

namespace symdock::cli {

namespace fs = std::filesystem;

namespace {

std::unique_ptr<Distribution>& distributionSlot() {
  static std::unique_ptr<Distribution> d = std::make_unique<Distribution>();
  return d;
}

// Ctrl-C: the handler only sets the flag (async-signal-safe) and restores the default action, so a
// second signal ends the process.
volatile std::sig_atomic_t g_signal = 0;

extern "C" void onSignal(int sig) {
  g_signal = sig;
  std::signal(sig, SIG_DFL);
}

std::string duration(double s) {
  if (!std::isfinite(s)) return "?";
  if (s < 90.0) return fmt::format("{:.0f} s", s);
  if (s < 5400.0) return fmt::format("{:.1f} min", s / 60.0);
  return fmt::format("{:.1f} h", s / 3600.0);
}

}  // namespace

std::mutex& planMutex() {
  static std::mutex m;
  return m;
}

Distribution& distribution() { return *distributionSlot(); }
void setDistribution(std::unique_ptr<Distribution> d) { distributionSlot() = std::move(d); }

std::optional<OutputSet> campaignOutput(const std::string& out, const std::string& probe_file) {
  Distribution& dist = distribution();
  std::optional<OutputSet> set;
  std::exception_ptr error;
  if (dist.rank() == 0 && !out.empty()) {
    try {
      set = OutputSet::directory(out, probe_file);
    } catch (...) {
      error = std::current_exception();
    }
  }
  if (dist.anyRank(static_cast<bool>(error))) {
    if (error) std::rethrow_exception(error);
    throw OutputError("rank 0 cannot write the output directory");
  }
  return set;
}

std::vector<std::size_t> indicesOfRank(std::size_t count, int rank, int size) {
  std::vector<std::size_t> out;
  for (std::size_t i = static_cast<std::size_t>(rank); i < count; i += static_cast<std::size_t>(size)) out.push_back(i);
  return out;
}

std::vector<std::pair<std::size_t, std::string>> runCampaign(const std::string& label, std::size_t count, int jobs,
                                                             const std::function<std::string(std::size_t)>& run,
                                                             bool* interrupted) {
  Distribution& dist = distribution();
  const std::vector<std::size_t> mine = indicesOfRank(count, dist.rank(), dist.size());
  const std::string who = dist.size() > 1 ? fmt::format("{} (rank {} of {})", label, dist.rank(), dist.size()) : label;

  g_signal = 0;
  auto old_int = std::signal(SIGINT, onSignal);
  auto old_term = std::signal(SIGTERM, onSignal);

  std::mutex mutex;
  std::condition_variable cv;
  std::vector<std::pair<std::size_t, std::string>> rows;
  std::size_t next = 0, done = 0;
  int active = 0;
  std::exception_ptr error;
  const auto t0 = std::chrono::steady_clock::now();
  auto last_print = t0 - std::chrono::seconds(10);

  auto report = [&](bool final_line) {  // under the mutex
    const auto now = std::chrono::steady_clock::now();
    if (!final_line && now - last_print < std::chrono::seconds(1)) return;
    last_print = now;
    const double elapsed = std::chrono::duration<double>(now - t0).count();
    const double rate = elapsed > 0.0 ? static_cast<double>(done) / elapsed : 0.0;
    const double eta = rate > 0.0 ? static_cast<double>(mine.size() - done) / rate : std::nan("");
    progress(fmt::format("{}: {}/{} runs, {:.2f} runs/s, elapsed {}, ETA {}", who, done, mine.size(), rate,
                         duration(elapsed), final_line ? "0 s" : duration(eta)));
  };

  auto worker = [&] {
    for (;;) {
      std::size_t index = 0;
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (next >= mine.size() || g_signal != 0 || error) return;
        index = mine[next++];
        ++active;
      }
      std::string row;
      std::exception_ptr e;
      try {
        row = run(index);
      } catch (...) {
        e = std::current_exception();
      }
      {
        std::lock_guard<std::mutex> lock(mutex);
        --active;
        if (e) {
          if (!error) error = e;
        } else {
          rows.emplace_back(index, std::move(row));
          ++done;
          report(false);
        }
      }
      cv.notify_all();
    }
  };
  const int threads = std::max(1, std::min<int>(jobs, static_cast<int>(std::max<std::size_t>(mine.size(), 1))));
  std::vector<std::thread> pool;
  for (int k = 0; k < threads; ++k) pool.emplace_back(worker);
  for (std::thread& t : pool) t.join();
  std::signal(SIGINT, old_int);
  std::signal(SIGTERM, old_term);
  if (error) std::rethrow_exception(error);
  {
    std::lock_guard<std::mutex> lock(mutex);
    report(true);
  }
  const bool local_interrupt = g_signal != 0;
  if (local_interrupt) progress(fmt::format("{}: interrupted after {} of {} runs", who, done, mine.size()));
  *interrupted = dist.anyRank(local_interrupt);
  std::vector<std::pair<std::size_t, std::string>> all = dist.gather(std::move(rows));
  std::sort(all.begin(), all.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  return all;
}

// ---------------------------------------------------------------------------------------------

std::string cell(double v) {
  if (std::isnan(v)) return "";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return fmt::format("{:.10g}", v);
}

std::string cell(const std::optional<double>& v) { return v ? cell(*v) : std::string(); }

std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::string item;
  std::stringstream ss(line);
  while (std::getline(ss, item, ',')) out.push_back(item);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

double cellNumber(const std::string& c) {
  if (c.empty()) return std::nan("");
  if (c == "inf") return std::numeric_limits<double>::infinity();
  if (c == "-inf") return -std::numeric_limits<double>::infinity();
  return std::stod(c);
}

CsvTable::CsvTable(const std::string& header, const std::vector<std::string>& lines) {
  const std::vector<std::string> names = splitCsv(header);
  for (std::size_t i = 0; i < names.size(); ++i) {
    std::string name = names[i];
    const auto space = name.find(" [");  // "time [s]" -> "time"
    if (space != std::string::npos) name = name.substr(0, space);
    columns_[name] = i;
  }
  for (const std::string& line : lines) {
    rows_.push_back(splitCsv(line));
    if (rows_.back().size() != names.size()) {
      throw std::logic_error(fmt::format("campaign row with {} cells, header has {}: {}", rows_.back().size(), names.size(), line));
    }
  }
}

const std::string& CsvTable::text(std::size_t row, const std::string& column) const {
  const auto it = columns_.find(column);
  if (it == columns_.end()) throw std::logic_error("campaign table: no column " + column);
  return rows_.at(row).at(it->second);
}

// ---------------------------------------------------------------------------------------------

double quantile(std::vector<double> values, double p) {
  values.erase(std::remove_if(values.begin(), values.end(), [](double v) { return !std::isfinite(v); }), values.end());
  if (values.empty()) return std::nan("");
  std::sort(values.begin(), values.end());
  const double h = (static_cast<double>(values.size()) - 1.0) * std::clamp(p, 0.0, 1.0);
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, values.size() - 1);
  return values[lo] + (h - static_cast<double>(lo)) * (values[hi] - values[lo]);
}

double maxFinite(const std::vector<double>& values) {
  double m = std::nan("");
  for (double v : values) {
    if (std::isfinite(v) && !(m >= v)) m = v;
  }
  return m;
}

Interval wilsonInterval(std::size_t k, std::size_t n, double confidence) {
  if (n == 0) return {};
  const double z = boost::math::quantile(boost::math::normal_distribution<double>(), 0.5 + 0.5 * confidence);
  const double nn = static_cast<double>(n), phat = static_cast<double>(k) / nn, z2 = z * z;
  const double centre = (phat + z2 / (2.0 * nn)) / (1.0 + z2 / nn);
  const double half = z / (1.0 + z2 / nn) * std::sqrt(phat * (1.0 - phat) / nn + z2 / (4.0 * nn * nn));
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

// ---------------------------------------------------------------------------------------------

double traceClearance(const DockingProblem& problem, const std::vector<Points2>& points, const std::vector<VecX>& theta) {
  const CollisionModel cmodel(problem);
  if (cmodel.numPairs() == 0) return std::numeric_limits<double>::infinity();
  CollisionData cdata(cmodel);
  const SymmetricModel& model = cmodel.model;
  const int n = problem.chain.numLinks();
  Points2 Psym(2, n + 1);
  VecX q(model.N);
  double c_min = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < points.size(); ++i) {
    symmetricJoints(n, theta[i], q);
    fullChainPoints(model, q, Psym);
    const double delta = (points[i] - Psym).colwise().norm().maxCoeff();
    const ClearanceSummary cs = clearanceSummary(cmodel, cdata, q);
    c_min = std::min(c_min, std::min(cs.obstacle - delta, cs.self - 2.0 * delta));
  }
  return c_min;
}

std::vector<std::string> expandSuite(const std::vector<std::string>& args) {
  std::vector<std::string> files;
  for (const std::string& a : args) {
    std::error_code ec;
    if (fs::is_directory(a, ec)) {
      std::vector<std::string> here;
      for (const auto& e : fs::directory_iterator(a, ec)) {
        if (e.is_regular_file() && e.path().extension() == ".yaml") here.push_back(e.path().string());
      }
      if (here.empty()) throw UsageError(fmt::format("SUITE {}: no *.yaml problem files in this folder", a));
      std::sort(here.begin(), here.end());
      files.insert(files.end(), here.begin(), here.end());
    } else if (fs::exists(a, ec)) {
      files.push_back(a);
    } else {
      throw UsageError(fmt::format("SUITE {}: no such file or folder", a));
    }
  }
  return files;
}

}  // namespace symdock::cli
