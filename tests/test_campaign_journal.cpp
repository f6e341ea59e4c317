// campaign/journal.hpp and runCampaign's journal, in process: the line format and its CRC, a torn
// last line ignored by the reader and truncated by the next writer, a foreign campaign's journal
// refused (naming the field), damaged complete lines refused, and a stopped campaign resumed: the
// missing runs only are run (a call budget) and the rows equal an uninterrupted campaign's; the
// front ends' output and resume options mapped onto a directory and its journal options.
#include "campaign/journal.hpp"
#include "campaign/runner.hpp"
#include "handoff/checksum.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

using namespace symdock;
namespace fs = std::filesystem;

namespace {

CampaignIdentity identity(std::uint64_t seed = 1, std::size_t runs = 40) {
  CampaignIdentity id;
  id["campaign"] = "test";
  id["problem_sha256"] = sha256Hex("problem");
  id["seed"] = seed;
  id["runs"] = runs;
  return id;
}

std::string row(std::size_t i) { return std::to_string(i) + "," + std::to_string(i * i) + ",x"; }

std::string text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

fs::path scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("symdock_journal_test_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string journalText(const CampaignIdentity& id, std::initializer_list<std::size_t> runs) {
  std::string s = journalHeader(id) + "\n";
  for (std::size_t i : runs) s += journalLine(i, row(i)) + "\n";
  return s;
}

}  // namespace

TEST(CampaignJournal, LineFormatAndCrc) {
  const std::string line = journalLine(7, "7,49,x");
  EXPECT_EQ(line, "7\t7,49,x\t" + crcHex(crc32("7\t7,49,x")));
  EXPECT_EQ(journalHeader(identity()).rfind("symdock-journal 1 {\"campaign\":\"test\"", 0), 0u);
  JournalRuns runs;
  parseJournal(journalText(identity(), {3, 0, 5}), "j", identity(), 40, runs);
  ASSERT_EQ(runs.rows.size(), 3u);
  EXPECT_EQ(runs.rows.at(5), row(5));
  EXPECT_EQ(runs.rows.at(0), row(0));
  EXPECT_EQ(runs.torn, 0u);
  EXPECT_EQ(runs.files, 1u);
}

TEST(CampaignJournal, TornLastLineIgnored) {
  const std::string full = journalText(identity(), {0, 1, 2});
  // Every prefix of the file: the complete lines count, a partial last line is ignored.
  std::size_t previous = 0;
  for (std::size_t n = 0; n <= full.size(); ++n) {
    JournalRuns runs;
    ASSERT_NO_THROW(parseJournal(full.substr(0, n), "j", identity(), 40, runs)) << n;
    std::size_t complete_rows = 0;
    const std::string prefix = full.substr(0, n);
    const std::size_t newlines = static_cast<std::size_t>(std::count(prefix.begin(), prefix.end(), '\n'));
    complete_rows = newlines == 0 ? 0 : newlines - 1;
    EXPECT_EQ(runs.rows.size(), complete_rows) << n;
    EXPECT_EQ(runs.torn, n > 0 && prefix.back() != '\n' ? 1u : 0u) << n;
    EXPECT_GE(runs.rows.size(), previous);
    previous = runs.rows.size();
  }
  EXPECT_EQ(previous, 3u);
}

TEST(CampaignJournal, ForeignCampaignRefusedNamingTheField) {
  JournalRuns runs;
  try {
    parseJournal(journalText(identity(2), {0}), "d/.journal/rank-0.csv", identity(1), 40, runs);
    FAIL() << "accepted another seed's journal";
  } catch (const ResumeError& e) {
    EXPECT_EQ(e.code(), kExitResumeMismatch);
    EXPECT_EQ(static_cast<int>(e.code()), 16);
    const std::string m = e.what();
    EXPECT_NE(m.find("seed is 2 there, 1 here"), std::string::npos) << m;
    EXPECT_NE(m.find("d/.journal"), std::string::npos) << m;
  }
  CampaignIdentity other = identity();
  other["problem_sha256"] = sha256Hex("another problem");
  try {
    parseJournal(journalText(other, {0}), "j", identity(), 40, runs);
    FAIL() << "accepted another problem's journal";
  } catch (const ResumeError& e) {
    EXPECT_NE(std::string(e.what()).find("problem_sha256 differs"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parseJournal(journalText(identity(1, 41), {0}), "j", identity(), 40, runs), ResumeError);
  std::string v2 = journalText(identity(), {0});
  v2.replace(v2.find(" 1 "), 3, " 2 ");
  EXPECT_THROW(parseJournal(v2, "j", identity(), 40, runs), ResumeError);
  EXPECT_TRUE(runs.rows.empty());
}

TEST(CampaignJournal, DamagedCompleteLinesRefused) {
  JournalRuns runs;
  std::string bad_crc = journalText(identity(), {0, 1, 2});
  bad_crc[bad_crc.find("1,1,x")] = '9';  // a changed cell in a complete line
  EXPECT_THROW(parseJournal(bad_crc, "j", identity(), 40, runs), CorruptError);
  EXPECT_THROW(parseJournal("not a journal\n", "j", identity(), 40, runs), CorruptError);
  EXPECT_THROW(parseJournal(journalText(identity(), {39}) + journalLine(40, row(40)) + "\n", "j", identity(), 40, runs), CorruptError);
  EXPECT_THROW(parseJournal(journalHeader(identity()) + "\nno tabs here\n", "j", identity(), 40, runs), CorruptError);
}

TEST(CampaignJournal, WriterTruncatesATornLineAndAppends) {
  const fs::path d = scratch("writer");
  {
    JournalWriter w(d.string(), 3, identity());
    EXPECT_EQ(w.path(), d / ".journal" / "rank-3.csv");
    w.append(4, row(4));
    w.append(9, row(9));
  }
  { std::ofstream(d / ".journal" / "rank-3.csv", std::ios::app) << journalLine(11, row(11)).substr(0, 5); }  // torn
  JournalRuns before = readJournal(d.string(), identity(), 40);
  EXPECT_EQ(before.rows.size(), 2u);
  EXPECT_EQ(before.torn, 1u);
  {
    JournalWriter w(d.string(), 3, identity());  // reopened: the torn part is cut, the header kept
    w.append(12, row(12));
  }
  const std::string t = text(d / ".journal" / "rank-3.csv");
  EXPECT_EQ(t, journalText(identity(), {4, 9, 12}));
  const JournalRuns after = readJournal(d.string(), identity(), 40);
  EXPECT_EQ(after.rows.size(), 3u);
  EXPECT_EQ(after.torn, 0u);
  removeJournal(d.string());
  EXPECT_FALSE(fs::exists(d / ".journal"));
  EXPECT_TRUE(readJournal(d.string(), identity(), 40).rows.empty());
  fs::remove_all(d);
}

TEST(CampaignJournal, StoppedCampaignResumesTheMissingRunsOnly) {
  const std::size_t count = 40;
  const CampaignRows reference = runCampaign(count, 2, row, {});
  const fs::path d = scratch("resume");
  CampaignJournal journal;
  journal.options.dir = d.string();
  journal.identity = identity();
  std::atomic<int> calls{0};
  auto counted = [&](std::size_t i) {
    ++calls;
    return row(i);
  };
  // Session 1: stops once 7 runs are done (2 threads: the running one finishes too).
  StopSource stop;
  CampaignControl control;
  control.stop = stop.token();
  control.progress = [&](const CampaignProgress& p) {
    if (p.done >= 7) stop.requestStop();
  };
  const CampaignRows first = runCampaign(count, 2, counted, control, journal);
  ASSERT_TRUE(first.interrupted);
  const std::size_t done1 = first.rows.size();
  ASSERT_GE(done1, 7u);
  ASSERT_LT(done1, count);
  EXPECT_EQ(readJournal(d.string(), identity(), count).rows.size(), done1);
  // Session 2 (resume, one thread, another stop): only runs not in the journal are called.
  calls = 0;
  StopSource stop2;
  CampaignControl control2;
  control2.stop = stop2.token();
  std::size_t resumed_seen = 0;
  control2.progress = [&](const CampaignProgress& p) {
    resumed_seen = p.resumed;
    if (p.done >= 5) stop2.requestStop();
  };
  CampaignJournal resume = journal;
  resume.options.resume = true;
  const CampaignRows second = runCampaign(count, 1, counted, control2, resume);
  EXPECT_TRUE(second.interrupted);
  EXPECT_EQ(second.resumed, done1);
  EXPECT_EQ(resumed_seen, done1);
  EXPECT_EQ(calls.load(), 5);
  EXPECT_EQ(second.rows.size(), done1 + 5);
  // Session 3: the rest.
  calls = 0;
  const CampaignRows last = runCampaign(count, 3, counted, {}, resume);
  EXPECT_FALSE(last.interrupted);
  EXPECT_EQ(static_cast<std::size_t>(calls.load()), count - done1 - 5);
  EXPECT_EQ(last.resumed, done1 + 5);
  EXPECT_EQ(last.rows, reference.rows);
  EXPECT_EQ(last.index, reference.index);
  EXPECT_EQ(last.journal, d.string());
  // A fresh campaign (no resume) into the same directory discards the journal and runs everything.
  calls = 0;
  const CampaignRows fresh = runCampaign(count, 2, counted, {}, journal);
  EXPECT_EQ(static_cast<std::size_t>(calls.load()), count);
  EXPECT_EQ(fresh.rows, reference.rows);
  // Resuming with another identity is refused before any run.
  calls = 0;
  CampaignJournal other = resume;
  other.identity = identity(5);
  EXPECT_THROW(runCampaign(count, 2, counted, {}, other), ResumeError);
  EXPECT_EQ(calls.load(), 0);
  fs::remove_all(d);
}

TEST(CampaignJournal, FrontEndDirectoryAndJournalOptions) {
  const CampaignDirectory none = campaignDirectory("", "", "--out", "--resume");
  EXPECT_EQ(none.out, "");
  EXPECT_EQ(none.journal.dir, "");
  EXPECT_FALSE(none.journal.resume);
  const CampaignDirectory out = campaignDirectory("d/mc", "", "--out", "--resume");
  EXPECT_EQ(out.out, "d/mc");
  EXPECT_EQ(out.journal.dir, "d/mc");  // journaled, an old journal discarded
  EXPECT_FALSE(out.journal.resume);
  const CampaignDirectory resume = campaignDirectory("", "d/mc", "--out", "--resume");
  EXPECT_EQ(resume.out, "d/mc");  // resume alone writes into its directory
  EXPECT_EQ(resume.journal.dir, "d/mc");
  EXPECT_TRUE(resume.journal.resume);
  const CampaignDirectory both = campaignDirectory("d/mc/", "d/./mc", "--out", "--resume");
  EXPECT_EQ(both.out, "d/./mc");
  EXPECT_TRUE(both.journal.resume);
  try {
    campaignDirectory("d/other", "d/mc", "out", "resume");
    FAIL() << "accepted two directories";
  } catch (const UsageError& e) {
    EXPECT_EQ(std::string(e.what()), "out d/other and resume d/mc name different directories (resume alone writes into its directory)");
  }
}
