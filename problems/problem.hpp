// symdock — docking problem files (YAML) and their validation.
//
// A problem describes a structure, an initial posture and a docking task (docs/file-formats.md, "Problem files").
// Loading never half-succeeds: any violation throws ProblemError whose what() is one line,
//   "<file>: <field.path>: <reason>"
// e.g. "problems/x.yaml: structure.links[2].mass: must be > 0, got -1".
// Angles are stored in radians here even where the file field says _deg.
#pragma once

#include "kinematics/chain.hpp"
#include "kinematics/types.hpp"
#include "problems/errors.hpp"
#include "problems/sampling_jitter.hpp"

#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace symdock {

/// A closed interval [min, max] of plausible values.
struct Range {
  double min;
  double max;
  constexpr bool contains(double v) const { return v >= min && v <= max; }  ///< false for NaN
};

/// Plausible ranges of the problem fields, checked by validate(): a problem outside them
/// is rejected as a ProblemError. They reject implausible physics (masses, lengths, inertias,
/// rates, gains, speeds, times), never size: a chain may have any number of links, and the cost of
/// a big problem is bounded by each command's own budget (docs/commands.md "Budgets"). Each range
/// is far wider than any real structure needs and than every shipped problem (problems/*.yaml)
/// uses; docs/file-formats.md "Plausible ranges" cites these names. SI units; L = the structure's
/// total length (sum of the link lengths), J = its inertia scale (servoInertiaScale()).
namespace plausible {
/// structure.links: number of links n >= 2 (a chain needs a joint); no upper limit.
inline constexpr int kMinLinks = 2;
/// structure.links[i].length [m]: from a 1 mm link to a 1 km truss (shipped: 0.1 - 0.3 m).
inline constexpr Range kLinkLength{1e-3, 1e3};
/// structure.links[i].mass [kg] (shipped: 0.49 - 1.24 kg).
inline constexpr Range kLinkMass{1e-3, 1e6};
/// Heaviest over lightest link mass: beyond it the mass matrix is too ill-conditioned to trust.
inline constexpr double kMaxMassRatio = 1e4;
/// structure.links[i].inertia / (m_i l_i^2): a slender rod is 1/12, a ring of diameter l 1/4
/// (shipped: 0.08 - 0.25). The lower end allows point-mass-like links, the upper a link whose mass
/// sits far off its axis.
inline constexpr Range kInertiaRatio{1e-6, 10.0};
/// structure.links[i].radius / l_i: a capsule thicker than its own length is not a link.
inline constexpr Range kRadiusRatio{0.0, 1.0};
/// structure.joints.max_rate [rad/s]: 0.006 deg/s to 570 deg/s (shipped: 0.5).
inline constexpr Range kJointRate{1e-4, 10.0};
/// structure.joints.max_accel [rad/s^2] (shipped: 0.2).
inline constexpr Range kJointAccel{1e-4, 100.0};
/// structure.joints.max_torque [N m] (shipped: 2).
inline constexpr Range kJointTorque{1e-6, 1e9};
/// structure.joints.servo gains as servo time constants [s], tau = J / kp (rate mode; kp in
/// N m s/rad), tau = sqrt(J / kp) (position mode; kp in N m/rad) and tau = 2 J / kd (position mode
/// kd): the dynamics' default gains use tau = 0.01 s (dynamics/simulation.hpp). Faster servos make
/// the torque drive too stiff to integrate, slower ones do not move the joints.
/// (measured on Table 1: position servos at 1e-5 s take ~100x longer, at 1e-6 s CVODES fails).
inline constexpr Range kServoTimeConstant{1e-4, 1e3};
/// initial.base_attitude_deg, target.docking_axis_deg [deg]: one turn either way.
inline constexpr Range kAttitudeDeg{-360.0, 360.0};
/// target.position, obstacle centres and vertices: |X|, |Y| <= this times L.
inline constexpr double kMaxPositionLengths = 100.0;
/// target.velocity (its norm), target.capture_speed, target.max_tangential_speed, control.speed
/// [m/s]: docking happens at cm/s (shipped: 0 - 0.03 m/s).
inline constexpr double kMaxSpeed = 10.0;
/// control.speed V_e [m/s]: at least 1 um/s.
inline constexpr Range kControlSpeed{1e-6, kMaxSpeed};
/// target.mass [kg] when finite ("inf" is allowed: an immovable target).
inline constexpr Range kTargetMass{1e-3, 1e12};
/// control.sampling_time dT [s]: 1 kHz to 0.1 Hz vision (shipped: 0.4).
inline constexpr Range kSamplingTime{1e-3, 10.0};
/// control.time_limit and planning.time_limit, as a number of samples of control.sampling_time:
/// the closed loop and the plan's validation flight take one control step per sample. At most
/// kMaxSamples samples (a 1 kHz loop for 17 minutes, a 0.4 s loop for 4.6 days).
inline constexpr double kMaxSamples = 1e6;
/// control.capture_tolerance [m]: at least 1 um, at most L.
inline constexpr double kMinCaptureTolerance = 1e-6;
/// planning.time_limit [s]: the longest manoeuvre the optimiser may plan (shipped: 60); above the
/// collocation's 0.01 s minimum duration.
inline constexpr Range kPlanningTimeLimit{0.1, 3600.0};
/// obstacles: at most this many, each polygon with at most this many vertices.
inline constexpr std::size_t kMaxObstacles = 1000;
inline constexpr std::size_t kMaxPolygonVertices = 1000;
/// control.noise.std and planning.clearance are in [0, L] (shipped: 0 and 0.01 - 0.02 m);
/// obstacles[i].circle.radius in (0, kMaxPositionLengths L].
/// control.encoder_bias_deg [deg] per joint: a constant offset of an encoder that still works
/// (beyond 10 deg an offset is a mounting fault, not a bias; shipped: none).
inline constexpr Range kEncoderBiasDeg{-10.0, 10.0};
/// control.sampling_jitter.half_width (relative to dT): [0, kMaxSamplingJitter], holds in [0.5, 1.5] dT.
inline constexpr Range kSamplingJitter{0.0, kMaxSamplingJitter};
}  // namespace plausible

/// Joint servo of the torque drive (dynamics issue): PD on rate or on position.
struct ServoSpec {
  enum class Mode { Rate, Position };
  Mode mode = Mode::Rate;
  std::optional<double> kp;  ///< [N m / rad] (position) or [N m s / rad] (rate); default chosen by dynamics
  std::optional<double> kd;  ///< [N m s / rad] (position mode only)
};

struct JointSpec {
  double limit_min = -170.0 * kDegToRad;  ///< [rad], from limits_deg[0]
  double limit_max = 170.0 * kDegToRad;   ///< [rad], from limits_deg[1]
  double max_rate = 0.5;                                      ///< [rad/s] > 0
  double max_accel = 0.2;                                     ///< [rad/s^2] > 0
  std::optional<double> max_torque;                           ///< [N m] > 0
  ServoSpec servo;
};

struct InitialSpec {
  VecX joints;                ///< theta_1..theta_{n-1} [rad], from joints_deg (docs/physics.md §1 signs)
  double base_attitude = 0.0; ///< psi_1 offset of the reference frame at t = 0 [rad] (optional base_attitude_deg)
};

struct TargetSpec {
  Vec2 position = Vec2::Zero();  ///< [m] inertial frame: origin at the CoM, axes = reference frame at t = 0
  Vec2 velocity = Vec2::Zero();  ///< [m/s] constant
  std::optional<double> docking_axis;  ///< [rad] from docking_axis_deg
  double axis_tolerance = 5.0 * kDegToRad;  ///< [rad] from axis_tolerance_deg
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
  double sampling_time = 0.4;       ///< dT [s], plausible::kSamplingTime
  double speed = 0.03;              ///< V_e [m/s] > 0
  double capture_tolerance = 0.005; ///< [m] > 0
  double time_limit = 120.0;        ///< [s] > 0 and <= kMaxSamples dT (1 - w), closed-loop simulation limit
  NoiseSpec noise;
  /// Constant encoder offsets b [rad] (control.encoder_bias_deg: a list of n - 1 values or one for
  /// every joint): the resolved-rate controller and the plan's tracker read theta + b, the truth is
  /// theta (docs/physics.md §8; step 1 of dynamics/controllers.hpp). Empty: none.
  VecX encoder_bias;
  /// Per-sample jitter of the holds, dT (1 + x_k) (control.sampling_jitter {half_width, seed};
  /// problems/sampling_jitter.hpp). Default: none.
  JitterOptions sampling_jitter;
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

/// planning.robust: what a robust plan must prove (campaign/robust.hpp, docs/physics.md §14).
struct RobustSpec {
  double docked = 0.997;      ///< P, the required probability of docking, in [0.5, 0.9999]
  double confidence = 0.95;   ///< of the Wilson interval, in [0.5, 0.9999]
  std::uint64_t seed = 1;     ///< of the certificate's draws
  /// planning.robust.dispersions: the dispersion file's fields inline, as the YAML text of that
  /// mapping (empty: the default dispersions), or the name of a dispersion file, relative to the
  /// problem file's folder (dispersions_file; then dispersions_yaml is empty). Their fields are
  /// checked where the dispersions are read (campaign/robust.hpp robustOptions), with the field
  /// path planning.robust.dispersions.<field>.
  std::string dispersions_yaml;
  std::string dispersions_file;
};

struct PlanningSpec {
  enum class Objective { Time, Impact };
  Objective objective = Objective::Time;
  double time_limit = 60.0;  ///< [s] longest manoeuvre, plausible::kPlanningTimeLimit
  double clearance = 0.01;   ///< [m] >= 0
  std::optional<RobustSpec> robust;  ///< planning.robust; none: `plan` plans the nominal problem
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
/// Inverse of toString(PlanningSpec::Objective); std::nullopt for any other spelling.
inline std::optional<PlanningSpec::Objective> parseObjective(std::string_view name) {
  if (name == "time") return PlanningSpec::Objective::Time;
  if (name == "impact") return PlanningSpec::Objective::Impact;
  return std::nullopt;
}

/// Reads and validates a problem file. Throws ProblemError (unreadable file: field "<file>").
DockingProblem loadProblem(const std::string& path);
/// Parses and validates YAML text; `source` names it in messages.
DockingProblem parseProblem(const std::string& yaml_text, const std::string& source);
/// Re-validates a problem built in code (the same rules as the loader). Throws ProblemError.
void validate(const DockingProblem& problem);

/// J = trace of the chain's mass matrix H(psi) of docs/physics.md §7 (posture-independent; the dynamics'
/// FloatingChain::inertia_scale, which scales its default servo gains) [kg m^2]. O(n).
double servoInertiaScale(const ChainModel& chain);

}  // namespace symdock
