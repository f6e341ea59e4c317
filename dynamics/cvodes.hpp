// symdock — the one RAII wrapper around SUNDIALS CVODES (6.4), an OdeIntegrator (integrator.hpp).
// docs/physics.md §7.
//
// CVODES only, never CVODE: the two export the same symbols, and a binary linking both crashes. The state lives in Eigen storage owned by the
// wrapper, wrapped as a serial N_Vector (N_VMake_Serial) whose arithmetic operations are
// dynamics/cvodes_vector.hpp's (the serial vector's results, bit for bit, without its call
// overhead); the callbacks receive Eigen::Ref views of CVODES' own vectors (no copy, no allocation
// per call). Every SUNDIALS return flag goes through
// checkFlag(), which throws CvodesError naming the call, the flag and CVODES' own message.
#pragma once

#include "dynamics/integrator.hpp"

#include <exception>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace symdock {

/// A failed CVODES call (integrator.hpp's SundialsError).
using CvodesError = SundialsError;

/// Throws CvodesError when flag < 0 (a CVODES/CV_* flag; the name from CVodeGetReturnFlagName).
/// `detail` (optional) is appended, e.g. the message CVODES reported.
void checkFlag(int flag, const char* call, const std::string& detail = {});
/// The same for the linear-solver interface's CVLS_* flags (CVodeGetLinReturnFlagName).
void checkLinFlag(int flag, const char* call, const std::string& detail = {});

enum class CvodesMethod {
  Adams,  ///< non-stiff; fixed-point (functional) iteration unless CvodesOptions::newton_for_adams
  Bdf,    ///< stiff; Newton iteration with a dense matrix and dense direct linear solver
};

struct CvodesOptions {
  CvodesMethod method = CvodesMethod::Bdf;
  double rtol = 1e-8;
  double atol = 1e-10;
  long max_steps = 100000;  ///< per integrate() call (CVodeSetMaxNumSteps)
  double max_step = 0.0;    ///< 0: unlimited (CVodeSetMaxStep)
  bool newton_for_adams = false;
};

class CvodesIntegrator final : public OdeIntegrator {
 public:
  using Method = CvodesMethod;
  /// Dense Jacobian df/dy (column-major over SUNDenseMatrix_Data). Optional: without it CVODES uses
  /// its difference-quotient dense Jacobian.
  using JacobianFunction = std::function<void(double t, const Eigen::Ref<const VecX>& y,
                                              const Eigen::Ref<const VecX>& f, Eigen::Ref<MatX> J)>;

  using Options = CvodesOptions;

  /// Creates the context, CVODES memory (CVodeCreate + CVodeInit at t = 0, y = 0), tolerances and
  /// solvers. Call reset() with the real initial condition before integrate().
  CvodesIntegrator(int size, RhsFunction rhs, const Options& options = {});
  ~CvodesIntegrator() override;
  CvodesIntegrator(const CvodesIntegrator&) = delete;
  CvodesIntegrator& operator=(const CvodesIntegrator&) = delete;
  CvodesIntegrator(CvodesIntegrator&&) = delete;
  CvodesIntegrator& operator=(CvodesIntegrator&&) = delete;

  int size() const override { return static_cast<int>(y_.size()); }
  Method method() const { return options_.method; }

  /// Whether rebind() can take `size` and `options`: the same size, method and iteration.
  bool canRebind(int size, const Options& options) const;
  /// Reuses this integrator for another right-hand side and options (the pool of integrators a
  /// thread's simulators share, simulation.cpp): the tolerances and step limits of `options`, no
  /// root functions, no Jacobian. Call reset() before integrate(): CVodeReInit starts CVODES as a
  /// new integrator's first reset() does, so the flight is a new integrator's, bit for bit.
  /// Throws std::logic_error when !canRebind(size(), options).
  void rebind(RhsFunction rhs, const Options& options);
  /// Drops the callbacks and their captures; the integrator is idle until rebind().
  void unbind() override;

  void setTolerances(double rtol, double atol);        ///< CVodeSStolerances
  void setMaxSteps(long max_steps);                    ///< CVodeSetMaxNumSteps
  void setMaxStepSize(double max_step);                ///< CVodeSetMaxStep (0: unlimited)
  void setJacobian(JacobianFunction jac);              ///< CVodeSetJacFn (BDF / Newton only)
  /// CVodeRootInit with `count` functions (count = 0 removes them).
  void setRootFunctions(int count, RootFunction g) override;

  /// (Re)starts at (t0, y0): CVodeReInit, e.g. for zero-order-hold restarts after a command change.
  void reset(double t0, const RefVecConst& y0) override;
  /// Integrates towards tout (CV_NORMAL), never past tstop (CVodeSetStopTime) when tstop is given
  /// (pass tstop = tout to land exactly). Throws CvodesError on failure (e.g. CV_TOO_MUCH_WORK).
  Return integrate(double tout, double tstop) override;
  /// The same without setting a new stop time (CVODES keeps any earlier one that is still active).
  Return integrate(double tout);

  double t() const override { return t_; }
  const VecX& y() const override { return y_; }
  /// After Return::Root: rootsFound()[i] = +1/-1 when g_i crossed upwards/downwards, else 0.
  const std::vector<int>& rootsFound() const override { return roots_found_; }
  /// Interpolated k-th derivative of y at t within the last step (CVodeGetDky).
  void dky(double t, int k, RefVec out) const;
  Stats stats() const override;
  /// The last message CVODES reported through its error handler (empty if none).
  const std::string& lastMessage() const override { return last_message_; }

 private:
  struct Callbacks;  // C trampolines (cvodes.cpp)
  friend struct Callbacks;
  void release() noexcept;

  Options options_;
  RhsFunction rhs_;
  RootFunction roots_;
  JacobianFunction jac_;
  int n_roots_ = 0;
  VecX y_;
  VecX dky_buffer_;
  std::vector<int> roots_found_;
  double t_ = 0.0;
  std::string last_message_;
  std::exception_ptr pending_;

  // SUNDIALS handles, opaque here so that the header does not pull in the C headers.
  void* ctx_ = nullptr;   // SUNContext
  void* mem_ = nullptr;   // CVODES memory
  void* nv_y_ = nullptr;  // N_Vector over y_
  void* nv_dky_ = nullptr;
  void* A_ = nullptr;     // SUNMatrix
  void* LS_ = nullptr;    // SUNLinearSolver
  void* NLS_ = nullptr;   // SUNNonlinearSolver (fixed point, Adams)
};

}  // namespace symdock
