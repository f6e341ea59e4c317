#include "campaign/flight.hpp"

#include "kinematics/chain.hpp"
#include "kinematics/symmetric_model.hpp"
#include "planner/collision.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <limits>
#include <stdexcept>

namespace symdock {

double traceClearance(const DockingProblem& problem, const std::vector<Points2>& points, const std::vector<VecX>& theta) {
  if (points.size() != theta.size()) {
    throw std::invalid_argument(fmt::format("traceClearance: {} point sets, {} joint vectors", points.size(), theta.size()));
  }
  const CollisionModel cmodel(problem);
  if (cmodel.numPairs() == 0) return std::numeric_limits<double>::infinity();
  CollisionData cdata(cmodel);
  const SymmetricModel& model = cmodel.model;
  const int n = problem.chain.numLinks();
  Points2 Psym(2, n + 1);
  VecX q(model.N);
  double c_min = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < points.size(); ++i) {
    symmetricJoints(n, theta[i], q);
    fullChainPoints(model, q, Psym);
    const double delta = (points[i] - Psym).colwise().norm().maxCoeff();
    const ClearanceSummary cs = clearanceSummary(cmodel, cdata, q);
    c_min = std::min(c_min, std::min(cs.obstacle - delta, cs.self - 2.0 * delta));
  }
  return c_min;
}

bool inCaptureWindow(const DockingProblem& problem, double v_n) {
  return v_n >= problem.target.capture_speed_min && v_n <= problem.target.capture_speed_max;
}

}  // namespace symdock
