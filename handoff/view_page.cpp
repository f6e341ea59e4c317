#include "handoff/view_page.hpp"

#include "handoff/output_set.hpp"

#include <fmt/format.h>

namespace symdock {

namespace {

Json pt(const Vec2& p) { return Json::array({roundSig(p.x(), 7), roundSig(p.y(), 7)}); }

Json path(const std::vector<Vec2>& points) {
  Json out = Json::array();
  for (const Vec2& p : points) out.push_back(pt(p));
  return out;
}

Json obstaclesJson(const std::vector<Obstacle>& obstacles) {
  Json out = Json::array();
  for (const Obstacle& o : obstacles) {
    if (o.kind == Obstacle::Kind::Circle) {
      out.push_back({{"circle", {o.circle.center.x(), o.circle.center.y(), o.circle.radius}}});
    } else {
      out.push_back({{"polygon", path(o.polygon.vertices)}});
    }
  }
  return out;
}

/// "</" as "<\/": embedded JSON cannot close the <script> element.
std::string scriptSafe(std::string s) {
  for (std::size_t pos = 0; (pos = s.find("</", pos)) != std::string::npos; pos += 3) s.replace(pos, 2, "<\\/");
  return s;
}

}  // namespace

std::string viewPage(const Json& data) {
  std::string page(viewPageTemplate());
  page.replace(page.find("@DATA@"), 6, scriptSafe(data.dump()));
  return page;
}

Json planViewJson(const PlanView& v) {
  const DockingProblem& problem = v.directory.problem;
  Json frames = Json::array(), planned = Json::array();
  for (const PlanSample& s : v.samples) planned.push_back(pt(s.end_a));
  for (const ViewFrame& f : v.frames) {
    const PlanSample& s = v.samples[f.sample];
    Json q = Json::array(), rate = Json::array();
    for (Eigen::Index j = 0; j < s.q.size(); ++j) q.push_back(roundSig(s.q(j) * kRadToDeg, 6));
    for (Eigen::Index j = 0; j < s.qdot.size(); ++j) rate.push_back(roundSig(s.qdot(j) * kRadToDeg, 6));
    frames.push_back({{"t", roundSig(s.t, 8)},
                      {"points", path(f.points)},
                      {"q_deg", q},
                      {"qdot_deg", rate},
                      {"speed", roundSig(s.v_a.norm(), 6)}});
  }
  Json validated = Json::array();  // plan_data.json's trace, at full precision
  for (const Vec2& p : v.directory.data.trace_end_a) validated.push_back(Json::array({p.x(), p.y()}));
  Json j;
  j["kind"] = toString(ViewKind::Plan);
  j["title"] = fmt::format("{}: {} objective plan", problem.name, v.directory.data.objective);
  j["source"] = v.source;
  j["plan"] = v.plan;  // the summary panel's numbers, read by the page as plan.json has them
  j["frames"] = frames;
  j["planned"] = planned;
  j["validated"] = validated;
  j["resolved_rate"] = path(v.resolved_rate.end_a);
  j["obstacles"] = obstaclesJson(problem.obstacles);
  j["boundary"] = path(v.boundary);
  j["target"] = pt(problem.target.position);
  j["target_velocity"] = pt(problem.target.velocity);
  j["joints"] = v.samples.empty() ? 0 : v.samples.front().q.size();
  j["max_rate_deg"] = roundSig(problem.joints.max_rate * kRadToDeg, 8);
  return j;
}

std::string planViewPage(const PlanView& view) { return viewPage(planViewJson(view)); }

std::filesystem::path viewOutputPath(const std::filesystem::path& dir, const std::filesystem::path& out) {
  return out.empty() ? dir / "view.html" : out;
}

Json writeViewPage(const std::filesystem::path& out, ViewKind kind, const std::function<std::string()>& render) {
  OutputSet set = OutputSet::file(out);
  std::string page = render();
  const std::size_t bytes = page.size();
  set.add(out.filename().string(), std::move(page));
  set.commit();
  Json j;
  j["status"] = "written";
  j["kind"] = toString(kind);
  j["out"] = out.string();
  j["bytes"] = bytes;
  return j;
}

Json writePlanView(const std::filesystem::path& dir, const std::filesystem::path& out) {
  expectPlanDirectory(dir);  // before writeViewPage checks `out`
  return writeViewPage(viewOutputPath(dir, out), ViewKind::Plan, [&] { return planViewPage(viewData(dir)); });
}

}  // namespace symdock
