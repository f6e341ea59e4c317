#include "campaign/runner.hpp"

#include "problems/errors.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <thread>

namespace symdock {

Distribution& distributionOf(const CampaignControl& control) {
  static Distribution single;
  return control.distribution ? *control.distribution : single;
}

std::string CampaignRows::csv() const {
  std::string s = header + "\n";
  for (const std::string& row : rows) s += row + "\n";
  return s;
}

std::vector<std::size_t> indicesOfRank(std::size_t count, int rank, int size) {
  std::vector<std::size_t> out;
  for (std::size_t i = static_cast<std::size_t>(rank); i < count; i += static_cast<std::size_t>(size)) out.push_back(i);
  return out;
}

namespace {

/// The journal's runs (resume) or none, with the journal discarded (no resume), agreed by every
/// rank before any of them writes to it.
JournalRuns openJournal(std::size_t count, const CampaignJournal& journal, Distribution& dist) {
  JournalRuns found;
  std::exception_ptr error;
  try {
    if (journal.options.resume) {
      found = readJournal(journal.options.dir, journal.identity, count);
    } else if (dist.rank() == 0) {
      removeJournal(journal.options.dir);
    }
  } catch (...) {
    error = std::current_exception();
  }
  if (dist.anyRank(static_cast<bool>(error))) {  // also the barrier: every rank has read the journal
    if (error) std::rethrow_exception(error);
    throw OutputError("another rank cannot read the journal in " + journalDir(journal.options.dir).string());
  }
  return found;
}

}  // namespace

CampaignRows runCampaign(std::size_t count, int jobs, const std::function<std::string(std::size_t)>& run,
                         const CampaignControl& control, const CampaignJournal& journal) {
  if (jobs < 1) throw std::invalid_argument(fmt::format("runCampaign: jobs must be >= 1, got {}", jobs));
  Distribution& dist = distributionOf(control);
  const bool journaled = !journal.options.dir.empty();
  JournalRuns done_before;
  std::optional<JournalWriter> writer;
  std::vector<std::size_t> mine;
  if (journaled) {
    done_before = openJournal(count, journal, dist);
    std::vector<std::size_t> left;
    for (std::size_t i = 0; i < count; ++i) {
      if (done_before.rows.count(i) == 0) left.push_back(i);
    }
    for (std::size_t k : indicesOfRank(left.size(), dist.rank(), dist.size())) mine.push_back(left[k]);
    std::exception_ptr error;
    try {
      writer.emplace(journal.options.dir, dist.rank(), journal.identity);
    } catch (...) {
      error = std::current_exception();
    }
    if (dist.anyRank(static_cast<bool>(error))) {
      if (error) std::rethrow_exception(error);
      throw OutputError("another rank cannot write its journal in " + journalDir(journal.options.dir).string());
    }
  } else {
    mine = indicesOfRank(count, dist.rank(), dist.size());
  }

  std::mutex mutex;
  std::vector<std::pair<std::size_t, std::string>> rows;
  std::size_t next = 0;
  std::exception_ptr error;
  const auto t0 = std::chrono::steady_clock::now();

  auto report = [&](bool finished) {  // under the mutex, or after the workers are joined
    if (!control.progress) return;
    CampaignProgress p;
    p.done = rows.size();
    p.total = mine.size();
    p.elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    p.rate = p.elapsed > 0.0 ? static_cast<double>(p.done) / p.elapsed : 0.0;
    p.eta = p.rate > 0.0 ? static_cast<double>(p.total - p.done) / p.rate : std::nan("");
    p.finished = finished;
    p.interrupted = finished && next < mine.size();
    p.rank = dist.rank();
    p.ranks = dist.size();
    p.resumed = done_before.rows.size();
    control.progress(p);
  };

  auto worker = [&] {
    for (;;) {
      std::size_t index = 0;
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (next >= mine.size() || error || control.stop.stopRequested()) return;
        index = mine[next++];
      }
      std::string row;
      std::exception_ptr e;
      try {
        row = run(index);
      } catch (...) {
        e = std::current_exception();
      }
      std::lock_guard<std::mutex> lock(mutex);
      if (!e && writer) {
        try {
          writer->append(index, row);
        } catch (...) {
          e = std::current_exception();
        }
      }
      if (e) {
        if (!error) error = e;
      } else {
        rows.emplace_back(index, std::move(row));
        report(false);
      }
    }
  };
  const std::size_t threads = std::clamp<std::size_t>(static_cast<std::size_t>(jobs), 1, std::max<std::size_t>(mine.size(), 1));
  if (threads == 1) {
    worker();  // on the calling thread
  } else {
    std::vector<std::thread> pool;
    for (std::size_t k = 0; k < threads; ++k) pool.emplace_back(worker);
    for (std::thread& t : pool) t.join();
  }
  if (error) std::rethrow_exception(error);
  report(true);

  CampaignRows out;
  out.planned = count;
  out.root = dist.rank() == 0;
  out.interrupted = dist.anyRank(next < mine.size());
  writer.reset();
  std::vector<std::pair<std::size_t, std::string>> all = dist.gather(std::move(rows));
  if (out.root) {
    for (auto& [i, row] : done_before.rows) all.emplace_back(i, std::move(row));
  }
  out.resumed = done_before.rows.size();
  if (journaled) out.journal = journal.options.dir;
  std::sort(all.begin(), all.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (auto& [i, row] : all) {
    out.index.push_back(i);
    out.rows.push_back(std::move(row));
  }
  out.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

std::optional<OutputSet> campaignOutput(const std::string& out, const std::string& probe_file, Distribution& distribution) {
  std::optional<OutputSet> set;
  std::exception_ptr error;
  if (distribution.rank() == 0) {
    try {
      set = OutputSet::directory(out, probe_file);
    } catch (...) {
      error = std::current_exception();
    }
  }
  if (distribution.anyRank(static_cast<bool>(error))) {
    if (error) std::rethrow_exception(error);
    throw OutputError("rank 0 cannot write the output directory");
  }
  return set;
}

}  // namespace symdock
