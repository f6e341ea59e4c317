// `symdock view PLAN_OR_CAMPAIGN_DIR [--out FILE.html]` (docs/commands.md "symdock view"): one
// self-contained HTML file, campaign/view_data.hpp writeView (a plan directory's page of
// handoff/view_data.hpp, or a campaign directory's). Default output: DIR/view.html.
#include "campaign/view_data.hpp"
#include "cli_common.hpp"
#include "commands.hpp"

#include <fmt/format.h>

#include <iostream>
#include <memory>
#include <string>

namespace symdock::cli {

namespace {

struct ViewOptions {
  std::string dir;
  std::string out;
};

int runView(const ViewOptions& opt, bool json) {
  const Json j = writeView(opt.dir, opt.out);
  if (json) {
    std::cout << j.dump(2) << '\n';
  } else {
    std::cout << fmt::format("symdock view: {} ({}), {} bytes -> {}\n", j["kind"].get<std::string>(), opt.dir,
                             j["bytes"].get<std::size_t>(), j["out"].get<std::string>());
  }
  return kExitSuccess;
}

}  // namespace

void addViewCommand(CLI::App& app, Command& command) {
  auto opt = std::make_shared<ViewOptions>();
  CLI::App* sub = app.add_subcommand("view", "One self-contained HTML viewer of a plan or campaign directory");
  sub->add_option("dir", opt->dir, "A `symdock plan --out` directory, or a `bench` / `montecarlo` --out directory")->required();
  sub->add_option("--out", opt->out, "HTML file to write (default DIR/view.html)");
  sub->add_flag("--json", command.json, "Print one JSON object on stdout");
  command.app = sub;
  command.run = [opt, &command] { return runView(*opt, command.json); };
}

}  // namespace symdock::cli
