// symdock — the RAII wrapper around SUNDIALS ARKODE's explicit Runge-Kutta stepper (ERKStep, 6.4):
// the Dormand-Prince 5(4) pair with its embedded error estimate, an OdeIntegrator
// (integrator.hpp).  docs/physics.md §7 "Integration".
//
// A one-step method: a restart (reset()) costs one step-size estimate and no order build-up, which
// is why the kinematic drive's flights, whose commands change at every sample, take it (a
// multistep method restarts at order 1 with a small step each time). The state is a serial
// N_Vector over Eigen storage with dynamics/cvodes_vector.hpp's arithmetic, as CVODES' is.
//
// The dense output is ARKODE's degree-4 Hermite interpolant, which evaluates f at t_n - h/3 (on the
// cubic interpolant) at every output and root check inside a step: the same (t, y) each time. The
// wrapper keeps f's last argument and result, and answers a call with the same (t, y), bit for bit,
// from them. That assumes f is a function of (t, y) alone between two reset()s, which is the
// OdeIntegrator contract (integrator.hpp); reset(), rebind() and unbind() forget the result.
#pragma once

#include "dynamics/integrator.hpp"

#include <exception>
#include <string>
#include <vector>

namespace symdock {

struct ErkOptions {
  double rtol = 1e-8;
  double atol = 1e-10;
  long max_steps = 100000;  ///< per integrate() call (ERKStepSetMaxNumSteps)
  double max_step = 0.0;    ///< 0: unlimited (ERKStepSetMaxStep)
  /// Answer a call of f at the (t, y) of the previous call, bit for bit, with its result instead
  /// of evaluating f again (see ErkIntegrator: the dense output's repeated evaluation).
  bool reuse_last_evaluation = true;
};

class ErkIntegrator final : public OdeIntegrator {
 public:
  using Options = ErkOptions;

  /// Creates the context and ARKODE memory (ERKStepCreate at t = 0, y = 0), the table and the
  /// tolerances. Call reset() with the real initial condition before integrate().
  ErkIntegrator(int size, RhsFunction rhs, const Options& options = {});
  ~ErkIntegrator() override;
  ErkIntegrator(const ErkIntegrator&) = delete;
  ErkIntegrator& operator=(const ErkIntegrator&) = delete;
  ErkIntegrator(ErkIntegrator&&) = delete;
  ErkIntegrator& operator=(ErkIntegrator&&) = delete;

  int size() const override { return static_cast<int>(y_.size()); }
  /// Reuses this integrator (of the same size) for another right-hand side and options: ERKStepReInit
  /// starts ARKODE as a new integrator, so that the next reset() and flight are a new integrator's,
  /// bit for bit. Throws std::logic_error for another size.
  void rebind(RhsFunction rhs, const Options& options);
  void unbind() override;

  void setTolerances(double rtol, double atol);  ///< ERKStepSStolerances
  void setMaxSteps(long max_steps);              ///< ERKStepSetMaxNumSteps
  void setMaxStepSize(double max_step);          ///< ERKStepSetMaxStep (0: unlimited)
  void setRootFunctions(int count, RootFunction g) override;  ///< ERKStepRootInit

  /// (Re)starts at (t0, y0): ERKStepReset (the step-size history and the initial step estimate
  /// start afresh; stats() counts steps, evaluations and failures from here, root-function
  /// evaluations from setRootFunctions()).
  void reset(double t0, const RefVecConst& y0) override;
  /// ERKStepEvolve (ARK_NORMAL) towards tout with the stop time tstop (ERKStepSetStopTime).
  Return integrate(double tout, double tstop) override;

  double t() const override { return t_; }
  const VecX& y() const override { return y_; }
  const std::vector<int>& rootsFound() const override { return roots_found_; }
  Stats stats() const override;
  const std::string& lastMessage() const override { return last_message_; }

 private:
  struct Callbacks;  // C trampolines (erk.cpp)
  friend struct Callbacks;
  void configure(const Options& options);
  void release() noexcept;

  Options options_;
  RhsFunction rhs_;
  RootFunction roots_;
  int n_roots_ = 0;
  VecX y_;
  std::vector<int> roots_found_;
  double t_ = 0.0;
  std::string last_message_;
  std::exception_ptr pending_;
  Stats base_;  // ARKODE's counters at the last reset()
  VecX last_y_, last_f_;  // f's last argument and result (valid with has_last_; Callbacks::rhs)
  double last_t_ = 0.0;
  bool has_last_ = false;
  long reused_ = 0;  // calls answered from them since the last reset()

  void* ctx_ = nullptr;   // SUNContext
  void* mem_ = nullptr;   // ARKODE (ERKStep) memory
  void* nv_y_ = nullptr;  // N_Vector over y_
};

}  // namespace symdock
