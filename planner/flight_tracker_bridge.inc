// symdock — one C build of the flight tracker behind FlightTracker (planner/flight_tracker.hpp).
//
// Included by exactly one translation unit per C build, after symdock_flight.h with that build's
// definitions (docs/flight.md §5.1): planner/flight_tracker.cpp (the double build),
// planner/flight_tracker_wide.cpp (the wide build) and the tests' float_tracker.cpp (the float build). The sdf_
// names below are therefore that build's (flight/sdf_host_names.h), and the class lives in the
// unnamed namespace of its translation unit, so the three classes never meet.
//
// Inputs are rounded to sdf_real as a flight computer's would be; outputs are widened to double.

namespace symdock {
namespace {

class CFlightTracker final : public FlightTracker {
 public:
  /// Initialised on its own copy of the plan; throws std::invalid_argument naming the sdf_init
  /// status otherwise (`maker` names the factory in the message).
  CFlightTracker(const FlightPlanData& data, const char* maker) : plan_(data, SDF_PLAN_SCHEMA) {
    const int st = init();
    if (st != SDF_OK) throw std::invalid_argument(std::string(maker) + ": sdf_init returned " + flightStatusName(st));
  }
  CFlightTracker(const CFlightTracker&) = delete;
  CFlightTracker& operator=(const CFlightTracker&) = delete;

  int init() override { return sdf_init(&tracker_, &plan_.plan); }
  int step(const FlightInput& in, FlightOutput& out) override {
    const int joints = plan_.data.n_links - 1;
    checkSize("FlightTracker::step: theta", in.theta.size(), joints);
    sdf_input c{};
    c.t = in.t;
    for (int j = 0; j < joints; ++j) c.theta[j] = static_cast<sdf_real>(in.theta(j));
    c.target_rel[0] = static_cast<sdf_real>(in.target_rel.x());
    c.target_rel[1] = static_cast<sdf_real>(in.target_rel.y());
    c.valid = in.valid;
    sdf_output o{};
    const int st = sdf_step(&tracker_, &c, &o);
    out.rate.resize(joints);
    for (int j = 0; j < joints; ++j) out.rate(j) = o.rate[j];
    out.mode = o.mode;
    out.status = o.status;
    out.t_next = o.t_next;
    out.sigma_min = o.sigma_min;
    out.distance = o.distance;
    return st;
  }
  int rate(double t, RefVec rate) const override {
    const int joints = plan_.data.n_links - 1;
    checkSize("FlightTracker::rate", rate.size(), joints);
    sdf_real r[SDF_MAX_FULL_JOINTS];
    const int st = sdf_rate(&tracker_, t, r);
    for (int j = 0; j < joints; ++j) rate(j) = r[j];
    return st;
  }
  FlightReal real() const override { return SDF_REAL_IS_FLOAT ? FlightReal::Float : FlightReal::Double; }

 private:
  OwnedSdfPlan<sdf_plan, sdf_real> plan_;
  sdf_tracker tracker_{};
};

}  // namespace
}  // namespace symdock
