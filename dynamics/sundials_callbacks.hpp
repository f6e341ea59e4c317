// symdock — what the CVODES and ARKODE wrappers share (cvodes.cpp, erk.cpp): the bodies of the C
// callbacks (Eigen views of the serial vectors, and an exception of the user's function kept for
// integrate() to rethrow; the callback then reports an unrecoverable failure, -1), and the checks of
// setRootFunctions().
#pragma once

#include "dynamics/integrator.hpp"

#include <nvector/nvector_serial.h>

#include <exception>
#include <stdexcept>
#include <string>

namespace symdock::sundials_detail {

/// ydot = f(t, y).
inline int rhs(const OdeIntegrator::RhsFunction& f, std::exception_ptr& pending, double t, N_Vector y, N_Vector ydot) {
  const sunindextype n = N_VGetLength_Serial(y);
  try {
    const Eigen::Map<const VecX> y_map(N_VGetArrayPointer(y), n);
    Eigen::Map<VecX> ydot_map(N_VGetArrayPointer(ydot), n);
    f(t, y_map, ydot_map);
  } catch (...) {
    pending = std::current_exception();
    return -1;  // unrecoverable: the integrator returns its RHSFUNC_FAIL, integrate() rethrows
  }
  return 0;
}

/// gout = g(t, y), `count` entries.
inline int roots(const OdeIntegrator::RootFunction& g, int count, std::exception_ptr& pending, double t, N_Vector y,
                 double* gout) {
  try {
    const Eigen::Map<const VecX> y_map(N_VGetArrayPointer(y), N_VGetLength_Serial(y));
    Eigen::Map<VecX> g_map(gout, count);
    g(t, y_map, g_map);
  } catch (...) {
    pending = std::current_exception();
    return -1;
  }
  return 0;
}

/// Rethrows (and clears) the exception a callback kept.
inline void rethrowPending(std::exception_ptr& pending) {
  if (pending) {
    std::exception_ptr e = pending;
    pending = nullptr;
    std::rethrow_exception(e);
  }
}

/// setRootFunctions' arguments: count >= 0, and a function when count > 0.
inline void checkRootFunctions(int count, const OdeIntegrator::RootFunction& g) {
  if (count < 0) throw std::invalid_argument("setRootFunctions: count must be >= 0, got " + std::to_string(count));
  if (count > 0 && !g) throw std::invalid_argument("setRootFunctions: empty root function");
}

/// "<module>::<function>: <message>", as the error handlers keep it.
inline std::string message(const char* module, const char* function, const char* msg) {
  return std::string(module ? module : "") + "::" + (function ? function : "") + ": " + (msg ? msg : "");
}

}  // namespace symdock::sundials_detail
