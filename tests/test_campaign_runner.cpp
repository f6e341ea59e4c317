// campaign/runner.hpp with a synthetic run function (no flight): rows ordered by index for any
// number of threads, the round robin over ranks, progress reports, a stop requested from the
// progress callback (exactly the first runs done, interrupted), and an exception in a run.
#include "campaign/runner.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include <atomic>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

using namespace symdock;

namespace {

std::string row(std::size_t i) { return std::to_string(i) + "," + std::to_string(i * i); }

/// Rank `rank` of `size` ranks in one process: gather returns the local rows (the other ranks'
/// rows are not there), anyRank the local flag.
class FakeRank : public Distribution {
 public:
  FakeRank(int rank, int size) : rank_(rank), size_(size) {}
  int rank() const override { return rank_; }
  int size() const override { return size_; }

 private:
  int rank_, size_;
};

}  // namespace

TEST(CampaignRunner, RowsOrderedByIndexForAnyNumberOfThreads) {
  for (const int jobs : {1, 2, 4, 64}) {
    const CampaignRows r = runCampaign(23, jobs, row, {});
    ASSERT_EQ(r.rows.size(), 23u) << jobs;
    for (std::size_t i = 0; i < 23; ++i) {
      EXPECT_EQ(r.index[i], i);
      EXPECT_EQ(r.rows[i], row(i));
    }
    EXPECT_FALSE(r.interrupted);
    EXPECT_TRUE(r.root);
    EXPECT_EQ(r.planned, 23u);
  }
  EXPECT_TRUE(runCampaign(0, 2, row, {}).rows.empty());
  EXPECT_THROW(runCampaign(3, 0, row, {}), std::invalid_argument);
}

TEST(CampaignRunner, RoundRobinOverRanks) {
  EXPECT_EQ(indicesOfRank(7, 0, 3), (std::vector<std::size_t>{0, 3, 6}));
  EXPECT_EQ(indicesOfRank(7, 2, 3), (std::vector<std::size_t>{2, 5}));
  EXPECT_TRUE(indicesOfRank(2, 2, 3).empty());
  FakeRank rank1(1, 3);
  CampaignControl control;
  control.distribution = &rank1;
  std::size_t reported_total = 0;
  control.progress = [&](const CampaignProgress& p) {
    reported_total = p.total;
    EXPECT_EQ(p.rank, 1);
    EXPECT_EQ(p.ranks, 3);
  };
  const CampaignRows r = runCampaign(8, 2, row, control);
  EXPECT_FALSE(r.root);
  EXPECT_EQ(r.index, (std::vector<std::size_t>{1, 4, 7}));  // FakeRank gathers its own rows only
  EXPECT_EQ(reported_total, 3u);
}

TEST(CampaignRunner, ProgressAfterEveryRunAndOnceAtTheEnd) {
  std::vector<CampaignProgress> reports;
  CampaignControl control;
  control.progress = [&](const CampaignProgress& p) { reports.push_back(p); };  // serialised: no lock needed
  runCampaign(10, 3, row, control);
  ASSERT_EQ(reports.size(), 11u);
  for (std::size_t k = 0; k < 10; ++k) {
    EXPECT_EQ(reports[k].done, k + 1);
    EXPECT_EQ(reports[k].total, 10u);
    EXPECT_FALSE(reports[k].finished);
    EXPECT_GE(reports[k].elapsed, 0.0);
  }
  EXPECT_TRUE(reports.back().finished);
  EXPECT_FALSE(reports.back().interrupted);
  EXPECT_EQ(reports.back().done, 10u);
}

TEST(CampaignRunner, StopFromTheProgressCallbackKeepsTheFirstRuns) {
  for (const std::size_t k : {std::size_t{1}, std::size_t{4}, std::size_t{9}}) {
    StopSource stop;
    CampaignControl control;
    control.stop = stop.token();
    bool final_interrupted = false;
    control.progress = [&](const CampaignProgress& p) {
      if (p.done == k) stop.requestStop();
      if (p.finished) final_interrupted = p.interrupted;
    };
    // One thread: no run is in flight when the callback stops the campaign, so exactly k are done.
    const CampaignRows r = runCampaign(10, 1, row, control);
    ASSERT_EQ(r.rows.size(), k);
    for (std::size_t i = 0; i < k; ++i) EXPECT_EQ(r.rows[i], row(i));
    EXPECT_TRUE(r.interrupted);
    EXPECT_TRUE(final_interrupted);
  }
  // Several threads: the runs in flight finish, so the runs done are still the first ones.
  StopSource stop;
  CampaignControl control;
  control.stop = stop.token();
  control.progress = [&](const CampaignProgress& p) {
    if (p.done == 5) stop.requestStop();
  };
  const CampaignRows r = runCampaign(100, 4, row, control);
  ASSERT_GE(r.rows.size(), 5u);
  ASSERT_LE(r.rows.size(), 5u + 3u);
  for (std::size_t i = 0; i < r.rows.size(); ++i) EXPECT_EQ(r.index[i], i);
  EXPECT_TRUE(r.interrupted);
}

TEST(CampaignRunner, StopAfterTheLastRunIsNotAnInterruption) {
  StopSource stop;
  CampaignControl control;
  control.stop = stop.token();
  control.progress = [&](const CampaignProgress& p) {
    if (p.done == 6) stop.requestStop();
  };
  const CampaignRows r = runCampaign(6, 2, row, control);
  EXPECT_EQ(r.rows.size(), 6u);
  EXPECT_FALSE(r.interrupted);
  // A stop requested before the start runs nothing.
  StopSource early;
  early.requestStop();
  CampaignControl c2;
  c2.stop = early.token();
  const CampaignRows none = runCampaign(6, 2, row, c2);
  EXPECT_TRUE(none.rows.empty());
  EXPECT_TRUE(none.interrupted);
}

TEST(CampaignRunner, AnExceptionInARunEndsTheCampaign) {
  std::atomic<int> started{0};
  auto run = [&](std::size_t i) -> std::string {
    ++started;
    if (i == 3) throw std::runtime_error("run 3 failed");
    // A run takes 1 ms, so that the other thread cannot finish all 1000 of them while the failing
    // one is descheduled on a loaded machine (it then needs a second; the failure stops it at once).
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    return row(i);
  };
  EXPECT_THROW(runCampaign(1000, 2, run, {}), std::runtime_error);
  EXPECT_LT(started.load(), 1000);  // no new run starts after the failure
}
