// symdock — processor in the loop (docs/flight.md §5.4): a flight-c folder's own example firmware
// (example/main.c with the link plant example/plant_link.c) built for an emulated flight processor
// and run in qemu-system-arm, with the true free-floating dynamics on the host.
//
// PilTracker is a FlightTracker whose sdf_step and sdf_rate run on the emulated board: each call
// sends the measurements (or the servo tick's time) over the board's UART1, a QEMU character
// device on a Unix socket, and reads the tracker's answer with the instructions the call took
// (QEMU -icount shift=6, the board's SysTick calibrated against a loop of known length). The
// frames are those of example/plant_link.c: 0xA5 0x5A, type, length, payload, CRC-32/ISO-HDLC.
// validatePlanWith (planner/validation.hpp) flies it exactly as the software-in-the-loop flight
// flies the host's C tracker; comparePil judges it (docs/flight.md §5.4):
//   the board computes what the host computes: at every row the host's double tracker, given the
//   board's measurements, gives the board's mode and status, and its rates within 1e-12 relative
//   (Cortex-M7, double) or within the float bound B of docs/flight.md §7.3 (Cortex-M4F, float);
//   the loop closes as the host's: the same rows, modes and statuses as the host's flight, every
//   value within max(1e-12, 10 x the host's own sensitivity to last-bit command differences).
//
// Failures to run (a missing tool, a firmware that does not build, an emulator that stops or does
// not answer) are PilError (exit 19). A flight that runs and misses is an outcome of the report.
#pragma once

#include "planner/flight_tracker.hpp"
#include "planner/trajectory.hpp"
#include "planner/validation.hpp"
#include "problems/errors.hpp"
#include "problems/problem.hpp"

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace symdock {

/// The processor-in-the-loop flight could not run.
class PilError : public Error {
 public:
  explicit PilError(std::string_view message) : Error(kExitPil, message) {}
};

/// The emulated flight processors (docs/flight.md §5.2).
enum class PilTarget { CortexM7, CortexM4F };
const char* toString(PilTarget target);           ///< "cortex-m7", "cortex-m4f"
/// "cortex-m7" or "cortex-m4f"; UsageError otherwise.
PilTarget parsePilTarget(std::string_view name);
FlightReal pilReal(PilTarget target);             ///< double on the M7, float on the M4F
const char* pilMachine(PilTarget target);         ///< QEMU machine: mps2-an500, mps2-an386
/// The clock the CPU load is stated for [Hz]: 300 MHz (Cortex-M7), 168 MHz (Cortex-M4F).
double pilClockHz(PilTarget target);

/// Why the processor-in-the-loop flight cannot run here (make, arm-none-eabi-gcc or
/// qemu-system-arm not on PATH), or nullopt.
std::optional<std::string> pilUnavailable();

/// What the firmware reported at boot (the 'H' frame).
struct PilHello {
  std::uint32_t schema = 0, real_size = 0, max_joints = 0, tracker_bytes = 0;
  int n_links = 0;
  int init_status = -1;                ///< sdf_init's status on the compiled-in plan
  std::uint32_t init_instructions = 0;
};

/// The instructions of the calls on the board.
struct PilCost {
  std::vector<std::uint32_t> step;     ///< per sdf_step, in order
  std::uint64_t rate_sum = 0;          ///< over every sdf_rate call
  std::uint32_t rate_max = 0;
  int rate_calls = 0;
};

/// The tracker of `folder`'s example firmware on `target` (file comment). Builds it with the
/// folder's Makefile (`make BUILD=work pil-m7 | pil-m4f`) into `work` (empty: a temporary directory
/// of its own, removed with the tracker), boots it in QEMU and reads its hello; throws PilError when
/// any of that fails, or when the board's plan or build is not `joints` + 1 links with this
/// target's real type.
class PilTracker final : public FlightTracker {
 public:
  PilTracker(const std::filesystem::path& folder, PilTarget target, const std::filesystem::path& work, int joints);
  ~PilTracker() override;  ///< ends the run and stops QEMU (finish() when not called)
  PilTracker(const PilTracker&) = delete;
  PilTracker& operator=(const PilTracker&) = delete;
  /// The firmware initialised the tracker at boot; returns that status (a second sdf_init is not
  /// part of the link).
  int init() override;
  int step(const FlightInput& in, FlightOutput& out) override;
  int rate(double t, RefVec rate) const override;
  FlightReal real() const override;
  const PilHello& hello() const;
  const PilCost& cost() const;
  /// Ends the run ('Q'), waits for the firmware to stop and returns its console text (UART0).
  /// Throws PilError when the firmware does not stop.
  std::string finish();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The judgement of a processor-in-the-loop flight against the host (file comment).
struct PilComparison {
  int rows = 0, host_rows = 0;              ///< sdf_step rows of the board's flight and of the host's
  /// Rows whose mode or status differs from the host's double tracker on the same measurements.
  int mode_mismatches = 0, status_mismatches = 0;
  /// Largest relative deviation of the board's outputs from the host's double tracker on the same
  /// measurements (logDeviation of the rates; the double build's criterion, at most 1e-12).
  double max_relative_deviation = 0.0;
  /// Largest |rate - host double tracker's rate on the same measurements| / B (float, at most 1).
  double max_bound_ratio = 0.0;
  /// The closed loop: logDeviation of the board's flight from the host's flight, its rows, modes
  /// and statuses, and its allowance max(1e-12, 10 x closedLoopSensitivity).
  double closed_loop_deviation = 0.0;
  double closed_loop_allowance = 0.0;
  int closed_loop_mismatches = 0;           ///< rows whose mode or status differs from the host's flight
  bool passed = false;
};

/// The largest relative deviation between two tracker logs, row by row: rates relative to the row's
/// largest rate (at least 1e-3 max_rate), encoders relative to the row's largest (at least 1 rad), the
/// camera vector relative to the structure's length l (a difference of positions of that size),
/// times relative to max(1, t). Rows beyond the shorter log are not compared.
double logDeviation(const FlightPlanData& plan, const std::vector<TrackerLogRow>& a, const std::vector<TrackerLogRow>& b);

/// How far the host's own closed loop moves when its commands change in the last bit: the largest
/// logDeviation from `host` (the flight of validatePlan(problem, trajectory, options)) of the same
/// flight with every command of the host's double tracker multiplied by 1 + 2^-52 and by 1 - 2^-52.
/// The integrator's adaptive steps turn such differences into deviations of up to ~1e-10 where the
/// command has a kink (the rate limit's uniform scaling), so that two correct builds of the tracker
/// whose libm differs in the last bit cannot agree closer than this (docs/flight.md §5.4).
double closedLoopSensitivity(const DockingProblem& problem, const FlightPlanData& plan, const Trajectory& trajectory,
                             const ValidationOptions& options, const std::vector<TrackerLogRow>& host);

/// Judges the board's flight `pil` against the host's flight `host` of the same plan and its
/// `sensitivity` (file comment): the board's outputs against the host's double tracker on the same
/// measurements (1e-12 relative in double, the bound B in float), and the closed loop against the
/// host's flight (the same rows, modes and statuses, within max(1e-12, 10 x sensitivity)).
PilComparison comparePil(const FlightPlanData& plan, FlightReal real, const std::vector<TrackerLogRow>& pil,
                         const std::vector<TrackerLogRow>& host, double sensitivity);

/// The float build's deviation bound B of one row [rad/s] (docs/flight.md §7.3), for the row's
/// output `out` (mode, sigma_min, distance) and its largest |rate| r_max.
double floatRateBound(const FlightPlanData& plan, const FlightOutput& out, double r_max);

}  // namespace symdock
