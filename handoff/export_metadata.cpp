#include "handoff/export_metadata.hpp"

#include "handoff/checksum.hpp"
#include "handoff/limits.hpp"
#include "problems/errors.hpp"

#include <fmt/format.h>

namespace symdock {

Json exportMetadataHead(const DockingProblem& problem, const PlanData& d, const std::string& format) {
  Json m;
  m["schema"] = kExportSchema;
  m["schema_version"] = kExportVersion;
  m["format"] = format;
  m["symdock_version"] = kSymdockVersion;
  m["problem"] = {{"name", textJson(problem.name)}, {"sha256", d.problem_sha256}};
  m["objective"] = d.objective;
  m["planner"] = d.planner;
  m["seed"] = d.seed;
  m["nodes"] = d.nodes;
  m["drive"] = d.drive;
  m["target"] = {problem.target.position.x(), problem.target.position.y()};
  if (!d.robust.is_null()) {
    // A robust plan's certificate inputs, which `verify` re-checks (checkRobustMetadata).
    const Json& r = d.robust;
    m["robust"] = {{"certified", r.at("certified")},     {"docked", r.at("docked")},
                   {"confidence", r.at("confidence")},   {"runs", r.at("runs")},
                   {"docked_runs", r.at("docked_runs")}, {"wilson_low", r.at("wilson_low")},
                   {"seed", r.at("seed")},               {"first_run", r.at("first_run")},
                   {"sizing_runs", r.at("sizing_runs")}, {"feedback_speed", d.feedback_speed ? Json(*d.feedback_speed) : Json(nullptr)},
                   {"extra_time", d.extra_time ? Json(*d.extra_time) : Json(nullptr)},
                   {"dispersions_sha256", r.at("dispersions_sha256")}, {"dispersions", r.at("dispersions")}};
  }
  return m;
}

void checkRobustMetadata(const Json& m, const std::string& where) {
  if (!m.contains("robust")) return;
  const auto bad = [&](const std::string& why) {
    throw CorruptError(fmt::format("{}: metadata.robust: {}", where, why));
  };
  try {
    const Json& r = m.at("robust");
    if (sha256Hex(r.at("dispersions").dump()) != r.at("dispersions_sha256").get<std::string>()) {
      bad("dispersions_sha256 is not the SHA-256 of the recorded dispersions (the certificate's inputs were changed)");
    }
    const auto runs = r.at("runs").get<std::size_t>(), docked = r.at("docked_runs").get<std::size_t>();
    if (docked > runs || runs == 0) bad(fmt::format("docked_runs {} of runs {}", docked, runs));
    if (r.at("first_run").get<std::size_t>() < r.at("sizing_runs").get<std::size_t>()) {
      bad("the certificate's runs must follow its sizing runs (first_run >= sizing_runs)");
    }
    if (r.at("certified").get<bool>() && !(r.at("wilson_low").get<double>() >= r.at("docked").get<double>())) {
      bad("certified with a Wilson lower end below the required docked rate");
    }
  } catch (const Json::exception& e) {
    bad(e.what());
  }
}

Json exportMetadata(const DockingProblem& problem, const PlanData& d, const SampleTable& tab, double rate,
                    const std::string& format, const std::string& created, const std::string& epoch) {
  Json m = exportMetadataHead(problem, d, format);
  m["duration"] = tab.at(tab.rows() - 1, 0);
  m["planned_duration"] = d.trajectory.duration();
  m["time_scale"] = d.retime_factor.value_or(1.0);  // the planner's retime factor: the export never retimes
  m["rate"] = rate;
  m["sample_period"] = 1.0 / rate;
  m["sample_count"] = tab.rows();
  m["joint_count"] = tab.joints;
  m["joint_names"] = jointNames(tab.joints);
  m["joint_convention"] = "theta_j = psi_j - psi_{j+1} (docs/physics.md §1), joints from end A to end B; mirrored joints expanded";
  Json cols = Json::array(), units = Json::array();
  for (const Column& c : tab.columns) {
    cols.push_back(c.name);
    units.push_back(c.unit);
  }
  m["columns"] = cols;
  m["units"] = units;
  m["frames"] = {
      {"inertial", "SYMDOCK_INERTIAL: origin at the system CoM, axes along the reference frame at t = 0 (docs/physics.md §2), Z the structure's normal"},
      {"end_a", "end A (docking end) of the true chain, inertial frame, from the validation flight"},
      {"base_attitude", "psi_1: absolute angle of link 1 (the end A link) about Z, inertial, from the validation flight"},
      {"torque_model", "inverse dynamics of the symmetric chain's true free-floating dynamics (docs/physics.md §7)"}};
  m["limits"] = limitsJson(limitsOf(problem));
  m["validation"] = d.validation;
  m["created"] = created;
  m["epoch"] = epoch;
  m["crc32"] = crcHex(tab.crc());
  m["crc32_algorithm"] = "CRC-32/ISO-HDLC over the sample table as little-endian IEEE-754 float64, row-major";
  return m;
}

}  // namespace symdock
