// symdock — the bodies of the C callbacks that CVODES and ARKODE call (cvodes.cpp, erk.cpp): Eigen
// views of the serial vectors, and an exception of the user's function kept for integrate() to
// rethrow (the callback then reports an unrecoverable failure, -1).
#pragma once

#include "dynamics/integrator.hpp"

#include <nvector/nvector_serial.h>

#include <exception>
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

/// "<module>::<function>: <message>", as the error handlers keep it.
inline std::string message(const char* module, const char* function, const char* msg) {
  return std::string(module ? module : "") + "::" + (function ? function : "") + ": " + (msg ? msg : "");
}

}  // namespace symdock::sundials_detail
