#include "handoff/svg.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace symdock {

namespace {

/// "Nice" tick spacing for a span (1, 2 or 5 times a power of ten, about `target` ticks).
double niceStep(double span, int target) {
  const double raw = span / std::max(1, target);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double r = raw / mag;
  return (r < 1.5 ? 1.0 : r < 3.5 ? 2.0 : r < 7.5 ? 5.0 : 10.0) * mag;
}

std::string styleAttrs(const Style& s) {
  std::string a = fmt::format(R"(stroke="{}" stroke-width="{:.2f}" fill="{}")", s.stroke, s.width, s.fill);
  if (s.fill != "none" && s.fill_opacity < 1.0) a += fmt::format(R"( fill-opacity="{:.3f}")", s.fill_opacity);
  if (!s.dash.empty()) a += fmt::format(R"( stroke-dasharray="{}")", s.dash);
  if (s.opacity < 1.0) a += fmt::format(R"( opacity="{:.3f}")", s.opacity);
  return a;
}

std::string formatTick(double v, double step) {
  const int decimals = std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
  if (std::abs(v) < step * 1e-6) v = 0.0;
  return fmt::format("{:.{}f}", v, decimals);
}

}  // namespace

std::string xmlEscape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

SvgPlot::SvgPlot(double width_px, double height_px, bool equal_aspect)
    : width_(width_px), height_(height_px), equal_aspect_(equal_aspect) {}

void SvgPlot::setRange(double x_min, double x_max, double y_min, double y_max) {
  x0_ = x_min;
  x1_ = x_max;
  y0_ = y_min;
  y1_ = y_max;
  fixed_range_ = true;
}

void SvgPlot::extend(const Vec2& p) {
  if (fixed_range_ || !p.allFinite()) return;
  x0_ = std::min(x0_, p.x());
  x1_ = std::max(x1_, p.x());
  y0_ = std::min(y0_, p.y());
  y1_ = std::max(y1_, p.y());
}

void SvgPlot::addLegend(const std::string& label, Item::Kind kind, const Style& style, const std::string& shape) {
  if (!label.empty()) legend_.push_back({label, kind, style, shape});
}

void SvgPlot::polyline(const Points2& points, const Style& style, const std::string& legend) {
  for (Eigen::Index i = 0; i < points.cols(); ++i) extend(points.col(i));
  items_.push_back({Item::Kind::Polyline, points, 0.0, "", "", "", 0.0, style});
  addLegend(legend, Item::Kind::Polyline, style);
}

void SvgPlot::polygon(const Points2& points, const Style& style, const std::string& legend) {
  for (Eigen::Index i = 0; i < points.cols(); ++i) extend(points.col(i));
  items_.push_back({Item::Kind::Polygon, points, 0.0, "", "", "", 0.0, style});
  addLegend(legend, Item::Kind::Polygon, style);
}

void SvgPlot::circle(const Vec2& centre, double radius, const Style& style, const std::string& legend) {
  extend(centre + Vec2(radius, radius));
  extend(centre - Vec2(radius, radius));
  items_.push_back({Item::Kind::Circle, centre, radius, "", "", "", 0.0, style});
  addLegend(legend, Item::Kind::Polygon, style);
}

void SvgPlot::marker(const Vec2& p, const std::string& shape, double size_px, const Style& style,
                     const std::string& legend) {
  extend(p);
  items_.push_back({Item::Kind::Marker, p, 0.0, shape, "", "", size_px, style});
  addLegend(legend, Item::Kind::Marker, style, shape);
}

void SvgPlot::text(const Vec2& p, const std::string& s, double size_px, const std::string& anchor) {
  items_.push_back({Item::Kind::Text, p, 0.0, "", s, anchor, size_px, Style{}});
}

std::string SvgPlot::render() const {
  // Plot area inside margins for the title, tick labels and axis labels.
  const double ml = 72, mr = 24, mt = title_.empty() ? 20 : 44, mb = 56;
  double x0 = x0_, x1 = x1_, y0 = y0_, y1 = y1_;
  if (!(x1 > x0)) { x0 -= 1.0; x1 += 1.0; }
  if (!(y1 > y0)) { y0 -= 1.0; y1 += 1.0; }
  if (!fixed_range_) {
    const double px = 0.06 * (x1 - x0), py = 0.06 * (y1 - y0);
    x0 -= px; x1 += px; y0 -= py; y1 += py;
  }
  double pw = width_ - ml - mr, ph = height_ - mt - mb;
  if (equal_aspect_) {  // grow the smaller data span so one metre is the same on both axes
    const double sx = pw / (x1 - x0), sy = ph / (y1 - y0);
    if (sx > sy) {
      const double extra = (pw / sy - (x1 - x0)) / 2.0;
      x0 -= extra; x1 += extra;
    } else {
      const double extra = (ph / sx - (y1 - y0)) / 2.0;
      y0 -= extra; y1 += extra;
    }
  }
  auto X = [&](double x) { return ml + (x - x0) / (x1 - x0) * pw; };
  auto Y = [&](double y) { return mt + (y1 - y) / (y1 - y0) * ph; };
  const double scale = pw / (x1 - x0);

  std::string s = fmt::format(
      R"(<svg xmlns="http://www.w3.org/2000/svg" width="{0:.0f}" height="{1:.0f}" viewBox="0 0 {0:.0f} {1:.0f}" font-family="Helvetica, Arial, sans-serif">)"
      "\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n",
      width_, height_);
  s += fmt::format("<defs><clipPath id=\"plot\"><rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{:.1f}\"/></clipPath></defs>\n",
                   ml, mt, pw, ph);
  // Grid and ticks.
  const double xs = niceStep(x1 - x0, static_cast<int>(pw / 90)), ys = niceStep(y1 - y0, static_cast<int>(ph / 60));
  s += "<g stroke=\"#e4e4e4\" stroke-width=\"1\">\n";
  for (double t = std::ceil(x0 / xs) * xs; t <= x1 + 1e-12; t += xs)
    s += fmt::format("<line x1=\"{0:.1f}\" y1=\"{1:.1f}\" x2=\"{0:.1f}\" y2=\"{2:.1f}\"/>\n", X(t), mt, mt + ph);
  for (double t = std::ceil(y0 / ys) * ys; t <= y1 + 1e-12; t += ys)
    s += fmt::format("<line x1=\"{1:.1f}\" y1=\"{0:.1f}\" x2=\"{2:.1f}\" y2=\"{0:.1f}\"/>\n", Y(t), ml, ml + pw);
  s += "</g>\n<g font-size=\"12\" fill=\"#222\">\n";
  for (double t = std::ceil(x0 / xs) * xs; t <= x1 + 1e-12; t += xs)
    s += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"middle\">{}</text>\n", X(t), mt + ph + 18, formatTick(t, xs));
  for (double t = std::ceil(y0 / ys) * ys; t <= y1 + 1e-12; t += ys)
    s += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"end\">{}</text>\n", ml - 8, Y(t) + 4, formatTick(t, ys));
  s += "</g>\n";
  s += fmt::format("<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{:.1f}\" fill=\"none\" stroke=\"#333\" stroke-width=\"1\"/>\n",
                   ml, mt, pw, ph);
  if (!xlabel_.empty())
    s += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" font-size=\"14\" text-anchor=\"middle\">{}</text>\n", ml + pw / 2,
                     height_ - 14, xmlEscape(xlabel_));
  if (!ylabel_.empty())
    s += fmt::format("<text transform=\"translate({:.1f},{:.1f}) rotate(-90)\" font-size=\"14\" text-anchor=\"middle\">{}</text>\n",
                     18.0, mt + ph / 2, xmlEscape(ylabel_));
  if (!title_.empty())
    s += fmt::format("<text x=\"{:.1f}\" y=\"26\" font-size=\"16\" font-weight=\"bold\" text-anchor=\"middle\">{}</text>\n",
                     width_ / 2, xmlEscape(title_));

  auto path = [&](const Points2& P, bool close) {
    std::string d;
    for (Eigen::Index i = 0; i < P.cols(); ++i)
      d += fmt::format("{}{:.2f},{:.2f}", i == 0 ? "M" : " L", X(P(0, i)), Y(P(1, i)));
    if (close) d += " Z";
    return d;
  };
  auto markerSvg = [&](double cx, double cy, const std::string& shape, double r, const Style& st) {
    if (shape == "cross")
      return fmt::format("<path d=\"M{:.2f},{:.2f} L{:.2f},{:.2f} M{:.2f},{:.2f} L{:.2f},{:.2f}\" {}/>\n", cx - r, cy - r,
                         cx + r, cy + r, cx - r, cy + r, cx + r, cy - r, styleAttrs(st));
    if (shape == "square")
      return fmt::format("<rect x=\"{:.2f}\" y=\"{:.2f}\" width=\"{:.2f}\" height=\"{:.2f}\" {}/>\n", cx - r, cy - r, 2 * r,
                         2 * r, styleAttrs(st));
    if (shape == "diamond")
      return fmt::format("<path d=\"M{:.2f},{:.2f} L{:.2f},{:.2f} L{:.2f},{:.2f} L{:.2f},{:.2f} Z\" {}/>\n", cx, cy - r,
                         cx + r, cy, cx, cy + r, cx - r, cy, styleAttrs(st));
    return fmt::format("<circle cx=\"{:.2f}\" cy=\"{:.2f}\" r=\"{:.2f}\" {}/>\n", cx, cy, r, styleAttrs(st));
  };

  s += "<g clip-path=\"url(#plot)\" stroke-linejoin=\"round\" stroke-linecap=\"round\">\n";
  for (const Item& it : items_) {
    switch (it.kind) {
      case Item::Kind::Polyline:
        if (it.points.cols() > 0) s += fmt::format("<path d=\"{}\" {}/>\n", path(it.points, false), styleAttrs(it.style));
        break;
      case Item::Kind::Polygon:
        if (it.points.cols() > 0) s += fmt::format("<path d=\"{}\" {}/>\n", path(it.points, true), styleAttrs(it.style));
        break;
      case Item::Kind::Circle:
        s += fmt::format("<circle cx=\"{:.2f}\" cy=\"{:.2f}\" r=\"{:.2f}\" {}/>\n", X(it.points(0, 0)), Y(it.points(1, 0)),
                         it.radius * scale, styleAttrs(it.style));
        break;
      case Item::Kind::Marker:
        s += markerSvg(X(it.points(0, 0)), Y(it.points(1, 0)), it.shape, it.size / 2, it.style);
        break;
      case Item::Kind::Text:
        s += fmt::format("<text x=\"{:.2f}\" y=\"{:.2f}\" font-size=\"{:.0f}\" text-anchor=\"{}\" fill=\"#222\">{}</text>\n",
                         X(it.points(0, 0)), Y(it.points(1, 0)), it.size, it.anchor, xmlEscape(it.text));
        break;
    }
  }
  s += "</g>\n";
  if (!legend_.empty()) {  // legend box in the top-right corner of the plot area
    const double lh = 18, lw = 16 + 24 + 7.0 * 30;
    double bw = 0;
    for (const auto& e : legend_) bw = std::max(bw, 7.2 * static_cast<double>(e.label.size()));
    const double w = std::min(lw, 48 + bw), h = lh * static_cast<double>(legend_.size()) + 10;
    const double bx = ml + pw - w - 8, by = mt + 8;
    s += fmt::format("<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{:.1f}\" fill=\"white\" fill-opacity=\"0.9\" stroke=\"#999\"/>\n",
                     bx, by, w, h);
    for (std::size_t i = 0; i < legend_.size(); ++i) {
      const auto& e = legend_[i];
      const double cy = by + 14 + lh * static_cast<double>(i);
      switch (e.kind) {
        case Item::Kind::Polygon:
          s += fmt::format("<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"24\" height=\"10\" {}/>\n", bx + 8, cy - 5, styleAttrs(e.style));
          break;
        case Item::Kind::Marker:
          s += markerSvg(bx + 20, cy, e.shape, 5, e.style);
          break;
        default:
          s += fmt::format("<line x1=\"{:.1f}\" y1=\"{:.1f}\" x2=\"{:.1f}\" y2=\"{:.1f}\" {}/>\n", bx + 8, cy, bx + 32, cy,
                           styleAttrs(e.style));
      }
      s += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" font-size=\"12\" fill=\"#222\">{}</text>\n", bx + 40, cy + 4,
                       xmlEscape(e.label));
    }
  }
  s += "</svg>\n";
  return s;
}

Points2 toPoints(const std::vector<Vec2>& points) {
  Points2 P(2, static_cast<Eigen::Index>(points.size()));
  for (std::size_t i = 0; i < points.size(); ++i) P.col(static_cast<Eigen::Index>(i)) = points[i];
  return P;
}

void BoundingBox::add(const Vec2& p) {
  lo_ = lo_.cwiseMin(p);
  hi_ = hi_.cwiseMax(p);
}

void BoundingBox::add(const Points2& points) {
  if (points.cols() == 0) return;
  lo_ = lo_.cwiseMin(points.rowwise().minCoeff());
  hi_ = hi_.cwiseMax(points.rowwise().maxCoeff());
}

void BoundingBox::addCircle(const Vec2& centre, double radius) {
  add(Vec2(centre - Vec2::Constant(radius)));
  add(Vec2(centre + Vec2::Constant(radius)));
}

void BoundingBox::applyWithLegendRoom(SvgPlot& plot) const {
  const double span = std::max(hi_.x() - lo_.x(), hi_.y() - lo_.y());
  plot.setRange(lo_.x() - 0.05 * span, hi_.x() + 0.05 * span, lo_.y() - 0.05 * span, hi_.y() + 0.3 * span);
}

}  // namespace symdock
