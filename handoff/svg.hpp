// symdock — a small SVG plot writer for publication-style figures (axes with units, ticks, legend).
// Data coordinates in, pixels out; optional equal aspect ratio for geometric plots.
#pragma once

#include "kinematics/types.hpp"

#include <string>
#include <vector>

namespace symdock {

struct Style {
  std::string stroke = "#000000";
  double width = 1.5;          ///< stroke width [px]
  std::string fill = "none";
  double fill_opacity = 1.0;
  std::string dash;            ///< SVG stroke-dasharray, e.g. "6,4"
  double opacity = 1.0;
};

class SvgPlot {
 public:
  SvgPlot(double width_px, double height_px, bool equal_aspect);

  void setTitle(std::string title) { title_ = std::move(title); }
  void setXLabel(std::string label) { xlabel_ = std::move(label); }
  void setYLabel(std::string label) { ylabel_ = std::move(label); }
  /// Fixes the data range (otherwise the union of everything drawn, with a margin).
  void setRange(double x_min, double x_max, double y_min, double y_max);

  /// Open polyline through the columns of `points`.
  void polyline(const Points2& points, const Style& style, const std::string& legend = "");
  /// Closed polygon.
  void polygon(const Points2& points, const Style& style, const std::string& legend = "");
  /// Circle with a radius in data units.
  void circle(const Vec2& centre, double radius, const Style& style, const std::string& legend = "");
  /// Marker of a fixed pixel size: "dot", "cross", "square", "diamond".
  void marker(const Vec2& p, const std::string& shape, double size_px, const Style& style,
              const std::string& legend = "");
  /// Text anchored at a data point ("start" | "middle" | "end").
  void text(const Vec2& p, const std::string& s, double size_px = 12, const std::string& anchor = "start");

  std::string render() const;

 private:
  struct Item {
    enum class Kind { Polyline, Polygon, Circle, Marker, Text } kind;
    Points2 points;
    double radius = 0.0;
    std::string shape, text, anchor;
    double size = 0.0;
    Style style;
  };
  struct LegendEntry {
    std::string label;
    Item::Kind kind;
    Style style;
    std::string shape;
  };
  void extend(const Vec2& p);
  void addLegend(const std::string& label, Item::Kind kind, const Style& style, const std::string& shape = "");

  double width_, height_;
  bool equal_aspect_;
  bool fixed_range_ = false;
  double x0_ = 1e300, x1_ = -1e300, y0_ = 1e300, y1_ = -1e300;
  std::string title_, xlabel_, ylabel_;
  std::vector<Item> items_;
  std::vector<LegendEntry> legend_;
};

/// Escapes &, <, > and quotes for SVG text.
std::string xmlEscape(const std::string& s);

/// The points as the columns of a 2 x n matrix (a path for SvgPlot::polyline / polygon).
Points2 toPoints(const std::vector<Vec2>& points);

/// The axis-aligned box around the data of a plot, grown by add().
class BoundingBox {
 public:
  void add(const Vec2& p);
  void add(const Points2& points);
  /// The box around a circle.
  void addCircle(const Vec2& centre, double radius);

  /// Sets the plot's range to this box with margins of 5 % of its larger side s on three sides and
  /// 30 % of s above it, head room for the legend.
  void applyWithLegendRoom(SvgPlot& plot) const;

 private:
  Vec2 lo_ = Vec2::Constant(1e300), hi_ = Vec2::Constant(-1e300);
};

}  // namespace symdock
