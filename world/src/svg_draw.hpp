// The drawing of the figures (figures.cpp): one panel of the arena with the
// run on it, the legend, the title. Not installed.
#pragma once

#include <cstdio>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "roundup/world/report.hpp"

namespace roundup::world::svg {

inline std::string f1(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

std::string xml_escape(const std::string& s);

/// Figure geometry: metres to pixels of one panel (y up).
struct Frame {
  double ox = 0;
  double oy = 0;
  double scale = 1;
  double height_m = 200;
  double x(double xm) const { return ox + xm * scale; }
  double y(double ym) const { return oy + (height_m - ym) * scale; }
  std::string pt(const Vec2& p) const { return f1(x(p.x())) + "," + f1(y(p.y())); }
};

struct Paths {
  std::map<int, std::vector<Vec2>> by_id;  ///< per body, one point per recorded tick
};

Paths collect_paths(const RunRecord& r);

/// One panel: axes and grid, obstacles with their tracks, paths (raw or
/// Bezier-smoothed), starts, final poses, captures; `caption` above it.
void draw_panel(std::ostringstream& o, const RunRecord& r, const Paths& paths, const Frame& fr, bool smoothed,
                const std::string& caption);

/// Draws the legend in rows within `width`; returns its height.
double draw_legend(std::ostringstream& o, const RunRecord& r, double x0, double y0, double width);

/// The figure's title: scenario, method, seed, escape mode and outcome.
std::string title_text(const RunRecord& r);

/// The SVG prologue of a figure: the root element, a white page, the title.
void open_figure(std::ostringstream& o, double width, double height, const std::string& title, int title_y);

}  // namespace roundup::world::svg
