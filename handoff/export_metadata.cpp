#include "handoff/export_metadata.hpp"

#include "handoff/limits.hpp"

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
  return m;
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
