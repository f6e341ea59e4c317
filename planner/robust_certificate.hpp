// symdock — the certificate of a robust plan (docs/physics.md §14): the margins a plan was made
// with, and the campaign of the onboard tracker on dispersed true chains that proves its docked rate.
// campaign/robust.hpp computes it (planRobust); plan.hpp's PlanResult carries it; handoff renders it
// (`plan --json` "robust", plan.json, plan_data.json) and `verify` re-checks its inputs.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace symdock {

/// The margins of a robust plan: added to the first planned window's sides (PlanOptions::
/// speed_margin_lo / _hi) and to planning.clearance (PlanOptions::clearance_margin).
/// The longest pure-feedback time after T a robust plan may carry [s].
inline constexpr double kMaxRobustExtraTime = 600.0;

struct RobustMargins {
  double speed_lo = 0.0;   ///< [m/s]
  double speed_hi = 0.0;   ///< [m/s]
  double clearance = 0.0;  ///< [m]
  /// The onboard tracker's Eq. 43 speed after T (ValidationOptions::feedback_speed) [m/s]; 0: the
  /// problem's V_e. A late capture arrives at about this speed, whatever the plan's margins.
  double feedback_speed = 0.0;
  /// The onboard tracker's pure-feedback time after T (ValidationOptions::extra_time) [s]; 0: the
  /// default max(2 s, 10 dT). Raised when late captures need more holds than the default allows
  /// (docs/physics.md §14.2); it costs no plan time.
  double extra_time = 0.0;
  bool operator==(const RobustMargins&) const = default;
};

/// Why the runs of a certificate campaign that did not dock failed (a run counts once, in this
/// order of precedence).
struct RobustFailures {
  std::size_t not_captured = 0;  ///< the tracker did not capture (timeout, singular, solver failure)
  std::size_t false_capture = 0; ///< captured on the sensed positions, true final error above the tolerance
  std::size_t clearance = 0;     ///< certified clearance of the true chain < 0
  std::size_t speed_above = 0;   ///< contact normal speed above the capture window
  std::size_t speed_below = 0;   ///< below it
  std::size_t total() const { return not_captured + false_capture + clearance + speed_above + speed_below; }
};

/// One round of the robust planner: a plan with these margins, and the campaign that tested it.
struct RobustRound {
  RobustMargins margins;
  double duration = 0.0;          ///< T of the round's plan [s]
  std::size_t first_run = 0;      ///< its campaign's runs are [first_run, first_run + runs)
  std::size_t runs = 0;
  std::size_t docked_runs = 0;
  double wilson_low = 0.0;        ///< lower end of the Wilson interval of docked_runs / runs
  /// The sensitivity model's predicted probability of not docking for this round's margins (the
  /// margin channels only: speed and clearance; docs/physics.md §14.2).
  double predicted_failure = 0.0;
  RobustFailures failures;
};

struct RobustCertificate {
  /// The plan's docked rate is proven: wilson_low >= docked. A certificate with certified false
  /// belongs to a plan that is NOT robust (PlanStatus::NotCertified): it says how close it came.
  bool certified = false;
  double docked = 0.997;          ///< P: the required probability of docking
  double confidence = 0.95;       ///< of the two-sided Wilson interval
  /// The certificate campaign: the last round's runs r in [first_run, first_run + runs), each drawn
  /// by drawRun(problem, dispersions, seed, r) (campaign/dispersions.hpp).
  std::size_t runs = 0;
  std::size_t docked_runs = 0;
  double wilson_low = 0.0;
  std::uint64_t seed = 1;
  std::size_t first_run = 0;
  std::size_t sizing_runs = 0;    ///< runs [0, sizing_runs) of the same seed sized the first margins
  RobustMargins margins;          ///< of the returned plan
  double nominal_duration = 0.0;  ///< T of the nominal plan (no margins) [s]
  double duration = 0.0;          ///< T of the returned plan [s]
  /// (duration / nominal_duration - 1) 100.
  double costPercent() const { return nominal_duration > 0.0 ? 100.0 * (duration / nominal_duration - 1.0) : 0.0; }
  /// The effective dispersions as compact JSON (campaign/dispersions.hpp dispersionsJson().dump()),
  /// and the SHA-256 of exactly those bytes: the certificate's inputs that `verify` re-checks.
  std::string dispersions_json;
  std::string dispersions_sha256;
  std::vector<RobustRound> rounds;  ///< in order; the last one is the certificate campaign
  double time = 0.0;                ///< wall clock of the robust planner, plans and campaigns [s]
};

}  // namespace symdock
