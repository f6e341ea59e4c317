#include "dynamics/erk.hpp"

#include "dynamics/cvodes_vector.hpp"
#include "dynamics/sundials_callbacks.hpp"

#include <arkode/arkode.h>
#include <arkode/arkode_erkstep.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

namespace symdock {

namespace {

N_Vector nv(void* p) { return static_cast<N_Vector>(p); }

void check(int flag, const char* call, const std::string& detail = {}) {
  if (flag >= 0) return;
  char* name = ERKStepGetReturnFlagName(flag);
  std::string what = std::string(call) + " failed: " + (name ? name : "UNKNOWN") + " (" + std::to_string(flag) + ")";
  std::free(name);  // ERKStepGetReturnFlagName returns a malloc'ed string
  if (!detail.empty()) what += ": " + detail;
  throw SundialsError(call, flag, what);
}

void checkNotNull(const void* p, const char* call) {
  if (p == nullptr) throw SundialsError(call, 0, std::string(call) + " failed: returned NULL");
}

}  // namespace

struct ErkIntegrator::Callbacks {
  // f(t, y), or its last result when (t, y) is its last argument, bit for bit (erk.hpp).
  static int rhs(sunrealtype t, N_Vector y, N_Vector ydot, void* user_data) {
    auto* self = static_cast<ErkIntegrator*>(user_data);
    const std::size_t bytes = static_cast<std::size_t>(N_VGetLength_Serial(y)) * sizeof(double);
    const double* yd = N_VGetArrayPointer(y);
    double* fd = N_VGetArrayPointer(ydot);
    if (self->has_last_ && std::memcmp(&t, &self->last_t_, sizeof t) == 0 &&
        std::memcmp(yd, self->last_y_.data(), bytes) == 0) {
      std::memcpy(fd, self->last_f_.data(), bytes);
      ++self->reused_;
      return 0;
    }
    self->has_last_ = false;
    const int flag = sundials_detail::rhs(self->rhs_, self->pending_, t, y, ydot);
    if (flag == 0 && self->options_.reuse_last_evaluation) {
      self->last_t_ = t;
      std::memcpy(self->last_y_.data(), yd, bytes);
      std::memcpy(self->last_f_.data(), fd, bytes);
      self->has_last_ = true;
    }
    return flag;
  }
  static int root(sunrealtype t, N_Vector y, sunrealtype* gout, void* user_data) {
    auto* self = static_cast<ErkIntegrator*>(user_data);
    return sundials_detail::roots(self->roots_, self->n_roots_, self->pending_, t, y, gout);
  }
  static void error(int, const char* module, const char* function, char* msg, void* user_data) {
    static_cast<ErkIntegrator*>(user_data)->last_message_ = sundials_detail::message(module, function, msg);
  }
};

ErkIntegrator::ErkIntegrator(int size, RhsFunction rhs, const Options& options)
    : options_(options),
      rhs_(std::move(rhs)),
      y_(VecX::Zero(size > 0 ? size : 1)),
      last_y_(VecX::Zero(y_.size())),
      last_f_(VecX::Zero(y_.size())) {
  if (size <= 0) throw std::invalid_argument("ErkIntegrator: size must be > 0, got " + std::to_string(size));
  if (!rhs_) throw std::invalid_argument("ErkIntegrator: empty right-hand side");
  try {
    SUNContext ctx = nullptr;
    if (SUNContext_Create(nullptr, &ctx) != 0) throw SundialsError("SUNContext_Create", -1, "SUNContext_Create failed");
    ctx_ = ctx;
    nv_y_ = N_VMake_Serial(size, y_.data(), ctx);
    checkNotNull(nv_y_, "N_VMake_Serial");
    installSerialVectorOps(nv(nv_y_));  // before ERKStepCreate: ARKODE's work vectors are clones of y
    mem_ = ERKStepCreate(&Callbacks::rhs, 0.0, nv(nv_y_), ctx);
    checkNotNull(mem_, "ERKStepCreate");
    check(ERKStepSetErrHandlerFn(mem_, &Callbacks::error, this), "ERKStepSetErrHandlerFn");
    check(ERKStepSetUserData(mem_, this), "ERKStepSetUserData");
    configure(options_);
  } catch (...) {
    release();
    throw;
  }
}

ErkIntegrator::~ErkIntegrator() { release(); }

void ErkIntegrator::configure(const Options& options) {
  check(ERKStepSetTableNum(mem_, ARKODE_DORMAND_PRINCE_7_4_5), "ERKStepSetTableNum", last_message_);
  setTolerances(options.rtol, options.atol);
  setMaxSteps(options.max_steps);
  setMaxStepSize(options.max_step);
  options_.reuse_last_evaluation = options.reuse_last_evaluation;
}

void ErkIntegrator::rebind(RhsFunction rhs, const Options& options) {
  if (!rhs) throw std::invalid_argument("ErkIntegrator: empty right-hand side");
  rhs_ = std::move(rhs);
  has_last_ = false;
  pending_ = nullptr;
  last_message_.clear();
  setRootFunctions(0, {});
  y_.setZero();
  t_ = 0.0;
  base_ = Stats{};
  reused_ = 0;
  check(ERKStepReInit(mem_, &Callbacks::rhs, 0.0, nv(nv_y_)), "ERKStepReInit", last_message_);
  configure(options);
}

void ErkIntegrator::unbind() {
  rhs_ = [](double, const Eigen::Ref<const VecX>&, Eigen::Ref<VecX>) {
    throw std::logic_error("ErkIntegrator: integrate() after unbind()");
  };
  has_last_ = false;
  setRootFunctions(0, {});
  pending_ = nullptr;
}

void ErkIntegrator::release() noexcept {
  if (mem_) ERKStepFree(&mem_);
  if (nv_y_) N_VDestroy(nv(nv_y_));
  if (ctx_) {
    SUNContext ctx = static_cast<SUNContext>(ctx_);
    SUNContext_Free(&ctx);
  }
  mem_ = nv_y_ = ctx_ = nullptr;
}

void ErkIntegrator::setTolerances(double rtol, double atol) {
  check(ERKStepSStolerances(mem_, rtol, atol), "ERKStepSStolerances", last_message_);
  options_.rtol = rtol;
  options_.atol = atol;
}

void ErkIntegrator::setMaxSteps(long max_steps) {
  check(ERKStepSetMaxNumSteps(mem_, max_steps), "ERKStepSetMaxNumSteps", last_message_);
  options_.max_steps = max_steps;
}

void ErkIntegrator::setMaxStepSize(double max_step) {
  check(ERKStepSetMaxStep(mem_, max_step), "ERKStepSetMaxStep", last_message_);
  options_.max_step = max_step;
}

void ErkIntegrator::setRootFunctions(int count, RootFunction g) {
  sundials_detail::checkRootFunctions(count, g);
  roots_ = std::move(g);
  n_roots_ = count;
  roots_found_.assign(static_cast<std::size_t>(count), 0);
  check(ERKStepRootInit(mem_, count, count > 0 ? &Callbacks::root : nullptr), "ERKStepRootInit", last_message_);
  if (count > 0) check(ERKStepSetNoInactiveRootWarn(mem_), "ERKStepSetNoInactiveRootWarn");
}

void ErkIntegrator::reset(double t0, const RefVecConst& y0) {
  checkSize("ErkIntegrator::reset: y0", y0.size(), y_.size());
  y_ = y0;  // y_ keeps its storage: the N_Vector still points at it
  t_ = t0;
  has_last_ = false;
  check(ERKStepReset(mem_, t0, nv(nv_y_)), "ERKStepReset", last_message_);
  base_ = Stats{};  // ERKStepReset keeps ARKODE's counters: stats() counts from here
  reused_ = 0;
  base_ = stats();
}

ErkIntegrator::Return ErkIntegrator::integrate(double tout, double tstop) {
  last_message_.clear();
  check(ERKStepSetStopTime(mem_, tstop), "ERKStepSetStopTime", last_message_);
  sunrealtype t_reached = t_;
  const int flag = ERKStepEvolve(mem_, tout, nv(nv_y_), &t_reached, ARK_NORMAL);
  t_ = t_reached;
  sundials_detail::rethrowPending(pending_);
  check(flag, "ERKStepEvolve", last_message_);
  if (flag == ARK_ROOT_RETURN) {
    if (n_roots_ > 0) check(ERKStepGetRootInfo(mem_, roots_found_.data()), "ERKStepGetRootInfo");
    return Return::Root;
  }
  std::fill(roots_found_.begin(), roots_found_.end(), 0);
  return flag == ARK_TSTOP_RETURN && t_reached < tout ? Return::StopTime : Return::Reached;
}

ErkIntegrator::Stats ErkIntegrator::stats() const {
  Stats s;
  check(ERKStepGetNumSteps(mem_, &s.steps), "ERKStepGetNumSteps");
  check(ERKStepGetNumRhsEvals(mem_, &s.rhs_evals), "ERKStepGetNumRhsEvals");
  check(ERKStepGetNumErrTestFails(mem_, &s.error_test_fails), "ERKStepGetNumErrTestFails");
  // Root-function evaluations since ERKStepRootInit (no root memory without root functions).
  if (n_roots_ > 0) check(ERKStepGetNumGEvals(mem_, &s.root_evals), "ERKStepGetNumGEvals");
  check(ERKStepGetLastStep(mem_, &s.last_step), "ERKStepGetLastStep");
  s.steps -= base_.steps;
  s.rhs_evals -= base_.rhs_evals + reused_;
  s.error_test_fails -= base_.error_test_fails;
  return s;
}

}  // namespace symdock
