#include "handoff/export.hpp"

#include "handoff/export_format_flight.hpp"
#include "handoff/export_formats.hpp"
#include "handoff/export_metadata.hpp"
#include "handoff/iso8601.hpp"
#include "handoff/output_set.hpp"
#include "handoff/plan_data.hpp"

#include "problems/errors.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>

namespace symdock {

ExportReport exportPlan(const std::filesystem::path& plan_dir, const std::string& format, double rate,
                        const std::optional<std::filesystem::path>& out, const std::string& epoch,
                        const ProgressFn& progress, std::optional<FlightReal> real) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::string file_name = defaultExportName(format);  // checks the format
  const bool flight_c = format == kFlightCFormat;
  if (real && !flight_c) throw UsageError(fmt::format("--real applies to the format flight-c only, not {}", format));
  if (!std::isfinite(rate) || rate < kMinExportRate || rate > kMaxExportRate) {
    throw UsageError(fmt::format("export rate {:g} Hz is not in [{:g}, {:g}] Hz", rate, kMinExportRate, kMaxExportRate));
  }
  std::optional<std::pair<std::int64_t, std::int64_t>> epoch_time;
  if (!epoch.empty()) {
    epoch_time = parseIso8601(epoch);
    if (!epoch_time) throw UsageError(fmt::format("epoch '{}' is not an ISO 8601 UTC time YYYY-MM-DDTHH:MM:SS[.fff][Z]", epoch));
  }
  const PlanData data = readPlanData(plan_dir);
  std::string problem_bytes;
  const DockingProblem problem = readPlanProblem(plan_dir, data, &problem_bytes);
  const std::filesystem::path out_path = out ? *out : plan_dir / file_name;
  std::optional<OutputSet> output;  // checked before the work
  if (flight_c) {
    checkFlightCOutput(out_path);
  } else {
    output = OutputSet::file(out_path);
  }
  const std::string created = utcNow();
  ExportReport rep;
  rep.epoch = epoch_time ? formatIso8601(epoch_time->first, epoch_time->second)
                         : created.substr(0, created.size() - 1);  // CCSDS: no zone letter, UTC

  if (progress) {
    progress(fmt::format("export: sampling {} at {:g} Hz (T = {:.4f} s)", problem.name, rate, data.trajectory.duration()));
  }
  const SampleTable table = sampleTable(problem, data, rate);
  rep.limits = limitsOf(problem);
  if (const auto violation = checkLimits(table, rep.limits)) {
    // A plan respects its limits on the whole trajectory (planner/plan.hpp "Retiming"); one written
    // before the planner retimed may not between its knots: re-planning is the fix.
    throw LimitsError(fmt::format("{}: not exported: {}{}", plan_dir.string(), *violation,
                                  data.retime_factor ? std::string()
                                                     : fmt::format("; {} has no retime_factor: it was written before "
                                                                   "`symdock plan` retimed its plans to their limits, "
                                                                   "re-run `symdock plan --out`",
                                                                   kPlanDataFile)));
  }
  rep.peaks = planPeaks(problem, data);
  rep.format = format;
  rep.file = out_path;
  rep.problem = problem.name;
  rep.problem_sha256 = data.problem_sha256;
  rep.rate = rate;
  rep.sample_period = 1.0 / rate;
  rep.sample_count = table.rows();
  rep.columns = table.cols();
  rep.joint_count = table.joints;
  rep.duration = table.at(table.rows() - 1, 0);
  rep.planned_duration = data.trajectory.duration();
  rep.time_scale = data.retime_factor.value_or(1.0);  // the metadata's time_scale: the export never retimes
  if (flight_c) {
    const FlightReal r = real.value_or(FlightReal::Double);
    FlightCFolder folder;
    try {
      folder = renderFlightC(problem, problem_bytes, data, r, created);
    } catch (const std::invalid_argument& e) {
      throw UsageError(fmt::format("{}: not exported as flight-c: {}", plan_dir.string(), e.what()));
    }
    if (progress) {
      progress(fmt::format("export: {} samples within every limit, writing the flight-c folder ({} build, {} knots)",
                           table.rows(), toString(r), folder.plan.numKnots()));
    }
    writeFlightCFolder(out_path, folder.files);
    rep.bytes = folder.bytes();
    rep.crc32 = folder.meta["crc32"].get<std::string>();
    rep.real = toString(r);
    rep.knots = folder.plan.numKnots();
    rep.plan_crc = folder.meta["plan_crc"];
    for (const auto& f : folder.files) rep.files.push_back(f.first);
    rep.time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return rep;
  }
  const Json meta = exportMetadata(problem, data, table, rate, format, created, rep.epoch);
  if (progress) {
    progress(fmt::format("export: {} samples x {} columns within every limit, writing {}", table.rows(), table.cols(), format));
  }
  std::string bytes = renderExport(format, meta, table);
  rep.bytes = bytes.size();
  output->add(out_path.filename().string(), std::move(bytes));
  output->commit();
  rep.crc32 = crcHex(table.crc());
  rep.time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return rep;
}

Json exportReportJson(const ExportReport& r) {
  Json j;
  j["status"] = "exported";
  j["format"] = r.format;
  j["file"] = textJson(r.file.string());
  j["bytes"] = r.bytes;
  j["problem"] = textJson(r.problem);
  j["problem_sha256"] = r.problem_sha256;
  j["rate"] = r.rate;
  j["sample_period"] = r.sample_period;
  j["sample_count"] = r.sample_count;
  j["columns"] = r.columns;
  j["joint_count"] = r.joint_count;
  j["duration"] = r.duration;
  j["planned_duration"] = r.planned_duration;
  j["time_scale"] = r.time_scale;
  j["peaks"] = {{"rate", roundSig(r.peaks.rate)},
                {"acceleration", roundSig(r.peaks.accel)},
                {"torque", r.limits.torque ? Json(roundSig(r.peaks.torque)) : Json(nullptr)}};
  j["crc32"] = r.crc32;
  j["limits"] = limitsJson(r.limits);
  j["epoch"] = r.epoch;
  j["time"] = roundSig(r.time, 4);
  if (!r.real.empty()) {
    j["real"] = r.real;
    j["knots"] = r.knots;
    j["plan_crc"] = r.plan_crc;
    Json files = Json::array();
    for (const std::string& f : r.files) files.push_back(f);
    j["files"] = files;
  }
  return j;
}

}  // namespace symdock
