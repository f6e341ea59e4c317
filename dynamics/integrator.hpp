// symdock — what the simulator asks of an ODE integrator: SUNDIALS CVODES' Adams and BDF
// (cvodes.hpp) or ARKODE's explicit Runge-Kutta (erk.hpp).  docs/physics.md §7 "Integration".
//
// The state lives in Eigen storage owned by the integrator; the callbacks receive Eigen::Ref views
// of SUNDIALS' own vectors (no copy, no allocation per call) and may throw: the exception is carried
// through SUNDIALS and rethrown from integrate(). Every failed SUNDIALS call throws SundialsError.
#pragma once

#include "kinematics/types.hpp"
#include "problems/errors.hpp"

#include <functional>
#include <string>
#include <vector>

namespace symdock {

/// A failed SUNDIALS call: what() = "<call> failed: <FLAG_NAME> (<flag>)[: <SUNDIALS message>]".
class SundialsError : public SolverError {
 public:
  SundialsError(const std::string& call, int flag, const std::string& what) : SolverError(what), call_(call), flag_(flag) {}
  const std::string& call() const { return call_; }
  int flag() const { return flag_; }

 private:
  std::string call_;
  int flag_;
};

class OdeIntegrator {
 public:
  /// ydot = f(t, y): a function of (t, y) alone between two reset()s (an integrator may answer a
  /// repeated (t, y) with its previous result). Must not allocate; may throw.
  using RhsFunction = std::function<void(double t, const Eigen::Ref<const VecX>& y, Eigen::Ref<VecX> ydot)>;
  /// g(t, y), one entry per root function.
  using RootFunction = std::function<void(double t, const Eigen::Ref<const VecX>& y, Eigen::Ref<VecX> g)>;

  /// Counters since the last reset() (CVODES and ARKODE both count from their re-initialisation);
  /// the Jacobian, linear-solver and nonlinear-iteration ones are CVODES' (0 for ARKODE).
  /// rhs_evals counts the evaluations of f made, not the ones answered from a previous result.
  struct Stats {
    long steps = 0, rhs_evals = 0, jac_evals = 0, lin_setups = 0, error_test_fails = 0;
    long nonlin_iters = 0, nonlin_conv_fails = 0, root_evals = 0, rhs_evals_jac = 0;
    double last_step = 0.0;
  };

  enum class Return {
    Reached,   ///< tout reached (also when tout == tstop: the integrator then lands exactly on tout)
    StopTime,  ///< the stop time was reached before tout
    Root,      ///< a root function changed sign; see rootsFound()
  };

  virtual ~OdeIntegrator() = default;

  virtual int size() const = 0;
  /// Root functions (count = 0 removes them).
  virtual void setRootFunctions(int count, RootFunction g) = 0;
  /// (Re)starts at (t0, y0), e.g. for zero-order-hold restarts after a command change.
  virtual void reset(double t0, const RefVecConst& y0) = 0;
  /// Integrates towards tout, never past tstop (pass tstop = tout to land exactly). Throws
  /// SundialsError on failure (e.g. too much work).
  virtual Return integrate(double tout, double tstop) = 0;
  /// Drops the callbacks and their captures; the integrator is idle until it is rebound.
  virtual void unbind() = 0;
  virtual Stats stats() const = 0;

  virtual double t() const = 0;
  virtual const VecX& y() const = 0;
  /// After Return::Root: rootsFound()[i] = +1/-1 when g_i crossed upwards/downwards, else 0.
  virtual const std::vector<int>& rootsFound() const = 0;
  /// The last message SUNDIALS reported through its error handler (empty if none).
  virtual const std::string& lastMessage() const = 0;
};

}  // namespace symdock
