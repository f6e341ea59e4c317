// symdock — the vector arithmetic CVODES does on the integrator's state.  docs/physics.md §7.
//
// CVODES works on its state through the N_Vector operation table of the serial vector. The
// integrator's vectors are small (n to 3n entries), so CVODES spends much of its time in those
// operations' call overhead rather than in the arithmetic. installSerialVectorOps() replaces the
// table's entries CVODES (Adams or BDF, fixed-point or Newton iteration, root finding, dense
// output) calls with this file's own loops, which do the serial vector's arithmetic operation by
// operation, in the same order and with the same special cases (e.g. c (x + y) when both
// coefficients are equal), so that every result is the same to the bit. The fused and vector-array
// operations do what CVODES' generic fallbacks do when a vector has none: the same sequence of
// scalings and linear sums, vector by vector. Clones (N_VClone) copy the table, so CVODES' own work
// vectors get the same operations.
//
// makeFixedPointSolver() is the fixed-point (functional) iteration of the Adams method without
// acceleration, SUNNonlinSol_FixedPoint(y, 0) step for step: the same iterates, the same
// convergence tests (CVODES' own, through SetConvTestFn), counters and return codes, with its copies
// and differences done in place rather than through the vector interface.
#pragma once

struct _generic_N_Vector;
struct _generic_SUNNonlinearSolver;
struct _SUNContext;

namespace symdock {

/// Replaces the arithmetic entries of a serial N_Vector's operation table (see the file comment).
void installSerialVectorOps(_generic_N_Vector* v);

/// A fixed-point nonlinear solver for vectors like `y` (see the file comment); nullptr when out of
/// memory. Freed by SUNNonlinSolFree.
_generic_SUNNonlinearSolver* makeFixedPointSolver(_generic_N_Vector* y, _SUNContext* ctx);

}  // namespace symdock
