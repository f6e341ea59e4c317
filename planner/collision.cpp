#include "planner/collision.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace symdock {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }
double clamp01(double x) { return std::clamp(x, 0.0, 1.0); }

/// A witness point: (1 - t) P_link + t P_{link+1}, or a static point (link < 0).
struct Witness {
  int link = -1;
  double t = 0.0;
};

/// One evaluated pair: value = signed core distance (before the radius), gradient n^T (dW1 - dW2).
struct PairEval {
  double value = kInf;
  Vec2 n = Vec2::Zero();
  Witness w1, w2;
};

Vec2 unitNormal(const Vec2& e) { return perp(e) / e.norm(); }

/// Closest points of the segments p1 + s d1 and p2 + t d2, s, t in [0, 1] (Ericson, RTCD 5.1.9).
void closestSegmentSegment(const Vec2& p1, const Vec2& q1, const Vec2& p2, const Vec2& q2, double& s, double& t) {
  const Vec2 d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  if (a <= 0.0 && e <= 0.0) {
    s = t = 0.0;
    return;
  }
  if (a <= 0.0) {
    s = 0.0;
    t = clamp01(f / e);
    return;
  }
  const double c = d1.dot(r);
  if (e <= 0.0) {
    t = 0.0;
    s = clamp01(-c / a);
    return;
  }
  const double b = d1.dot(d2), denom = a * e - b * b;
  s = (denom > 1e-14 * a * e) ? clamp01((b * f - c * e) / denom) : 0.0;
  t = (b * s + f) / e;
  if (t < 0.0) {
    t = 0.0;
    s = clamp01(-c / a);
  } else if (t > 1.0) {
    t = 1.0;
    s = clamp01((b - c) / a);
  }
}

/// Link a = segment A0 A1 against link b = segment B0 B1.
PairEval segmentSegment(int la, const Vec2& A0, const Vec2& A1, int lb, const Vec2& B0, const Vec2& B1) {
  PairEval ev;
  const Vec2 e1 = A1 - A0, e2 = B1 - B0;
  const double o1 = cross(e1, B0 - A0), o2 = cross(e1, B1 - A0);
  const double o3 = cross(e2, A0 - B0), o4 = cross(e2, A1 - B0);
  if (o1 * o2 < 0.0 && o3 * o4 < 0.0) {  // proper crossing: minus the penetration depth
    const double n1 = e1.norm(), n2 = e2.norm();
    const Vec2 u1 = perp(e1) / n1, u2 = perp(e2) / n2;
    double depth = kInf;
    const Vec2* Bs[2] = {&B0, &B1};
    const double sB[2] = {o1 / n1, o2 / n1};
    for (int j = 0; j < 2; ++j) {  // endpoint B_j against the line of A: clearance = -|sigma|
      if (std::abs(sB[j]) < depth) {
        depth = std::abs(sB[j]);
        ev.n = (sB[j] >= 0.0 ? 1.0 : -1.0) * u1;  // (B_j - W) / |B_j - W|; grad = n^T (dW - dB_j)
        ev.w1 = {la, (*Bs[j] - A0).dot(e1) / (n1 * n1)};
        ev.w2 = {lb, static_cast<double>(j)};
      }
    }
    const Vec2* As[2] = {&A0, &A1};
    const double sA[2] = {o3 / n2, o4 / n2};
    for (int j = 0; j < 2; ++j) {  // endpoint A_j against the line of B: grad = -m^T (dA_j - dW)
      if (std::abs(sA[j]) < depth) {
        depth = std::abs(sA[j]);
        ev.n = -(sA[j] >= 0.0 ? 1.0 : -1.0) * u2;
        ev.w1 = {la, static_cast<double>(j)};
        ev.w2 = {lb, (*As[j] - B0).dot(e2) / (n2 * n2)};
      }
    }
    ev.value = -depth;
    return ev;
  }
  double s = 0.0, t = 0.0;
  closestSegmentSegment(A0, A1, B0, B1, s, t);
  const Vec2 diff = (A0 + s * e1) - (B0 + t * e2);
  const double d = diff.norm();
  ev.value = d;
  ev.n = d > 0.0 ? Vec2(diff / d) : unitNormal(e1);
  ev.w1 = {la, s};
  ev.w2 = {lb, t};
  return ev;
}

/// Link l = segment A0 A1 against a disc centre c (the disc radius is in the pair's radius).
PairEval segmentPoint(int l, const Vec2& A0, const Vec2& A1, const Vec2& c) {
  PairEval ev;
  const Vec2 e = A1 - A0;
  const double t = clamp01((c - A0).dot(e) / e.squaredNorm());
  const Vec2 diff = A0 + t * e - c;
  const double d = diff.norm();
  ev.value = d;
  ev.n = d > 0.0 ? Vec2(diff / d) : unitNormal(e);
  ev.w1 = {l, t};
  return ev;
}

/// Link l = segment A0 A1 against a convex counter-clockwise polygon.
PairEval segmentPolygon(int l, const Vec2& A0, const Vec2& A1, const std::vector<Vec2>& V) {
  PairEval ev;
  const std::size_t nv = V.size();
  const Vec2 e = A1 - A0;
  const double e2 = e.squaredNorm();
  bool separated = false;
  double depth = kInf;
  // Separating axes 1: the polygon's outward edge normals (static).
  for (std::size_t i = 0; i < nv && !separated; ++i) {
    const Vec2 ed = V[(i + 1) % nv] - V[i];
    const Vec2 u = Vec2(ed.y(), -ed.x()) / ed.norm();
    double minP = kInf, maxP = -kInf;
    for (const Vec2& v : V) {
      const double p = u.dot(v);
      minP = std::min(minP, p);
      maxP = std::max(maxP, p);
    }
    const double s0 = u.dot(A0), s1 = u.dot(A1);
    const int jmin = s0 <= s1 ? 0 : 1, jmax = 1 - jmin;
    const double plus = maxP - std::min(s0, s1);   // push the segment along +u
    const double minus = std::max(s0, s1) - minP;  // push it along -u
    if (plus <= 0.0 || minus <= 0.0) {
      separated = true;
      break;
    }
    if (plus < depth) {  // clearance = u . A_jmin - maxP
      depth = plus;
      ev.n = u;
      ev.w1 = {l, static_cast<double>(jmin)};
    }
    if (minus < depth) {  // clearance = minP - u . A_jmax
      depth = minus;
      ev.n = -u;
      ev.w1 = {l, static_cast<double>(jmax)};
    }
  }
  if (!separated) {  // axis 2: the segment's normal (rotates with the link)
    const Vec2 us = unitNormal(e);
    double smin = kInf, smax = -kInf;
    std::size_t imin = 0, imax = 0;
    for (std::size_t i = 0; i < nv; ++i) {
      const double s = us.dot(V[i] - A0);
      if (s < smin) smin = s, imin = i;
      if (s > smax) smax = s, imax = i;
    }
    if (smax <= 0.0 || smin >= 0.0) {
      separated = true;
    } else {
      if (smax < depth) {  // clearance = -sigma(v) = u_s^T (W - v): grad u_s^T dW, W the foot of v
        depth = smax;
        ev.n = us;
        ev.w1 = {l, (V[imax] - A0).dot(e) / e2};
      }
      if (-smin < depth) {  // clearance = sigma(v): grad -u_s^T dW
        depth = -smin;
        ev.n = -us;
        ev.w1 = {l, (V[imin] - A0).dot(e) / e2};
      }
    }
  }
  if (!separated) {
    ev.value = -depth;
    ev.w2 = {};
    return ev;
  }
  // Disjoint: the distance is attained between the segment and one polygon edge.
  for (std::size_t i = 0; i < nv; ++i) {
    const Vec2& P = V[i];
    const Vec2& Q = V[(i + 1) % nv];
    double s = 0.0, t = 0.0;
    closestSegmentSegment(A0, A1, P, Q, s, t);
    const Vec2 diff = (A0 + s * e) - (P + t * (Q - P));
    const double d = diff.norm();
    if (d < ev.value) {
      ev.value = d;
      ev.n = d > 0.0 ? Vec2(diff / d) : unitNormal(e);
      ev.w1 = {l, s};
    }
  }
  ev.w2 = {};
  return ev;
}

PairEval evaluatePair(const CollisionModel& cm, CollisionData& data, const CollisionPair& p) {
  ++data.exact_pair_evaluations;
  const auto P = [&](int k) -> Vec2 { return data.points.col(k); };
  PairEval ev;
  if (p.kind == CollisionPair::Kind::SelfLinks) {
    ev = segmentSegment(p.link, P(p.link), P(p.link + 1), p.other, P(p.other), P(p.other + 1));
  } else {
    const Obstacle& ob = cm.obstacles[static_cast<std::size_t>(p.other)];
    if (ob.kind == Obstacle::Kind::Circle) {
      ev = segmentPoint(p.link, P(p.link), P(p.link + 1), ob.circle.center);
    } else {
      ev = segmentPolygon(p.link, P(p.link), P(p.link + 1), ob.polygon.vertices);
    }
  }
  ev.value -= p.radius;
  return ev;
}

/// row += sign * n^T dW/dq for the witness w.
template <typename Row>
void addWitnessRow(const CollisionData& data, const Witness& w, const Vec2& n, double sign, Row&& row) {
  if (w.link < 0) return;
  const MatX& J = data.point_jacobian;
  const int r0 = 2 * w.link, r1 = 2 * (w.link + 1);
  const double a = sign * (1.0 - w.t), b = sign * w.t;
  for (Eigen::Index j = 0; j < J.cols(); ++j) {
    row(j) += a * (n.x() * J(r0, j) + n.y() * J(r0 + 1, j)) + b * (n.x() * J(r1, j) + n.y() * J(r1 + 1, j));
  }
}

void checkObstacle(const Obstacle& ob, std::size_t index) {
  const std::string where = "CollisionModel: obstacle " + std::to_string(index + 1);
  if (ob.kind == Obstacle::Kind::Circle) {
    if (!(ob.circle.radius > 0.0) || !ob.circle.center.allFinite()) {
      throw std::invalid_argument(where + ": circle needs a finite centre and a radius > 0");
    }
  } else if (ob.polygon.vertices.size() < 3) {
    throw std::invalid_argument(where + ": polygon needs >= 3 vertices, got " +
                                std::to_string(ob.polygon.vertices.size()));
  }
}

// ---- Broad phase (collision.hpp, "Broad phase") ----------------------------------------------

/// Above the rounding of the boxes' gaps and of the exact distances of chains of a few metres.
constexpr double kBroadPhaseSlack = 1e-9;  // [m]

/// Links per leaf of the tree, at most: inside two leaves the link pairs are looped over (with
/// their own boxes), cheaper than descending further.
constexpr int kLeafLinks = 4;

/// Appends the subtree of the links [lo, hi) in pre-order; returns its root's index.
int buildLinkTree(CollisionModel& cm, int lo, int hi) {
  const int index = static_cast<int>(cm.tree.size());
  cm.tree.push_back({lo, hi, -1, -1, 0.0});
  double r = 0.0;
  for (int k = lo; k < hi; ++k) r = std::max(r, cm.link_radius[static_cast<std::size_t>(k)]);
  cm.tree[static_cast<std::size_t>(index)].radius = r;
  if (hi - lo > kLeafLinks) {
    const int mid = lo + (hi - lo) / 2;
    const int left = buildLinkTree(cm, lo, mid);
    const int right = buildLinkTree(cm, mid, hi);
    cm.tree[static_cast<std::size_t>(index)].left = left;
    cm.tree[static_cast<std::size_t>(index)].right = right;
  }
  return index;
}

BoundingBox2 unite(const BoundingBox2& a, const BoundingBox2& b) {
  return {std::min(a.x0, b.x0), std::min(a.y0, b.y0), std::max(a.x1, b.x1), std::max(a.y1, b.y1)};
}

/// data.link_boxes and data.boxes of the points P: every link's segment, then the nodes as unions
/// (children follow their parent in pre-order, so a reverse sweep sees them first).
void computeBoxes(const CollisionModel& cm, const Points2& P, CollisionData& data) {
  const int n = cm.model.n_links;
  for (int k = 0; k < n; ++k) {
    const double ax = P(0, k), ay = P(1, k), bx = P(0, k + 1), by = P(1, k + 1);
    data.link_boxes[static_cast<std::size_t>(k)] = {std::min(ax, bx), std::min(ay, by), std::max(ax, bx), std::max(ay, by)};
  }
  for (std::size_t i = cm.tree.size(); i-- > 0;) {
    const LinkTreeNode& node = cm.tree[i];
    if (node.left < 0) {
      BoundingBox2 b = data.link_boxes[static_cast<std::size_t>(node.lo)];
      for (int k = node.lo + 1; k < node.hi; ++k) b = unite(b, data.link_boxes[static_cast<std::size_t>(k)]);
      data.boxes[i] = b;
    } else {
      data.boxes[i] = unite(data.boxes[static_cast<std::size_t>(node.left)], data.boxes[static_cast<std::size_t>(node.right)]);
    }
  }
}

/// Squared gap between two boxes (0 when they overlap or touch).
double gap2(const BoundingBox2& a, const BoundingBox2& b) {
  const double dx = std::max({0.0, a.x0 - b.x1, b.x0 - a.x1});
  const double dy = std::max({0.0, a.y0 - b.y1, b.y0 - a.y1});
  return dx * dx + dy * dy;
}

/// Every pair between the contents of two boxes with squared gap g2, whose radius sums are at most
/// rsum, has a signed clearance above `best`: disjoint boxes, gap - rsum - slack > best.
bool skippable(double g2, double rsum, double best) {
  if (!(g2 > 0.0)) return false;
  const double t = best + rsum + kBroadPhaseSlack;
  return t <= 0.0 || g2 > t * t;
}

/// The smallest value and, among equal values, the lowest pair index.
struct Smallest {
  double value = kInf;
  int pair = -1;
  void offer(double v, int p) {
    if (v < value || (v == value && p < pair)) value = v, pair = p;
  }
};

int selfPairIndex(const CollisionModel& cm, int k, int k2) {
  return cm.num_obstacle_pairs + cm.self_row_begin[static_cast<std::size_t>(k)] + (k2 - k - 2);
}

/// Dual traversal of the tree for self pairs (k, k2), k2 >= k + 2, and with `kept_only` only the
/// layout's (k + k2 <= n - 1). leaf(k, k2, best) evaluates one pair.
template <class Leaf>
struct SelfTraversal {
  const CollisionModel& cm;
  const CollisionData& data;
  bool kept_only;
  Leaf& leaf;
  Smallest& best;

  bool hasPairs(const LinkTreeNode& A, const LinkTreeNode& B) const {
    if (B.hi - 1 < A.lo + 2) return false;
    return !kept_only || A.lo + std::max(B.lo, A.lo + 2) <= cm.model.n_links - 1;
  }
  const LinkTreeNode& node(int i) const { return cm.tree[static_cast<std::size_t>(i)]; }
  double gap(int a, int b) const {
    return gap2(data.boxes[static_cast<std::size_t>(a)], data.boxes[static_cast<std::size_t>(b)]);
  }
  /// The link pair (k, k2), k2 >= k + 2 given, unless the layout drops it or its boxes skip it.
  void linkPair(int k, int k2) {
    if (kept_only && k + k2 > cm.model.n_links - 1) return;
    const double g2 = gap2(data.link_boxes[static_cast<std::size_t>(k)], data.link_boxes[static_cast<std::size_t>(k2)]);
    const double rsum = cm.link_radius[static_cast<std::size_t>(k)] + cm.link_radius[static_cast<std::size_t>(k2)];
    if (!skippable(g2, rsum, best.value)) leaf(k, k2, best);
  }

  void within(int a) {  // the pairs inside node a
    const LinkTreeNode& A = node(a);
    if (!hasPairs(A, A)) return;
    if (A.left < 0) {
      for (int k = A.lo; k < A.hi; ++k) {
        for (int k2 = k + 2; k2 < A.hi; ++k2) linkPair(k, k2);
      }
      return;
    }
    within(A.left);
    between(A.left, A.right, gap(A.left, A.right));
    within(A.right);
  }
  void between(int a, int b, double g2) {  // node a's links all before node b's
    const LinkTreeNode& A = node(a);
    const LinkTreeNode& B = node(b);
    if (!hasPairs(A, B) || skippable(g2, A.radius + B.radius, best.value)) return;
    if (A.left < 0 && B.left < 0) {
      for (int k = A.lo; k < A.hi; ++k) {
        for (int k2 = std::max(B.lo, k + 2); k2 < B.hi; ++k2) linkPair(k, k2);
      }
      return;
    }
    const bool split_a = B.left < 0 || (A.left >= 0 && A.hi - A.lo >= B.hi - B.lo);
    const int c1 = split_a ? A.left : B.left, c2 = split_a ? A.right : B.right;
    const double g1 = split_a ? gap(c1, b) : gap(a, c1), g2b = split_a ? gap(c2, b) : gap(a, c2);
    const bool first = g1 <= g2b;  // nearer child first: a small bound early skips more
    const int x = first ? c1 : c2, y = first ? c2 : c1;
    const double gx = first ? g1 : g2b, gy = first ? g2b : g1;
    if (split_a) {
      between(x, b, gx);
      between(y, b, gy);
    } else {
      between(a, x, gx);
      between(a, y, gy);
    }
  }
};

/// Traversal of the tree against obstacle o's core box; leaf(k, best) evaluates one pair.
template <class Leaf>
void obstacleTraversal(const CollisionModel& cm, const CollisionData& data, int o, int a, double g2, Leaf& leaf,
                       Smallest& best) {
  const LinkTreeNode& A = cm.tree[static_cast<std::size_t>(a)];
  const double extra = cm.obstacle_extra_radius[static_cast<std::size_t>(o)];
  if (skippable(g2, A.radius + extra, best.value)) return;
  const BoundingBox2& ob = cm.obstacle_box[static_cast<std::size_t>(o)];
  if (A.left < 0) {
    for (int k = A.lo; k < A.hi; ++k) {
      const double gk = gap2(data.link_boxes[static_cast<std::size_t>(k)], ob);
      if (!skippable(gk, cm.link_radius[static_cast<std::size_t>(k)] + extra, best.value)) leaf(k, best);
    }
    return;
  }
  const double gl = gap2(data.boxes[static_cast<std::size_t>(A.left)], ob);
  const double gr = gap2(data.boxes[static_cast<std::size_t>(A.right)], ob);
  if (gl <= gr) {
    obstacleTraversal(cm, data, o, A.left, gl, leaf, best);
    obstacleTraversal(cm, data, o, A.right, gr, leaf, best);
  } else {
    obstacleTraversal(cm, data, o, A.right, gr, leaf, best);
    obstacleTraversal(cm, data, o, A.left, gl, leaf, best);
  }
}

/// Smallest obstacle clearance over the layout's pairs at data.points (boxes computed).
Smallest smallestObstacleClearance(const CollisionModel& cm, CollisionData& data) {
  Smallest best;
  const int n_obs = static_cast<int>(cm.obstacles.size());
  const int hint = data.hint_obstacle_pair;
  if (hint >= 0 && hint < cm.num_obstacle_pairs) best.offer(evaluatePair(cm, data, cm.pairs[static_cast<std::size_t>(hint)]).value, hint);
  for (int o = 0; o < n_obs; ++o) {
    auto leaf = [&](int k, Smallest& b) {
      const int p = k * n_obs + o;
      if (p != hint) b.offer(evaluatePair(cm, data, cm.pairs[static_cast<std::size_t>(p)]).value, p);
    };
    obstacleTraversal(cm, data, o, 0, gap2(data.boxes[0], cm.obstacle_box[static_cast<std::size_t>(o)]), leaf, best);
  }
  data.hint_obstacle_pair = best.pair;
  return best;
}

}  // namespace

CollisionModel::CollisionModel(const DockingProblem& problem)
    : CollisionModel(problem.chain, problem.obstacles, problem.planning.clearance) {}

CollisionModel::CollisionModel(const ChainModel& chain, std::vector<Obstacle> obstacles_in, double clearance_in)
    : model(makeSymmetricModel(chain)), obstacles(std::move(obstacles_in)), clearance(clearance_in) {
  if (!std::isfinite(clearance) || clearance < 0.0) {
    throw std::invalid_argument("CollisionModel: clearance must be finite and >= 0, got " + std::to_string(clearance));
  }
  for (std::size_t o = 0; o < obstacles.size(); ++o) checkObstacle(obstacles[o], o);
  const int n = model.n_links;
  radius.resize(n);
  for (int k = 0; k < n; ++k) radius(k) = chain.links[static_cast<std::size_t>(k)].radius;

  const int n_obs = static_cast<int>(obstacles.size());
  for (int k = 0; k < n; ++k) {
    for (int o = 0; o < n_obs; ++o) {
      const Obstacle& ob = obstacles[static_cast<std::size_t>(o)];
      const double r = radius(k) + (ob.kind == Obstacle::Kind::Circle ? ob.circle.radius : 0.0);
      pairs.push_back({CollisionPair::Kind::LinkObstacle, k, o, r});
    }
  }
  num_obstacle_pairs = static_cast<int>(pairs.size());
  for (int k = 0; k < n; ++k) {
    for (int k2 = k + 2; k2 < n; ++k2) {
      const int mk = n - 1 - k2, mk2 = n - 1 - k;  // mirror pair, mk < mk2
      if (std::make_pair(mk, mk2) < std::make_pair(k, k2)) continue;  // kept as its mirror
      const double r = std::max(radius(k) + radius(k2), radius(mk) + radius(mk2));
      pairs.push_back({CollisionPair::Kind::SelfLinks, k, k2, r});
    }
  }
  layout_pairs = numPairs();
  self_row_begin.assign(static_cast<std::size_t>(n), 0);
  for (int k = 0, row = 0; k < n; ++k) {  // kept: k + 2 <= k' <= n - 1 - k
    self_row_begin[static_cast<std::size_t>(k)] = row;
    row += std::max(0, n - 1 - k - (k + 2) + 1);
  }
  link_radius.resize(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) link_radius[static_cast<std::size_t>(k)] = std::max(radius(k), radius(n - 1 - k));
  buildLinkTree(*this, 0, n);
  for (const Obstacle& ob : obstacles) {
    if (ob.kind == Obstacle::Kind::Circle) {
      const Vec2& c = ob.circle.center;
      obstacle_box.push_back({c.x(), c.y(), c.x(), c.y()});
      obstacle_extra_radius.push_back(ob.circle.radius);
    } else {
      BoundingBox2 b{kInf, kInf, -kInf, -kInf};
      for (const Vec2& v : ob.polygon.vertices) b = {std::min(b.x0, v.x()), std::min(b.y0, v.y()), std::max(b.x1, v.x()), std::max(b.y1, v.y())};
      obstacle_box.push_back(b);
      obstacle_extra_radius.push_back(0.0);
    }
  }
  lever_arm.resize(model.N);
  double cum = 0.0;
  for (int j = 0; j < model.N; ++j) {
    cum += model.l(j);
    lever_arm(j) = model.c(j) * cum;
  }
}

CollisionData::CollisionData(const CollisionModel& cm)
    : points(Points2::Zero(2, cm.model.n_links + 1)),
      point_jacobian(MatX::Zero(2 * (cm.model.n_links + 1), cm.model.N)),
      phi(VecX::Zero(cm.model.N)),
      values(VecX::Zero(cm.numPairs())),
      boxes(cm.tree.size()),
      link_boxes(static_cast<std::size_t>(cm.model.n_links)),
      cos_phi(VecX::Zero(cm.model.N)),
      sin_phi(VecX::Zero(cm.model.N)) {}

CollisionModel CollisionModel::restrictedTo(const std::vector<int>& pair_indices) const {
  CollisionModel out = *this;
  out.pairs.clear();
  out.num_obstacle_pairs = 0;
  out.tree.clear();
  int previous = -1;
  for (const int p : pair_indices) {
    if (p < 0 || p >= numPairs() || p <= previous) {
      throw std::invalid_argument("CollisionModel::restrictedTo: pair " + std::to_string(p) +
                                  " is outside [0, " + std::to_string(numPairs()) + ") or out of order");
    }
    previous = p;
    out.pairs.push_back(pairs[static_cast<std::size_t>(p)]);
    if (p < num_obstacle_pairs) ++out.num_obstacle_pairs;
  }
  return out;
}

void computeChainGeometry(const CollisionModel& cm, CollisionData& data, const RefVecConst& q, bool with_jacobian) {
  const SymmetricModel& m = cm.model;
  const int N = m.N, n = m.n_links;
  checkSize("computeChainGeometry: q", q.size(), N);
  double acc = 0.0;
  for (int i = N - 1; i >= 0; --i) {
    acc += m.c(i) * q(i);
    data.phi(i) = acc;
  }
  for (int i = 0; i < N; ++i) {
    data.cos_phi(i) = std::cos(data.phi(i));
    data.sin_phi(i) = std::sin(data.phi(i));
  }
  double X = m.l_star, Y = 0.0;
  for (int i = 0; i < N; ++i) {  // Eq. 2
    X += m.l(i) * data.cos_phi(i);
    Y += m.Ml(i) * data.sin_phi(i);
  }
  data.points.col(0) = Vec2(X, Y);
  for (int i = 0; i < N; ++i) {
    data.points.col(i + 1) = data.points.col(i) - m.l(i) * Vec2(data.cos_phi(i), data.sin_phi(i));
  }
  for (int i = 0; i <= N; ++i) data.points.col(n - i) = Vec2(-data.points(0, i), data.points(1, i));

  if (!with_jacobian) return;
  MatX& J = data.point_jacobian;
  double sx = 0.0, sy = 0.0;
  for (int j = 0; j < N; ++j) {  // J_0 = J_v, Eq. 11
    sx += m.l(j) * data.sin_phi(j);
    sy += m.Ml(j) * data.cos_phi(j);
    J(0, j) = -m.c(j) * sx;
    J(1, j) = m.c(j) * sy;
  }
  for (int i = 0; i < N; ++i) {  // P_{i+1} = P_i - l_i e(phi_i), dphi_i/dq_j = c_j [j >= i]
    const double s = data.sin_phi(i), c = data.cos_phi(i);
    for (int j = 0; j < N; ++j) {
      double dx = J(2 * i, j), dy = J(2 * i + 1, j);
      if (j >= i) {
        dx += m.l(i) * s * m.c(j);
        dy -= m.l(i) * c * m.c(j);
      }
      J(2 * i + 2, j) = dx;
      J(2 * i + 3, j) = dy;
    }
  }
  for (int i = 0; i <= N; ++i) {  // mirror: J_{n-i} = diag(-1, 1) J_i
    for (int j = 0; j < N; ++j) {
      J(2 * (n - i), j) = -J(2 * i, j);
      J(2 * (n - i) + 1, j) = J(2 * i + 1, j);
    }
  }
}

void pairClearances(const CollisionModel& cm, CollisionData& data, const RefVecConst& q, RefVec values,
                    MatX* gradient) {
  checkSize("pairClearances: q", q.size(), cm.model.N);
  checkSize("pairClearances: values", values.size(), cm.numPairs());
  computeChainGeometry(cm, data, q, gradient != nullptr);
  if (gradient) {
    if (gradient->rows() != cm.numPairs() || gradient->cols() != cm.model.N) gradient->resize(cm.numPairs(), cm.model.N);
    gradient->setZero();
  }
  for (int p = 0; p < cm.numPairs(); ++p) {
    const PairEval ev = evaluatePair(cm, data, cm.pairs[static_cast<std::size_t>(p)]);
    values(p) = ev.value;
    if (gradient) {
      addWitnessRow(data, ev.w1, ev.n, 1.0, gradient->row(p));
      addWitnessRow(data, ev.w2, ev.n, -1.0, gradient->row(p));
    }
  }
}

namespace {

/// The all-pairs loops (a model without a broad phase).
ClearanceSummary allPairsSummary(const CollisionModel& cm, CollisionData& data) {
  ClearanceSummary s{kInf, kInf, -1, -1};
  for (int p = 0; p < cm.numPairs(); ++p) {
    const double v = evaluatePair(cm, data, cm.pairs[static_cast<std::size_t>(p)]).value;
    if (p < cm.num_obstacle_pairs) {
      if (v < s.obstacle) s.obstacle = v, s.obstacle_pair = p;
    } else if (v < s.self) {
      s.self = v, s.self_pair = p;
    }
  }
  return s;
}

/// The symmetric geometry's summary at data.points.
ClearanceSummary symmetricSummary(const CollisionModel& cm, CollisionData& data) {
  if (!cm.hasBroadPhase()) return allPairsSummary(cm, data);
  computeBoxes(cm, data.points, data);
  const Smallest obstacle = smallestObstacleClearance(cm, data);
  Smallest self;
  const int hint = data.hint_self_pair;
  if (hint >= cm.num_obstacle_pairs && hint < cm.numPairs()) {
    self.offer(evaluatePair(cm, data, cm.pairs[static_cast<std::size_t>(hint)]).value, hint);
  }
  auto leaf = [&](int k, int k2, Smallest& b) {
    const int p = selfPairIndex(cm, k, k2);
    if (p != hint) b.offer(evaluatePair(cm, data, cm.pairs[static_cast<std::size_t>(p)]).value, p);
  };
  SelfTraversal<decltype(leaf)>{cm, data, true, leaf, self}.within(0);
  data.hint_self_pair = self.pair;
  return {obstacle.value, self.value, obstacle.pair, self.pair};
}

}  // namespace

double postureClearance(const CollisionModel& cm, CollisionData& data, const RefVecConst& q, int* pair) {
  checkSize("postureClearance: q", q.size(), cm.model.N);
  computeChainGeometry(cm, data, q, false);
  const ClearanceSummary s = symmetricSummary(cm, data);
  // Obstacle pairs precede the self pairs: on a tie the obstacle pair is the first.
  const bool obstacle = s.obstacle <= s.self;
  if (pair) *pair = obstacle ? s.obstacle_pair : s.self_pair;
  return obstacle ? s.obstacle : s.self;
}

ClearanceSummary clearanceSummary(const CollisionModel& cm, CollisionData& data, const RefVecConst& q) {
  checkSize("clearanceSummary: q", q.size(), cm.model.N);
  computeChainGeometry(cm, data, q, false);
  return symmetricSummary(cm, data);
}

ClearanceSummary pointClearances(const CollisionModel& cm, CollisionData& data, const Points2& P) {
  const int n = cm.model.n_links;
  if (P.cols() != n + 1) {
    throw std::invalid_argument("pointClearances: " + std::to_string(P.cols()) + " joint points, the chain has " +
                                std::to_string(n + 1));
  }
  data.points = P;
  // A chain that is not symmetric: each self pair with its mirror image, each with its own radii.
  const auto self = [&](int a, int b) {
    ++data.exact_pair_evaluations;
    return segmentSegment(a, P.col(a), P.col(a + 1), b, P.col(b), P.col(b + 1)).value - cm.radius(a) - cm.radius(b);
  };
  if (!cm.hasBroadPhase()) {
    ClearanceSummary s{kInf, kInf, -1, -1};
    for (int p = 0; p < cm.numPairs(); ++p) {
      const CollisionPair& pair = cm.pairs[static_cast<std::size_t>(p)];
      if (p < cm.num_obstacle_pairs) {
        const double v = evaluatePair(cm, data, pair).value;
        if (v < s.obstacle) s.obstacle = v, s.obstacle_pair = p;
        continue;
      }
      const int k = pair.link, k2 = pair.other, mk = n - 1 - k2, mk2 = n - 1 - k;
      double v = self(k, k2);
      if (mk != k || mk2 != k2) v = std::min(v, self(mk, mk2));
      if (v < s.self) s.self = v, s.self_pair = p;
    }
    return s;
  }
  // Broad phase over every link pair of the whole chain; (k, k2) belongs to the layout's pair of
  // itself or of its mirror image (n - 1 - k2, n - 1 - k), whose value is the smaller of the two.
  computeBoxes(cm, data.points, data);
  const Smallest obstacle = smallestObstacleClearance(cm, data);
  const auto layoutPair = [&](int k, int k2) {
    return k + k2 <= n - 1 ? selfPairIndex(cm, k, k2) : selfPairIndex(cm, n - 1 - k2, n - 1 - k);
  };
  Smallest best;
  const int hint = data.hint_self_pair;
  int hk = -1, hk2 = -1;
  if (hint >= cm.num_obstacle_pairs && hint < cm.numPairs()) {
    const CollisionPair& hp = cm.pairs[static_cast<std::size_t>(hint)];
    hk = hp.link, hk2 = hp.other;
    best.offer(self(hk, hk2), hint);
    if (n - 1 - hk2 != hk) best.offer(self(n - 1 - hk2, n - 1 - hk), hint);
  }
  auto leaf = [&](int k, int k2, Smallest& b) {
    if ((k == hk && k2 == hk2) || (k == n - 1 - hk2 && k2 == n - 1 - hk)) return;
    b.offer(self(k, k2), layoutPair(k, k2));
  };
  SelfTraversal<decltype(leaf)>{cm, data, false, leaf, best}.within(0);
  data.hint_self_pair = best.pair;
  return {obstacle.value, best.value, obstacle.pair, best.pair};
}

double displacementBound(const CollisionModel& cm, const RefVecConst& dq) {
  checkSize("displacementBound: dq", dq.size(), cm.model.N);
  return cm.lever_arm.dot(dq.cwiseAbs());
}

std::string describePair(const CollisionModel& cm, int pair) {
  if (pair < 0 || pair >= cm.numPairs()) {
    throw std::out_of_range("describePair: pair " + std::to_string(pair) + " outside [0, " +
                            std::to_string(cm.numPairs()) + ")");
  }
  const CollisionPair& p = cm.pairs[static_cast<std::size_t>(pair)];
  if (p.kind == CollisionPair::Kind::LinkObstacle) {
    return "link " + std::to_string(p.link + 1) + " vs obstacle " + std::to_string(p.other + 1);
  }
  const int n = cm.numLinks();
  std::string s = "link " + std::to_string(p.link + 1) + " vs link " + std::to_string(p.other + 1);
  const int mk = n - 1 - p.other, mk2 = n - 1 - p.link;
  if (mk != p.link) s += " (and mirror link " + std::to_string(mk + 1) + " vs link " + std::to_string(mk2 + 1) + ")";
  return s;
}

}  // namespace symdock
