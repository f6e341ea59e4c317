// symdock — the closed-form symmetric workspace of end A, its inner ellipse and the docking
// measure D.  docs/physics.md §5 (paper Eqs. 18-33, 40-41 with the corrections of docs/physics.md).
//
// The *workspace* is the set reachable by END A under symmetric motion, in the reference frame of
// docs/physics.md §2 (dimensional, metres), ignoring joint limits and link thickness (docs/physics.md §5: reachability
// under limits and collisions is the planner's to decide). End A is
//   X = l* + sum_i l_i cos phi_i,   Y = sum_i M_i l_i sin phi_i          (Eq. 2)
// with every phi_i free on the circle, so the workspace is mirror-symmetric about X = l* (phi -> pi
// - phi) and about Y = 0 (phi -> -phi). Its upper boundary for X >= l* is Eqs. 24-25: with
// r_i = sqrt(M_i^2 + lambda^2), i.e. phi_i = atan2(M_i, lambda) (Eq. 23),
//   X(lambda) = l* + sum_i l_i lambda / r_i,   Y(lambda) = sum_i l_i M_i^2 / r_i,  lambda in [0, inf);
// in normalised form x = 2X/l, y = 2Y/l, eps_i = 2 l_i / l, eps* = 2 l*/l. Along the boundary
// dY/dX = -lambda (lambda is the Lagrange multiplier of Eq. 22).
//
// Flat top. A link with M_i = 0 (possible only for the middle link pair of an even chain whose CoM
// sits at the pair's outer ends, s_N = 0) does not move Y, so at the top (lambda = 0) it may point
// anywhere: the boundary has a flat segment of height b = sum_{M_j>0} M_j l_j and half-width
// w = sum_{M_i=0} l_i around X = l*. Eq. 32 misses its area 4 w b. Here M_i <= kFlatTopM counts
// as zero everywhere (makeSymmetricModel leaves round-off of order 1e-16 where the exact value is
// 0); the geometric error of doing so is below kFlatTopM * l.
//
// Hot-loop functions (no allocation, O(N) or O(N log(1/eps))): boundaryPoint*, boundaryHeight,
// dockingMeasure, insideEllipse, insideWorkspace. The others allocate their result.
#pragma once

#include "kinematics/symmetric_model.hpp"
#include "kinematics/types.hpp"

namespace symdock {

/// M_i at or below this value (dimensionless, M_i in [0, 1]) is treated as exactly 0 (flat top).
inline constexpr double kFlatTopM = 1e-12;
/// Tolerance of insideWorkspace() relative to the total length l.
inline constexpr double kWorkspaceTolerance = 1e-12;

/// Normalised boundary point (x, y) of Eqs. 24-25, upper branch (y >= 0).
/// \param lambda >= 0 gives the branch x >= eps*; lambda = +inf gives the tip (1, 0); a negative
///        lambda gives the mirror image about x = eps* (the same formula, phi_i = atan2(M_i, lambda)).
///        lambda = 0 gives the limit lambda -> 0+, i.e. the right corner (eps* + 2w/l, 2b/l) of a flat top.
/// Throws std::invalid_argument for a NaN lambda.
Vec2 boundaryPointNormalised(const SymmetricModel& model, double lambda);
/// Dimensional boundary point (X, Y) [m] in the reference frame: (l/2) * boundaryPointNormalised().
Vec2 boundaryPoint(const SymmetricModel& model, double lambda);

/// The largest |Y| [m] reachable by end A at abscissa X [m] (reference frame); 0 outside
/// [l* - a, l* + a], a = l/2 - l*; b = sum M_i l_i on the flat top |X - l*| <= w.
/// Solves X(lambda) = X for lambda > 0 (X is strictly increasing in lambda) with TOMS 748 in
/// u = ln(lambda) inside an analytic bracket; the residual a - |X - l*| = sum l_i M_i^2 / (r_i (r_i
/// + lambda)) is evaluated without cancellation, so the result is accurate to round-off up to the tip.
double boundaryHeight(const SymmetricModel& model, double X);

/// The closed workspace boundary [m]: counter-clockwise, no repeated closing vertex. Starts at the
/// right tip (l* + a, 0) and runs over the upper-right arc, the flat top (its corners (l* +- w, b)
/// are vertices when w > 0), the upper-left, lower-left and lower-right arcs. Each quarter arc is
/// sampled uniformly in the angle-like parameter g(lambda) = (2/pi) sum_{M_i>0} (l_i / l_pos)
/// atan(M_i / lambda) in [0, 1] (l_pos = sum_{M_i>0} l_i): the ellipse angle when all M_i are
/// equal, and every link's share of the arc gets points in proportion to its length however small
/// its M_i. 4 K vertices (+2 with a flat top); O(K N log(1/eps)). Degenerate b = 0 (the
/// workspace is the segment Y = 0): its two end points.
/// Throws std::invalid_argument for samples_per_quarter < 2.
Points2 workspaceBoundary(const SymmetricModel& model, int samples_per_quarter = 200);

/// Workspace area [m^2]: 4 (l/2)^2 * Eq. 32 plus the flat-top rectangle 4 w b. The double sum of
/// Eq. 32 factorises into y(lambda) x'(lambda); it is integrated in u = ln(lambda) with adaptive
/// Gauss-Kronrod (Boost.Math) on pieces split at ln M_i (relative accuracy ~1e-12).
double workspaceArea(const SymmetricModel& model);
/// Signed shoelace area of a closed polygon (one vertex per column, no repeated closing vertex):
/// positive when counter-clockwise. 0 for fewer than 3 vertices.
double polygonArea(const Points2& polygon);

/// The inner ellipse of end A (docs/physics.md §5, Eq. 31/40 corrected): ((X - centre_x)/a)^2 + (Y/b)^2 = 1.
/// It is the set reached with all phi_i equal, so it lies inside the workspace.
struct Ellipse {
  double a = 0.0;         ///< semi-axis along X [m], l/2 - l*
  double b = 0.0;         ///< semi-axis along Y [m], sum M_i l_i
  double centre_x = 0.0;  ///< centre (centre_x, 0) [m], l* for end A
  double area() const;    ///< pi a b [m^2]
};
/// a = l/2 - l*, b = sum M_i l_i, centre (l*, 0).
Ellipse innerEllipse(const SymmetricModel& model);
/// `samples` points (centre_x + a cos t, b sin t), t = 2 pi k / samples, counter-clockwise.
/// Throws std::invalid_argument for samples < 3.
Points2 ellipsePolygon(const Ellipse& ellipse, int samples);

/// Docking measure (docs/physics.md §5, Eq. 41 corrected, dimensionless):
///   D = 1 - ((|X_t| - l*)/a)^2 - (Y_t/b)^2,  target (X_t, Y_t) [m] in the reference frame.
/// |X_t| makes D cover the ellipses of both ends (centres (+-l*, 0)). D = 1 at (l*, 0), 0 on the
/// ellipse, < 0 outside. Degenerate b = 0 (the workspace is a segment): D = 1 - ((|X_t| - l*)/a)^2
/// for Y_t = 0 and -inf otherwise.
double dockingMeasure(const SymmetricModel& model, const Vec2& target);
/// D > 0 (the target is strictly inside one of the ellipses).
bool insideEllipse(const SymmetricModel& model, const Vec2& target);
/// Target [m] in the workspace of end A: |Y_t| <= boundaryHeight(X_t), with a tolerance
/// tol = kWorkspaceTolerance * l both horizontally and vertically
/// (|Y_t| <= boundaryHeight at |X_t - l*| - tol, plus tol), so that boundary points count as inside
/// even at the tips, where the height has a vertical tangent.
bool insideWorkspace(const SymmetricModel& model, const Vec2& target);

struct WorkspaceSummary {
  double area = 0.0;           ///< workspaceArea() [m^2]
  double ellipse_area = 0.0;   ///< pi a b [m^2]
  double ellipse_ratio = 0.0;  ///< ellipse_area / area, in [pi/4, 1] (0 for a degenerate zero area)
  double x_min = 0.0;          ///< l* - a [m]
  double x_max = 0.0;          ///< l* + a [m]
  double y_max = 0.0;          ///< b = sum M_i l_i [m] (height of the top / flat top)
};
WorkspaceSummary summarizeWorkspace(const SymmetricModel& model);

}  // namespace symdock
