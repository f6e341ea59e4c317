// symdock CLI — campaign plumbing shared by `bench` and `montecarlo` (and symdock-mpi): the process
// group a campaign runs in (one process, or MPI ranks), the parallel runner (threads for --jobs,
// progress on stderr, Ctrl-C), CSV cells, sample statistics, and the flight measurements both
// campaigns report (contact state, certified clearance of the true chain).
//
// Determinism. A campaign is a list of runs whose index alone defines the run (its problem, method,
// seed or dispersion draws). Every run's row is a CSV line computed from that index only, so any
// split of the indices (threads, MPI ranks) gives the same rows; rows are ordered by index and every
// summary is computed from the rows' text (the numbers as printed), never from in-memory values a
// rank does not have. The one column that differs from run to run is the compute time.
#pragma once

#include "handoff/output_set.hpp"

#include "kinematics/types.hpp"
#include "problems/problem.hpp"

#include <atomic>
#include <cstddef>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace symdock::cli {

/// Where a campaign's runs execute. The default is this process alone; symdock-mpi installs an MPI
/// implementation (mpi_main.cpp) before the command runs.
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
  virtual std::string name() const { return "1 process"; }
};

/// The campaign distribution of this process (a single-process one unless setDistribution was called).
Distribution& distribution();
void setDistribution(std::unique_ptr<Distribution> d);

/// `--out DIR` of a campaign: OutputSet::directory(out, probe_file) checked on rank 0 only (the one that
/// writes), its outcome agreed by every rank: the error is rethrown on rank 0 and reported as
/// OutputError on the others, so that no rank enters the campaign alone. Empty `out`: none.
std::optional<OutputSet> campaignOutput(const std::string& out, const std::string& probe_file);

/// The indices 0..count-1 this rank runs: i % size == rank (round robin, so that the expensive
/// problems of a suite are spread over the ranks).
std::vector<std::size_t> indicesOfRank(std::size_t count, int rank, int size);

/// Runs `run(index)` for every index of this rank on `jobs` threads, prints progress on stderr
/// (runs done, rate, ETA, at most once a second and at the end), then gathers the rows at rank 0
/// (Distribution::gather) and returns them ordered by index (empty on the other ranks).
/// Ctrl-C (SIGINT) or SIGTERM: no new run starts, the running ones finish, and *interrupted is set;
/// the rows done so far are returned (the caller writes complete files of them). A second signal
/// ends the process at once (the default action; no output file is ever partial: they are written
/// atomically). `run` must be thread-safe; an exception in it ends the campaign (rethrown).
std::vector<std::pair<std::size_t, std::string>> runCampaign(const std::string& label, std::size_t count, int jobs,
                                                             const std::function<std::string(std::size_t)>& run,
                                                             bool* interrupted);

/// Held around every plan() of a campaign: plan() is not safe to run on two threads at once because
/// Ipopt's linear solver is not. Debian's sequential MUMPS 5.5.1 keeps the state of its load module
/// (dmumps_load) in Fortran module variables, i.e. process globals: two factorizations at once crash
/// (SIGSEGV in dmumps_upper_predict, seen with `bench --jobs 2`). The flights (CVODES, one context per
/// simulation) run in parallel. Under the lock OMPL is never entered from two threads either: its
/// random sources are seeded per call (planner/sampling.hpp), but QuietOmpl swaps OMPL's process-wide
/// output handler, a benign race at worst. MPI ranks are processes and need no lock. (The narrower
/// fix is a lock around Ipopt's OptimizeNLP in planner/ipopt_solver.cpp.)
std::mutex& planMutex();

// ---------------------------------------------------------------------------------------------
// CSV rows

/// A number as a CSV cell: %.10g, "" for NaN (not applicable), "inf"/"-inf".
std::string cell(double v);
/// An optional number: "" when absent.
std::string cell(const std::optional<double>& v);
/// Splits one CSV line at commas (the cells of symdock's files never contain commas or quotes).
std::vector<std::string> splitCsv(const std::string& line);
/// The cell as a number; NaN for "" (not applicable).
double cellNumber(const std::string& c);

/// Columns of a CSV text read back by name (header row first).
class CsvTable {
 public:
  CsvTable(const std::string& header, const std::vector<std::string>& lines);
  std::size_t rows() const { return rows_.size(); }
  const std::string& text(std::size_t row, const std::string& column) const;
  double number(std::size_t row, const std::string& column) const { return cellNumber(text(row, column)); }

 private:
  std::map<std::string, std::size_t> columns_;
  std::vector<std::vector<std::string>> rows_;
};

// ---------------------------------------------------------------------------------------------
// Statistics

/// The p-quantile (p in [0, 1]) of the finite values, linear interpolation between order statistics
/// (Hyndman & Fan type 7, the default of R and NumPy); NaN when there is none.
double quantile(std::vector<double> values, double p);
/// Largest finite value; NaN when there is none.
double maxFinite(const std::vector<double>& values);

/// Wilson score interval of a binomial proportion k / n at confidence 1 - alpha, z = the standard
/// normal's 1 - alpha/2 quantile (Boost.Math). n = 0: [0, 1].
struct Interval {
  double low = 0.0, high = 1.0;
};
Interval wilsonInterval(std::size_t k, std::size_t n, double confidence = 0.95);

// ---------------------------------------------------------------------------------------------
// Flight measurements

/// Certified lower bound of the true chain's clearance over a trace of joint points and joint angles
/// (planner/validation.cpp's bound: the symmetric geometry's clearances at q = symmetricJoints(theta)
/// minus the deviation delta = max_k |P_k - P_k,sym(q)|, twice for self pairs); +inf without pairs.
/// Obstacles and joint points in the reference frame at t = 0 (initial_frame_angle 0).
double traceClearance(const DockingProblem& problem, const std::vector<Points2>& points, const std::vector<VecX>& theta);

/// The problem files of SUITE arguments: a file as is, a folder's *.yaml files sorted by name
/// (not recursive). Throws UsageError for a missing path or an empty folder.
std::vector<std::string> expandSuite(const std::vector<std::string>& args);

}  // namespace symdock::cli
