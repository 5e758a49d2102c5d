// The figures: trajectories.svg, the run in the main paper's style ((a) the
// roundup process, (b) its Bezier-smoothed paths, side by side), and
// snapshots.svg, the paper's snapshot series (Figures 12-13).
#include <algorithm>
#include <cmath>
#include <sstream>

#include "roundup/world/report.hpp"
#include "svg_draw.hpp"

namespace roundup::world {

using svg::f1;
using svg::Frame;

std::string trajectories_svg(const RunRecord& r) {
  const double W = r.params.arena.width;
  const double H = r.params.arena.height;
  const double plot = 480.0;
  const double scale = plot / std::max({W, H, 1.0});
  const double left = 60, top = 78, gap = 80, right = 24;
  const double pw = W * scale;
  const double ph = H * scale;
  const double width = left + pw + gap + pw + right;
  const double legend_y = top + ph + 58;

  // The legend is drawn first into its own buffer to know the height.
  std::ostringstream legend;
  const double height = legend_y + svg::draw_legend(legend, r, 20, legend_y, width - 40) + 6;

  const svg::Paths paths = svg::collect_paths(r);
  std::ostringstream o;
  svg::open_figure(o, width, height, svg::title_text(r), 28);
  Frame a{left, top, scale, H};
  Frame b{left + pw + gap, top, scale, H};
  svg::draw_panel(o, r, paths, a, false, "(a) roundup process");
  svg::draw_panel(o, r, paths, b, true, "(b) Bezier-smoothed");
  o << legend.str();
  o << "</svg>\n";
  return o.str();
}

namespace {

/// The run as it stood at tick `upto`: paths and captures up to it, dynamic
/// obstacles where they were, each UAV's claimed target of that tick.
RunRecord record_at(const RunRecord& r, int64_t upto) {
  RunRecord s = r;
  s.rows.clear();
  std::map<int, const TrajectoryRow*> at;
  for (const TrajectoryRow& row : r.rows) {
    if (row.tick > upto) continue;
    s.rows.push_back(row);
    at[row.id] = &row;
  }
  s.captures.clear();
  for (const CaptureMark& c : r.captures)
    if (c.tick <= upto) s.captures.push_back(c);
  for (Obstacle& ob : s.obstacles) {
    auto it = s.obstacle_tracks.find(ob.id);
    if (it == s.obstacle_tracks.end() || it->second.empty()) continue;
    auto& track = it->second;
    const auto n = static_cast<std::size_t>(std::clamp<int64_t>(upto + 1, 1, static_cast<int64_t>(track.size())));
    track.resize(n);
    ob.position = track.back();
  }
  for (Body& b : s.bodies) {
    const auto it = at.find(b.id);
    b.assigned_target = it == at.end() ? -1 : it->second->assigned_target;
    b.lost = b.lost && (it == at.end() || it->second->tick < upto);
  }
  return s;
}

}  // namespace

std::vector<double> snapshot_times(const RunRecord& r) {
  // The paper's 6, 12, 18, 24, 30 s; a run that ended sooner is shown at
  // fifths of its length instead, its end included.
  if (r.sim_time >= 30.0 - 1e-9) return {6, 12, 18, 24, 30};
  std::vector<double> t;
  for (int k = 1; k <= 5; ++k) t.push_back(std::round(r.sim_time * k / 5.0 * 10.0) / 10.0);
  return t;
}

std::string snapshots_svg(const RunRecord& r, const std::vector<double>& times) {
  const double W = r.params.arena.width;
  const double H = r.params.arena.height;
  const double plot = 260.0;
  const double scale = plot / std::max({W, H, 1.0});
  const double left = 50, top = 70, gap = 62, right = 16;
  const double pw = W * scale;
  const double ph = H * scale;
  const auto n = static_cast<double>(std::max<std::size_t>(1, times.size()));
  const double width = left + n * pw + (n - 1) * gap + right;
  const double legend_y = top + ph + 50;
  std::ostringstream legend;
  const double height = legend_y + svg::draw_legend(legend, r, 20, legend_y, width - 40) + 6;
  std::ostringstream o;
  svg::open_figure(o, width, height, svg::title_text(r), 26);
  const double dt = r.params.time.dt;
  for (std::size_t k = 0; k < times.size(); ++k) {
    const auto tick = static_cast<int64_t>(std::llround(times[k] / dt));
    const RunRecord s = record_at(r, std::min<int64_t>(tick, r.ticks));
    Frame fr{left + static_cast<double>(k) * (pw + gap), top, scale, H};
    std::string caption = "t = " + f1(times[k]) + " s";
    if (tick > r.ticks) caption += " (ended at " + f1(r.sim_time) + " s)";
    svg::draw_panel(o, s, svg::collect_paths(s), fr, false, caption);
  }
  o << legend.str();
  o << "</svg>\n";
  return o.str();
}

}  // namespace roundup::world
