// The float build's tracker behind FlightTracker (float_tracker.hpp).
#include "float_tracker.hpp"

#include "symdock_flight.h"

#include <stdexcept>
#include <string>
#include <type_traits>

#if !SDF_REAL_IS_FLOAT || !defined(SDF_HOST_FLOAT_NAMES)
#error "float_tracker.cpp must be compiled against the float build (link symdock::flight_float)"
#endif

namespace symdock::flight_testing {

namespace {

class FloatFlightTracker final : public FlightTracker {
 public:
  explicit FloatFlightTracker(const FlightPlanData& data) : plan_(data, SDF_PLAN_SCHEMA) {
    const int st = init();
    if (st != SDF_OK) throw std::invalid_argument(std::string("makeFloatFlightTracker: sdf_init returned ") + flightStatusName(st));
  }
  int init() override { return sdf_init(&tracker_, &plan_.plan); }
  int step(const FlightInput& in, FlightOutput& out) override {
    const int joints = plan_.data.n_links - 1;
    checkSize("FloatFlightTracker::step: theta", in.theta.size(), joints);
    sdf_input c{};
    c.t = in.t;
    for (int j = 0; j < joints; ++j) c.theta[j] = static_cast<float>(in.theta(j));
    c.target_rel[0] = static_cast<float>(in.target_rel.x());
    c.target_rel[1] = static_cast<float>(in.target_rel.y());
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
    checkSize("FloatFlightTracker::rate", rate.size(), joints);
    sdf_real r[SDF_MAX_FULL_JOINTS];
    const int st = sdf_rate(&tracker_, t, r);
    for (int j = 0; j < joints; ++j) rate(j) = r[j];
    return st;
  }
  FlightReal real() const override { return FlightReal::Float; }

 private:
  OwnedSdfPlan<sdf_plan, float> plan_;
  sdf_tracker tracker_{};
};

static_assert(std::is_same_v<sdf_real, float>);

}  // namespace

std::unique_ptr<FlightTracker> makeFloatFlightTracker(const FlightPlanData& plan) {
  return std::make_unique<FloatFlightTracker>(plan);
}

}  // namespace symdock::flight_testing
