// symdock campaign — the journal of a running campaign: each finished run appended as one durable
// line to DIR/.journal/rank-K.csv (K: the rank), so that a campaign stopped by a signal, SIGKILL, a
// lost node or a lost MPI rank continues from the runs it finished (`--resume DIR`). The format:
// docs/file-formats.md (the campaign journal); the behaviour: docs/commands.md (bench, resuming).
//
// A journal file is a header line "symdock-journal 1 <identity>" (the campaign's identity as
// one-line JSON), then one line per finished run: "<index>\t<row>\t<crc>", where crc is
// crcHex(crc32("<index>\t<row>")). Each line is one write(2) on an O_APPEND descriptor as its run
// finishes, so the death of the process (a signal, SIGKILL, an out-of-memory kill, a lost MPI rank)
// loses at most the runs in flight and leaves at most one torn line: the last one, without its line
// break, which the reader ignores and the next writer truncates. The file is synced to disk
// (fdatasync) at most every kJournalSyncInterval seconds and when it is closed, so a crash of the
// machine itself loses at most the runs of that interval (a sync per run costs more than a
// Table 1 run: docs/benchmarks.md).
#pragma once

#include "problems/errors.hpp"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstddef>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>

namespace symdock {

/// The version in a journal's header line.
inline constexpr int kJournalVersion = 1;
/// [s] the longest a journal line waits for its fdatasync.
inline constexpr double kJournalSyncInterval = 1.0;

/// `--resume DIR` on a journal of another campaign (other problem or suite files, seeds, run
/// count, dispersions or columns): exit code kExitResumeMismatch.
class ResumeError : public Error {
 public:
  explicit ResumeError(std::string_view message) : Error(kExitResumeMismatch, message) {}
};

/// What decides a campaign's rows: a JSON object of its inputs (the kind of campaign, content
/// hashes of its problem files, seeds, run count, dispersions, the CSV header). Two campaigns with
/// equal identities compute equal rows for every run index (apart from their timing cells).
using CampaignIdentity = nlohmann::ordered_json;

/// Whether and where a campaign journals its finished runs (the library side of --out / --resume).
struct JournalOptions {
  std::string dir;      ///< the campaign's output directory: the journal is dir/.journal. Empty: no journal
  bool resume = false;  ///< take the finished runs of dir/.journal (the same campaign, else ResumeError); false: discard it
};

/// Where a campaign front end writes and journals: its output directory and journal options.
struct CampaignDirectory {
  std::string out;         ///< the output directory; empty: no files, no journal
  JournalOptions journal;  ///< journal.dir == out
};

/// The directory of a front end's output option `out` and resume option `resume` (either may be
/// empty): `out`, or `resume` when only it is given (resume alone writes into its directory); a
/// journal in that directory whenever there is one, resumed when `resume` is given. Throws
/// UsageError when both are given and name different directories (compared lexically normalised,
/// a trailing '/' ignored); the message calls them `out_name` and `resume_name` (the CLI's --out and
/// --resume, the Python module's out and resume).
CampaignDirectory campaignDirectory(const std::string& out, const std::string& resume, std::string_view out_name,
                                    std::string_view resume_name);

/// The runs found in a journal.
struct JournalRuns {
  std::map<std::size_t, std::string> rows;  ///< run index -> its row (the first line of an index wins)
  std::size_t files = 0;                    ///< journal files read
  std::size_t torn = 0;                     ///< torn last lines ignored
};

/// dir/.journal
std::filesystem::path journalDir(const std::string& dir);
/// dir/.journal/rank-<rank>.csv
std::filesystem::path journalFile(const std::string& dir, int rank);

/// The header line of a journal of `identity` (no line break).
std::string journalHeader(const CampaignIdentity& identity);
/// The journal line of run `index` (no line break).
std::string journalLine(std::size_t index, const std::string& row);

/// Adds the runs of one journal file's `text` (`name` for messages) to `into`. A text without a
/// complete line, or whose last line has no line break, is torn there: that part is ignored. Throws
/// ResumeError when the header is of another campaign (naming the first field that differs, or the
/// version), CorruptError for a complete line that is not a journal line (bad header, CRC
/// mismatch, malformed) or a run index >= `count`.
void parseJournal(const std::string& text, const std::string& name, const CampaignIdentity& identity, std::size_t count,
                  JournalRuns& into);

/// The runs of every dir/.journal/rank-*.csv (parseJournal on each, in name order); none when
/// there is no journal. Throws as parseJournal, and OutputError for a file that cannot be read.
JournalRuns readJournal(const std::string& dir, const CampaignIdentity& identity, std::size_t count);

/// Removes dir/.journal and everything in it (nothing when it does not exist). Throws OutputError.
void removeJournal(const std::string& dir);

/// One rank's journal file, open for appending. Creates dir/.journal (and dir) when missing;
/// truncates a torn last line; writes (and syncs) the header when the file is new or empty.
/// Throws OutputError naming the file. Not thread-safe: the caller serialises append().
class JournalWriter {
 public:
  JournalWriter(const std::string& dir, int rank, const CampaignIdentity& identity);
  ~JournalWriter();
  JournalWriter(const JournalWriter&) = delete;
  JournalWriter& operator=(const JournalWriter&) = delete;
  /// Appends run `index`'s line in one write, synced to disk when the last sync is
  /// kJournalSyncInterval old. Throws OutputError.
  void append(std::size_t index, const std::string& row);
  const std::filesystem::path& path() const { return path_; }

 private:
  void writeAll(const std::string& bytes, bool sync);
  std::filesystem::path path_;
  int fd_ = -1;
  std::chrono::steady_clock::time_point last_sync_{};
};

}  // namespace symdock
