// symdock campaign — the runner of a campaign: its runs on threads and over a process group (MPI
// ranks, through an injected Distribution), progress reports, and stop requests.
//
// Determinism. A campaign is a list of runs whose index alone defines the run (its problem, method,
// seed or dispersion draws). Every run's record is computed from that index only and travels as its
// CSV line (handoff/record_codec.hpp), so any split of the indices (threads, ranks) gives the same
// rows; rows are ordered by index, and rank 0 reads every line back into its record (readRecords)
// before any summary, so summaries see the numbers as printed, never in-memory values a rank does
// not have. The one field that differs from run to run is the compute time.
#pragma once

#include "campaign/journal.hpp"
#include "handoff/output_set.hpp"
#include "handoff/record_codec.hpp"

#include <atomic>
#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace symdock {

/// The most threads a campaign runs on (the jobs of its options).
inline constexpr int kMaxCampaignJobs = 256;

/// The process group a campaign runs in. This base class is one process alone; symdock-mpi passes an
/// MPI implementation (apps/mpi_main.cpp). Only the calling thread of the campaign function calls
/// it (never a worker thread).
class Distribution {
 public:
  virtual ~Distribution() = default;
  virtual int rank() const { return 0; }
  virtual int size() const { return 1; }
  /// Rank 0 receives every rank's (index, row) pairs (its own included); the other ranks get an
  /// empty vector. Collective: every rank calls it once per campaign.
  virtual std::vector<std::pair<std::size_t, std::string>> gather(std::vector<std::pair<std::size_t, std::string>> local) {
    return local;
  }
  /// Logical OR of `flag` over the ranks (collective).
  virtual bool anyRank(bool flag) { return flag; }
  /// For progress lines: "1 process", "4 MPI ranks".
  virtual std::string name() const { return "1 process"; }
};

class StopSource;

/// Sees the stop requests of one StopSource (none when default-constructed). Cheap to copy; the
/// source must outlive every campaign given the token.
class StopToken {
 public:
  StopToken() = default;
  bool stopRequested() const noexcept { return flag_ != nullptr && flag_->load(std::memory_order_relaxed); }

 private:
  friend class StopSource;
  explicit StopToken(const std::atomic<bool>* flag) : flag_(flag) {}
  const std::atomic<bool>* flag_ = nullptr;
};

/// Asks running campaigns to stop early: no new run starts, the running ones finish, and the result
/// is marked interrupted with the rows of the runs done. requestStop() is one store to a lock-free
/// atomic, so a signal handler may call it.
class StopSource {
 public:
  StopSource() = default;
  StopSource(const StopSource&) = delete;
  StopSource& operator=(const StopSource&) = delete;
  void requestStop() noexcept { flag_.store(true, std::memory_order_relaxed); }
  bool stopRequested() const noexcept { return flag_.load(std::memory_order_relaxed); }
  StopToken token() const noexcept { return StopToken(&flag_); }

 private:
  static_assert(std::atomic<bool>::is_always_lock_free);
  std::atomic<bool> flag_{false};
};

/// Where a campaign of this rank stands. Reported after every finished run and once at the end.
struct CampaignProgress {
  std::size_t done = 0;      ///< runs of this rank finished
  std::size_t total = 0;     ///< runs of this rank
  double elapsed = 0.0;      ///< [s] since the runs started
  double rate = 0.0;         ///< finished runs per second (done / elapsed)
  double eta = 0.0;          ///< [s] left at that rate (total - done) / rate; NaN while the rate is 0
  bool finished = false;     ///< the last report: no run of this rank is left running
  bool interrupted = false;  ///< with finished: a stop request left runs of this rank unstarted
  std::size_t resumed = 0;   ///< runs of the whole campaign taken from its journal (not counted in done, total)
  int rank = 0, ranks = 1;   ///< of the Distribution
};

/// Called after every finished run, on the thread that ran it, and once with `finished` set on the
/// calling thread. The calls are serialised (never two at once) and the runs wait for them: keep it
/// short. A callback may request a stop (StopSource::requestStop); it must not throw.
using ProgressCallback = std::function<void(const CampaignProgress&)>;

/// What a caller controls of a running campaign besides its options. Every member may be left empty.
struct CampaignControl {
  ProgressCallback progress;              ///< progress reports (none when empty)
  StopToken stop;                         ///< stop requests (none by default)
  Distribution* distribution = nullptr;   ///< the process group, not owned; nullptr: this process alone
};

/// The Distribution of `control`: its own, or the single-process one.
Distribution& distributionOf(const CampaignControl& control);

/// How a campaign ended, apart from its rows. Rank 0 holds the whole campaign's; the other ranks none.
struct CampaignOutcome {
  std::size_t planned = 0;         ///< runs of the whole campaign
  bool interrupted = false;        ///< a stop request (on any rank) left runs unstarted; the rows are the runs done
  bool root = true;                ///< this is rank 0 (only rank 0 has rows and summaries)
  double wall_time = 0.0;          ///< [s] of the runs and the gather
  std::size_t resumed = 0;         ///< runs taken from the journal (journal.resume), included in the rows
  std::string journal;             ///< the directory whose .journal holds the runs; empty without a journal
};

/// The lines of a campaign's runs: each run's record as its CSV line (handoff/record_codec.hpp),
/// the form in which rows travel between ranks and into the journal. Rank 0 holds every rank's.
struct CampaignRows : CampaignOutcome {
  std::string header;              ///< the CSV header line (no line break)
  std::vector<std::size_t> index;  ///< the run index of each row, increasing
  std::vector<std::string> rows;   ///< one CSV line per run done (no line break), ordered by index

  /// The CSV text: the header and the rows, each line ended by '\n'.
  std::string csv() const;
};

/// The records of `lines` (readCsvLine into copies of `shape`, which has the campaign's sizes), so
/// that every rank's records, and the journal's, are the numbers as printed (the file comment).
/// Throws CorruptError for a line that is not such a record.
template <class Record>
std::vector<Record> readRecords(const CampaignRows& lines, const Record& shape) {
  std::vector<Record> out;
  out.reserve(lines.rows.size());
  for (const std::string& line : lines.rows) {
    Record r = shape;
    readCsvLine(line, r);
    out.push_back(std::move(r));
  }
  return out;
}

/// The indices 0..count-1 that `rank` of `size` runs: i % size == rank (round robin, so that the
/// expensive problems of a suite are spread over the ranks).
std::vector<std::size_t> indicesOfRank(std::size_t count, int rank, int size);

/// The journal of a campaign: where (options) and what campaign (identity, its header line).
struct CampaignJournal {
  JournalOptions options;  ///< no journal when options.dir is empty
  CampaignIdentity identity;
};

/// Runs `run(index)` for every index of this rank (indicesOfRank) on `jobs` threads, in increasing
/// index order, then gathers the rows at rank 0. A stop request lets no new run start; the running
/// ones finish, so the runs done on a rank are its first ones. `run` must be thread-safe and a
/// function of the index alone; an exception in it ends the campaign (no new run starts, the
/// exception is rethrown once the running ones are done). Returns the rows without a header.
/// Throws std::invalid_argument for jobs < 1.
///
/// With a journal (campaign/journal.hpp), every rank appends each finished row to its journal file
/// before reporting it. With journal.options.resume, every rank first reads the whole journal (all
/// ranks' files, so the number of ranks may change between sessions; ResumeError for another
/// campaign's) and the indices not in it are split round robin over the ranks (the k-th
/// remaining index on rank k mod size); rank 0 merges the journal's rows with the new ones. Without
/// resume, rank 0 first discards an existing journal. Collective: every rank reads before any
/// writes (Distribution::anyRank as the barrier). The journal stays; writeBenchFiles and
/// writeMontecarloFiles remove it once a completed campaign's files are written.
CampaignRows runCampaign(std::size_t count, int jobs, const std::function<std::string(std::size_t)>& run,
                         const CampaignControl& control, const CampaignJournal& journal = {});

/// An output directory of a campaign: OutputSet::directory(out, probe_file) checked on rank 0 only
/// (the one that writes), its outcome agreed by every rank (collective): the error is rethrown on
/// rank 0 and reported as OutputError on the others, so that no rank enters the campaign alone.
/// Empty on the other ranks.
std::optional<OutputSet> campaignOutput(const std::string& out, const std::string& probe_file, Distribution& distribution);

}  // namespace symdock
