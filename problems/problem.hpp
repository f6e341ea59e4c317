// symdock — docking problem files (YAML) and their validation.
//
// A problem describes a structure, an initial posture and a docking task (README "Problem files").
// Loading never half-succeeds: any violation throws ProblemError whose what() is one line,
//   "<file>: <field.path>: <reason>"
// e.g. "problems/x.yaml: structure.links[2].mass: must be > 0, got -1".
// Angles are stored in radians here even where the file field says _deg.
#pragma once

#include "kinematics/chain.hpp"
#include "kinematics/types.hpp"

#include <cstdint>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace symdock {

class ProblemError : public std::runtime_error {
 public:
  ProblemError(const std::string& file, const std::string& field, const std::string& reason)
      : std::runtime_error(file + ": " + field + ": " + reason), file_(file), field_(field), reason_(reason) {}
  const std::string& file() const { return file_; }
  const std::string& field() const { return field_; }    ///< e.g. "structure.links[2].mass"
  const std::string& reason() const { return reason_; }

 private:
  std::string file_, field_, reason_;
};

/// Joint servo of the torque drive (dynamics issue): PD on rate or on position.
struct ServoSpec {
  enum class Mode { Rate, Position };
  Mode mode = Mode::Rate;
  std::optional<double> kp;  ///< [N m / rad] (position) or [N m s / rad] (rate); default chosen by dynamics
  std::optional<double> kd;  ///< [N m s / rad] (position mode only)
};

struct JointSpec {
  double limit_min = -170.0 * 3.14159265358979323846 / 180.0;  ///< [rad], from limits_deg[0]
  double limit_max = 170.0 * 3.14159265358979323846 / 180.0;   ///< [rad], from limits_deg[1]
  double max_rate = 0.5;                                      ///< [rad/s] > 0
  double max_accel = 0.2;                                     ///< [rad/s^2] > 0
  std::optional<double> max_torque;                           ///< [N m] > 0
  ServoSpec servo;
};

struct InitialSpec {
  VecX joints;                ///< theta_1..theta_{n-1} [rad], from joints_deg (SPEC §1 signs)
  double base_attitude = 0.0; ///< psi_1 offset of the reference frame at t = 0 [rad] (optional base_attitude_deg)
};

struct TargetSpec {
  Vec2 position = Vec2::Zero();  ///< [m] inertial frame: origin at the CoM, axes = reference frame at t = 0
  Vec2 velocity = Vec2::Zero();  ///< [m/s] constant
  std::optional<double> docking_axis;  ///< [rad] from docking_axis_deg
  double axis_tolerance = 5.0 * 3.14159265358979323846 / 180.0;  ///< [rad] from axis_tolerance_deg
  double capture_speed_min = 0.0;   ///< [m/s] normal closing speed window at contact
  double capture_speed_max = 0.03;  ///< [m/s]
  double max_tangential_speed = 0.005;  ///< [m/s]
  double mass = std::numeric_limits<double>::infinity();  ///< [kg] target mass ("inf" allowed)
};

struct NoiseSpec {
  double std = 0.0;       ///< [m] standard deviation of the sensed positions, >= 0
  std::uint64_t seed = 1; ///< seed of the measurement noise
};

struct ControlSpec {
  double sampling_time = 0.4;       ///< dT [s] > 0
  double speed = 0.03;              ///< V_e [m/s] > 0
  double capture_tolerance = 0.005; ///< [m] > 0
  double time_limit = 120.0;        ///< [s] > 0, closed-loop simulation limit
  NoiseSpec noise;
};

struct Circle {
  Vec2 center = Vec2::Zero();
  double radius = 0.0;  ///< > 0
};
struct Polygon {
  std::vector<Vec2> vertices;  ///< convex, >= 3 vertices, counter-clockwise after loading
};
struct Obstacle {
  enum class Kind { Circle, Polygon };
  Kind kind = Kind::Circle;
  Circle circle;
  Polygon polygon;
};

struct PlanningSpec {
  enum class Objective { Time, Impact };
  Objective objective = Objective::Time;
  double time_limit = 60.0;  ///< [s] > 0
  double clearance = 0.01;   ///< [m] >= 0
};

struct DockingProblem {
  std::string name;
  std::string source;  ///< file the problem came from (for messages)
  ChainModel chain;
  JointSpec joints;
  InitialSpec initial;
  TargetSpec target;
  ControlSpec control;
  std::vector<Obstacle> obstacles;
  PlanningSpec planning;
};

/// File spelling of the enums ("rate", "position"; "time", "impact").
inline const char* toString(ServoSpec::Mode m) { return m == ServoSpec::Mode::Rate ? "rate" : "position"; }
inline const char* toString(PlanningSpec::Objective o) {
  return o == PlanningSpec::Objective::Time ? "time" : "impact";
}

/// Reads and validates a problem file. Throws ProblemError (unreadable file: field "<file>").
DockingProblem loadProblem(const std::string& path);
/// Parses and validates YAML text; `source` names it in messages.
DockingProblem parseProblem(const std::string& yaml_text, const std::string& source);
/// Re-validates a problem built in code (the same rules as the loader). Throws ProblemError.
void validate(const DockingProblem& problem);

}  // namespace symdock
