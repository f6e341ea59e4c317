// symdock-mpi: `mpirun -n P symdock-mpi bench|montecarlo ...` — the campaign commands with their runs
// split over MPI ranks (round robin by run index, campaign/runner.hpp), rows gathered at rank 0,
// which alone writes the output files and stdout: the same files as `symdock bench|montecarlo`,
// byte for byte apart from compute times. --jobs still adds threads within each rank.
// Requires MPI_THREAD_FUNNELED: only the main thread calls MPI (the worker threads only compute).
#include "cli_common.hpp"
#include "commands.hpp"
#include "handoff/plan_data.hpp"
#include "campaign/runner.hpp"
#include "problems/problem.hpp"

#include <mpi.h>

#include <fmt/format.h>

#include <cstdint>
#include <iostream>
#include <vector>

using namespace symdock;
using namespace symdock::cli;

namespace {

class MpiDistribution : public Distribution {
 public:
  MpiDistribution() {
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
  }
  int rank() const override { return rank_; }
  int size() const override { return size_; }
  std::string name() const override { return fmt::format("{} MPI rank{}", size_, size_ == 1 ? "" : "s"); }

  bool anyRank(bool flag) override {
    int local = flag ? 1 : 0, any = 0;
    MPI_Allreduce(&local, &any, 1, MPI_INT, MPI_LOR, MPI_COMM_WORLD);
    return any != 0;
  }

  // Each rank's rows as one buffer "index\trow\n"..., gathered with MPI_Gatherv at rank 0.
  std::vector<std::pair<std::size_t, std::string>> gather(std::vector<std::pair<std::size_t, std::string>> local) override {
    std::string buf;
    for (const auto& [i, row] : local) buf += std::to_string(i) + '\t' + row + '\n';
    const long long len = static_cast<long long>(buf.size());
    std::vector<long long> lens(static_cast<std::size_t>(size_));
    MPI_Gather(&len, 1, MPI_LONG_LONG, lens.data(), 1, MPI_LONG_LONG, 0, MPI_COMM_WORLD);
    std::vector<int> counts(static_cast<std::size_t>(size_)), displs(static_cast<std::size_t>(size_));
    long long total = 0;
    for (int r = 0; r < size_; ++r) {
      counts[static_cast<std::size_t>(r)] = static_cast<int>(lens[static_cast<std::size_t>(r)]);
      displs[static_cast<std::size_t>(r)] = static_cast<int>(total);
      total += lens[static_cast<std::size_t>(r)];
    }
    if (rank_ == 0 && total > 2147483647LL) throw std::runtime_error("symdock-mpi: more than 2 GB of rows to gather");
    std::string all(rank_ == 0 ? static_cast<std::size_t>(total) : 0, '\0');
    MPI_Gatherv(buf.data(), static_cast<int>(buf.size()), MPI_CHAR, all.data(), counts.data(), displs.data(), MPI_CHAR, 0,
                MPI_COMM_WORLD);
    std::vector<std::pair<std::size_t, std::string>> out;
    if (rank_ != 0) return out;
    std::size_t pos = 0;
    while (pos < all.size()) {
      const std::size_t tab = all.find('\t', pos), end = all.find('\n', tab);
      out.emplace_back(std::stoull(all.substr(pos, tab - pos)), all.substr(tab + 1, end - tab - 1));
      pos = end + 1;
    }
    return out;
  }

 private:
  int rank_ = 0, size_ = 1;
};

int report(bool json, bool root, int code, const std::string& text) {
  if (!root) return code;  // every rank reaches the same verdict; rank 0 reports it
  return reportError("symdock-mpi", json, code, text);
}

int runMain(int argc, char** argv, MpiDistribution& dist) {
  const bool root = dist.rank() == 0;
  CLI::App app{"symdock-mpi: symdock's campaign commands (bench, montecarlo) split over MPI ranks; run it with mpirun or srun"};
  app.set_version_flag("--version", std::string("symdock-mpi ") + kSymdockVersion);
  app.require_subcommand(1);
  std::vector<Command> commands(2);
  addBenchCommand(app, commands[0], dist);
  addMontecarloCommand(app, commands[1], dist);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return root ? app.exit(e) : 0;
    bool json = false;
    for (const Command& cmd : commands) json = json || cmd.app->count("--json") > 0;
    return report(json, root, kExitUsage, e.what());
  }
  if (root) progress(fmt::format("symdock-mpi: {} ranks", dist.size()));
  for (const Command& cmd : commands) {
    if (!cmd.app->parsed()) continue;
    // Every rank reaches the same verdict on the inputs (the same files), so errors before the
    // campaign need no coordination; an error during it aborts the job (MPI_Abort) so that no rank
    // waits for ever in a collective.
    try {
      return cmd.run();
    } catch (const Error& e) {
      return report(cmd.json, root, e.code(), e.what());
    } catch (const std::exception& e) {
      report(cmd.json, root, kExitInternal, fmt::format("internal error: {}", e.what()));
      MPI_Abort(MPI_COMM_WORLD, kExitInternal);
      return kExitInternal;
    }
  }
  return kExitUsage;
}

}  // namespace

int main(int argc, char** argv) {
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  MpiDistribution dist;
  const int code = runMain(argc, argv, dist);
  MPI_Finalize();
  return code;
}
