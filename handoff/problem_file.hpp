// symdock — a problem written back as its file's fields (docs/file-formats.md "Problem files"): the
// one serialiser of a DockingProblem, the inverse of the loader (problems/problem.hpp).
//
// problemJson: every field, named and ordered as in the file, in the file's units (_deg fields in
// degrees; the degrees are the ones the loader turns back into the same radians). A field that is
// not set is null (structure.joints.max_torque, servo.kp and kd, target.docking_axis_deg,
// planning.robust and its dispersions), control.encoder_bias_deg without a bias is []; an
// immovable target's mass is the number +infinity (nlohmann writes a non-finite number as null when
// dumped). planning.robust.dispersions is the dispersion file's name or its inline fields as an
// object (numbers, booleans and strings as the YAML scalars read).
//
// problemYaml: problemJson as YAML text (block mappings, flow lists and list items; numbers in
// their shortest round-trip form, inf for infinity; strings double-quoted), leaving out the nulls
// and empty lists (absent fields); inline dispersions are the loader's YAML text of them.
// parseProblem(problemYaml(p), p.source) gives back p, field for field.
#pragma once

#include "handoff/json_numbers.hpp"

#include "problems/problem.hpp"

#include <string>

namespace symdock {

/// The problem's fields as JSON (the file comment).
Json problemJson(const DockingProblem& problem);
/// The problem as YAML text that the loader reads back to the same problem (the file comment).
std::string problemYaml(const DockingProblem& problem);

}  // namespace symdock
