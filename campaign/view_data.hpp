// symdock campaign — the viewer's data of a campaign directory (`symdock view DIR`, docs/commands.md
// "symdock view"), and the one entry every front end calls for any directory the viewer takes.
#pragma once

#include "handoff/json_numbers.hpp"

#include <filesystem>

namespace symdock {

/// The page's data object of a campaign directory (results.csv of `bench` or runs.csv of
/// `montecarlo`): the rows as text, the summary file (summary.md of a bench as text, summary.json of
/// a Monte Carlo as an object; summary_missing says why there is none), for a bench the 95 % Wilson
/// interval of each method's docked rate from its rows (campaign/statistics.hpp wilsonInterval, as
/// the Monte Carlo summary has it), the SVG charts in name order, the title and the source path.
/// Throws UsageError for an unreadable or empty campaign file.
Json campaignViewData(const std::filesystem::path& dir);

/// The page of DIR, a plan directory (handoff/view_page.hpp writePlanView) or a campaign directory
/// (campaignViewData), written to `out` (empty: DIR/view.html): the `view --json` report. Throws
/// UsageError for any other directory, before anything is written.
Json writeView(const std::filesystem::path& dir, const std::filesystem::path& out = {});

}  // namespace symdock
