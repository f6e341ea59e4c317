// symdock — the page of `symdock view` (docs/commands.md "symdock view"): one self-contained HTML
// file (no network, no external script or style: the data is embedded as JSON, the script and style
// inline; the template is handoff/view_page_html.cpp), its data object for a plan directory
// (handoff/view_data.hpp PlanView, rounded for the page), and the file written atomically with the
// `view --json` report.
//
// The plan page's data object (the page's script reads these names): kind "plan", title, source
// (DIR as given), plan (plan.json), frames [{t [s], points [[x, y]] [m], q_deg, qdot_deg [deg/s],
// speed [m/s]}], planned, validated and resolved_rate (end A paths [m]), obstacles ({circle: [x, y,
// r]} or {polygon: [[x, y]]}), boundary, target and target_velocity, joints (N), max_rate_deg.
// Points are rounded to 7 significant digits, angles and speeds to 6, times to 8.
#pragma once

#include "handoff/json_numbers.hpp"
#include "handoff/view_data.hpp"

#include <filesystem>
#include <functional>
#include <string>
#include <string_view>

namespace symdock {

/// The page template: HTML, style and script with @DATA@ where the data object goes.
std::string_view viewPageTemplate();
/// The page of a data object (a plan's or a campaign's): the template with `data` embedded as
/// compact JSON, "</" escaped as "<\/" so that it cannot close the <script> element.
std::string viewPage(const Json& data);

/// The data object of a plan directory's page (the file comment).
Json planViewJson(const PlanView& view);
/// viewPage(planViewJson(view)).
std::string planViewPage(const PlanView& view);

/// Where `view` writes: `out`, or DIR/view.html when `out` is empty.
std::filesystem::path viewOutputPath(const std::filesystem::path& dir, const std::filesystem::path& out);

/// Checks that `out` can be written (OutputSet::file, before the work), writes render()'s page
/// there atomically (all or nothing) and returns the `view --json` report: status "written", kind,
/// out, bytes. Throws OutputError, and whatever render() throws (then nothing is written).
Json writeViewPage(const std::filesystem::path& out, ViewKind kind, const std::function<std::string()>& render);

/// The page of plan directory DIR (viewData) written to `out` (empty: DIR/view.html):
/// writeViewPage's report. Throws UsageError before anything else when DIR is not a plan directory.
Json writePlanView(const std::filesystem::path& dir, const std::filesystem::path& out = {});

}  // namespace symdock
