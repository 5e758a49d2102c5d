// The figures' drawing, in the main paper's style (section 4): green
// circles = mission UAV starts, magenta = target starts, pursuers' paths
// coloured by their target, static obstacles black, dynamic obstacles red
// with their tracks.
#include "svg_draw.hpp"

#include <algorithm>
#include <cmath>

#include "report_util.hpp"
#include "roundup/common/bezier.hpp"

namespace roundup::world::svg {

using detail::role_name;

std::string xml_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

namespace {

// One colour per target, as the paper's green / blue / cyan teams.
const char* const kTeamColours[] = {"#2ca02c", "#1f77b4", "#17becf", "#ff7f0e",
                                    "#9467bd", "#8c564b", "#bcbd22", "#e377c2"};
constexpr const char* kNoTeam = "#9a9a9a";
constexpr const char* kTargetColour = "#d62728";
constexpr const char* kDynamicColour = "#ff0000";
constexpr const char* kMissionStart = "#00a000";
constexpr const char* kTargetStart = "#ff00ff";

const char* team_colour(const RunRecord& r, int target) {
  const int j = target - target_id(0);
  if (j < 0 || j >= r.params.target.count) return kNoTeam;
  return kTeamColours[static_cast<std::size_t>(j) % (sizeof kTeamColours / sizeof *kTeamColours)];
}

/// The target a mission UAV rounded up at the end: its final claim, else the
/// last capture it took part in, else none (-1).
int final_team(const RunRecord& r, const Body& b) {
  if (is_target_id(b.assigned_target)) return b.assigned_target;
  int team = -1;
  for (const CaptureMark& c : r.captures)
    if (std::find(c.pursuers.begin(), c.pursuers.end(), b.id) != c.pursuers.end()) team = c.target_id;
  return team;
}

/// Keeps a point when it is at least `spacing` metres from the last kept one
/// (and always the last), so that the figure stays small.
std::vector<Vec2> decimate(const std::vector<Vec2>& path, double spacing) {
  if (path.size() < 3) return path;
  std::vector<Vec2> out{path.front()};
  for (std::size_t i = 1; i + 1 < path.size(); ++i)
    if ((path[i] - out.back()).norm() >= spacing) out.push_back(path[i]);
  out.push_back(path.back());
  return out;
}

double polyline_length(const std::vector<Vec2>& path) {
  double l = 0;
  for (std::size_t i = 1; i < path.size(); ++i) l += (path[i] - path[i - 1]).norm();
  return l;
}

std::string path_d(const Frame& fr, const std::vector<Vec2>& pts) {
  std::string d;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    d += (i == 0 ? "M" : (i == 1 ? " L" : " "));
    d += fr.pt(pts[i]);
  }
  return d;
}

/// A triangle at `p` pointing along `heading` (rad, world frame).
std::string triangle(const Frame& fr, const Vec2& p, double heading, double size, const std::string& fill,
                     const std::string& cls) {
  const double cx = fr.x(p.x());
  const double cy = fr.y(p.y());
  const double dx = std::cos(heading);
  const double dy = -std::sin(heading);  // screen y points down
  const double nx = -dy;
  const double ny = dx;
  auto xy = [](double a, double b) { return f1(a) + "," + f1(b); };
  return "<polygon class=\"" + cls + "\" points=\"" + xy(cx + size * dx, cy + size * dy) + " " +
         xy(cx - 0.6 * size * dx + 0.6 * size * nx, cy - 0.6 * size * dy + 0.6 * size * ny) + " " +
         xy(cx - 0.6 * size * dx - 0.6 * size * nx, cy - 0.6 * size * dy - 0.6 * size * ny) + "\" fill=\"" + fill +
         "\" stroke=\"#000\" stroke-width=\"0.6\"/>\n";
}

std::string star(double cx, double cy, double r_out, const std::string& cls) {
  std::string pts;
  for (int k = 0; k < 10; ++k) {
    const double r = (k % 2 == 0) ? r_out : 0.45 * r_out;
    const double a = -kPi / 2 + k * kPi / 5;
    pts += (k ? " " : "") + f1(cx + r * std::cos(a)) + "," + f1(cy + r * std::sin(a));
  }
  return "<polygon class=\"" + cls + "\" points=\"" + pts +
         "\" fill=\"#ffd700\" stroke=\"#000\" stroke-width=\"0.8\"/>\n";
}

/// The arena, its 20 m grid and ticks, the axis labels and the caption.
void draw_axes(std::ostringstream& o, const RunRecord& r, const Frame& fr, const std::string& caption) {
  const double W = r.params.arena.width;
  const double H = r.params.arena.height;
  o << "<text x=\"" << f1(fr.x(W / 2)) << "\" y=\"" << f1(fr.oy - 10) << "\" text-anchor=\"middle\" font-size=\"14\">"
    << xml_escape(caption) << "</text>\n";
  o << "<rect x=\"" << f1(fr.x(0)) << "\" y=\"" << f1(fr.y(H)) << "\" width=\"" << f1(W * fr.scale) << "\" height=\""
    << f1(H * fr.scale) << "\" fill=\"#fff\" stroke=\"#000\" stroke-width=\"1\"/>\n";
  // Grid and ticks every 20 m.
  for (double t = 0; t <= W + 1e-9; t += 20.0) {
    o << "<line x1=\"" << f1(fr.x(t)) << "\" y1=\"" << f1(fr.y(0)) << "\" x2=\"" << f1(fr.x(t)) << "\" y2=\""
      << f1(fr.y(H)) << "\" stroke=\"#eee\" stroke-width=\"0.6\"/>\n";
    o << "<line x1=\"" << f1(fr.x(t)) << "\" y1=\"" << f1(fr.y(0)) << "\" x2=\"" << f1(fr.x(t)) << "\" y2=\""
      << f1(fr.y(0) + 5) << "\" stroke=\"#000\"/>\n";
    o << "<text x=\"" << f1(fr.x(t)) << "\" y=\"" << f1(fr.y(0) + 17) << "\" text-anchor=\"middle\" font-size=\"10\">"
      << static_cast<int>(t) << "</text>\n";
  }
  for (double t = 0; t <= H + 1e-9; t += 20.0) {
    o << "<line x1=\"" << f1(fr.x(0)) << "\" y1=\"" << f1(fr.y(t)) << "\" x2=\"" << f1(fr.x(W)) << "\" y2=\""
      << f1(fr.y(t)) << "\" stroke=\"#eee\" stroke-width=\"0.6\"/>\n";
    o << "<line x1=\"" << f1(fr.x(0) - 5) << "\" y1=\"" << f1(fr.y(t)) << "\" x2=\"" << f1(fr.x(0)) << "\" y2=\""
      << f1(fr.y(t)) << "\" stroke=\"#000\"/>\n";
    o << "<text x=\"" << f1(fr.x(0) - 8) << "\" y=\"" << f1(fr.y(t) + 3.5) << "\" text-anchor=\"end\" font-size=\"10\">"
      << static_cast<int>(t) << "</text>\n";
  }
  o << "<text x=\"" << f1(fr.x(W / 2)) << "\" y=\"" << f1(fr.y(0) + 33)
    << "\" text-anchor=\"middle\" font-size=\"11\">x (m)</text>\n";
  o << "<text x=\"" << f1(fr.x(0) - 36) << "\" y=\"" << f1(fr.y(H / 2))
    << "\" text-anchor=\"middle\" font-size=\"11\" transform=\"rotate(-90 " << f1(fr.x(0) - 36) << " "
    << f1(fr.y(H / 2)) << ")\">y (m)</text>\n";
}

/// Obstacles: dynamic tracks first (faint), then the discs.
void draw_obstacles(std::ostringstream& o, const RunRecord& r, const Frame& fr) {
  for (const Obstacle& ob : r.obstacles) {
    if (!ob.dynamic) continue;
    const auto it = r.obstacle_tracks.find(ob.id);
    if (it == r.obstacle_tracks.end() || it->second.size() < 2) continue;
    o << "<path class=\"track dynamic\" d=\"" << path_d(fr, decimate(it->second, 1.0)) << "\" fill=\"none\" stroke=\""
      << kDynamicColour << "\" stroke-opacity=\"0.35\" stroke-width=\"1\" stroke-dasharray=\"3,2\"/>\n";
  }
  for (const Obstacle& ob : r.obstacles) {
    o << "<circle class=\"obstacle " << (ob.dynamic ? "dynamic" : "static") << "\" cx=\"" << f1(fr.x(ob.position.x()))
      << "\" cy=\"" << f1(fr.y(ob.position.y())) << "\" r=\"" << f1(ob.radius * fr.scale) << "\" ";
    if (ob.dynamic)
      o << "fill=\"" << kDynamicColour << "\" fill-opacity=\"0.45\" stroke=\"" << kDynamicColour << "\"/>\n";
    else
      o << "fill=\"#000\"/>\n";
  }
}

/// Paths: targets in red, mission UAVs in the colour of their final target.
void draw_paths(std::ostringstream& o, const RunRecord& r, const Frame& fr, const Paths& paths, bool smoothed) {
  for (const Body& b : r.bodies) {
    const auto it = paths.by_id.find(b.id);
    if (it == paths.by_id.end()) continue;
    std::vector<Vec2> pts = smoothed ? bezier_smooth(it->second, 8, 8) : it->second;
    pts = decimate(pts, std::max(0.75, polyline_length(pts) / 1200.0));
    const bool mission = b.role == Role::Mission;
    const std::string colour = mission ? team_colour(r, final_team(r, b)) : kTargetColour;
    o << "<path class=\"path " << role_name(b.role) << "\" data-id=\"" << b.id << "\" d=\"" << path_d(fr, pts)
      << "\" fill=\"none\" stroke=\"" << colour << "\" stroke-width=\"" << (mission ? "1.2" : "1.6")
      << "\" stroke-linejoin=\"round\"/>\n";
  }
}

void draw_starts(std::ostringstream& o, const RunRecord& r, const Frame& fr) {
  for (const Body& b : r.bodies)
    o << "<circle class=\"start " << role_name(b.role) << "\" cx=\"" << f1(fr.x(b.start.x())) << "\" cy=\""
      << f1(fr.y(b.start.y())) << "\" r=\"4\" fill=\"none\" stroke=\""
      << (b.role == Role::Mission ? kMissionStart : kTargetStart) << "\" stroke-width=\"1.5\"/>\n";
}

/// Final positions (last recorded pose), lost UAVs crossed out.
void draw_finals(std::ostringstream& o, const RunRecord& r, const Frame& fr) {
  std::map<int, const TrajectoryRow*> last;
  for (const TrajectoryRow& row : r.rows) last[row.id] = &row;
  for (const Body& b : r.bodies) {
    const auto it = last.find(b.id);
    if (it == last.end()) continue;
    const TrajectoryRow& row = *it->second;
    const bool mission = b.role == Role::Mission;
    const std::string colour = mission ? team_colour(r, final_team(r, b)) : kTargetColour;
    o << triangle(fr, row.position, row.heading, mission ? 7.0 : 8.0, colour,
                  std::string("final ") + role_name(b.role));
    o << "<text x=\"" << f1(fr.x(row.position.x()) + 6) << "\" y=\"" << f1(fr.y(row.position.y()) - 6)
      << "\" font-size=\"9\" fill=\"#333\">" << (mission ? std::to_string(b.id) : "T" + std::to_string(b.id))
      << "</text>\n";
    if (b.lost) {
      const double cx = fr.x(row.position.x());
      const double cy = fr.y(row.position.y());
      o << "<path class=\"lost\" d=\"M" << f1(cx - 6) << "," << f1(cy - 6) << " L" << f1(cx + 6) << "," << f1(cy + 6)
        << " M" << f1(cx - 6) << "," << f1(cy + 6) << " L" << f1(cx + 6) << "," << f1(cy - 6)
        << "\" stroke=\"#000\" stroke-width=\"1.5\"/>\n";
    }
  }
}

/// Captures: a star with the time at each target's last capture (the one
/// that counted); earlier captures that were lost again (hold mode) as rings.
void draw_captures(std::ostringstream& o, const RunRecord& r, const Frame& fr) {
  std::map<int, std::size_t> last_capture;
  for (std::size_t k = 0; k < r.captures.size(); ++k) last_capture[r.captures[k].target_id] = k;
  for (std::size_t k = 0; k < r.captures.size(); ++k) {
    const CaptureMark& c = r.captures[k];
    const double cx = fr.x(c.position.x());
    const double cy = fr.y(c.position.y());
    if (last_capture[c.target_id] != k) {
      o << "<circle class=\"capture-lost\" cx=\"" << f1(cx) << "\" cy=\"" << f1(cy)
        << "\" r=\"5\" fill=\"none\" stroke=\"#b8860b\" stroke-width=\"1.2\"/>\n";
      continue;
    }
    o << star(cx, cy, 8.0, "capture");
    o << "<text x=\"" << f1(cx + 9) << "\" y=\"" << f1(cy + 12)
      << "\" font-size=\"10\" font-weight=\"bold\" fill=\"#000\">T" << c.target_id << " " << f1(c.time)
      << " s</text>\n";
  }
}

constexpr double kLegendRow = 20.0;

/// Room for one legend entry (symbol + label at 11 px).
double legend_item_width(const std::string& label) { return 44.0 + 6.4 * static_cast<double>(label.size()); }

}  // namespace

Paths collect_paths(const RunRecord& r) {
  Paths p;
  for (const TrajectoryRow& row : r.rows) p.by_id[row.id].push_back(row.position);
  return p;
}

void draw_panel(std::ostringstream& o, const RunRecord& r, const Paths& paths, const Frame& fr, bool smoothed,
                const std::string& caption) {
  o << "<g class=\"panel\">\n";
  draw_axes(o, r, fr, caption);
  draw_obstacles(o, r, fr);
  draw_paths(o, r, fr, paths, smoothed);
  draw_starts(o, r, fr);
  draw_finals(o, r, fr);
  draw_captures(o, r, fr);
  o << "</g>\n";
}

double draw_legend(std::ostringstream& o, const RunRecord& r, double x0, double y0, double width) {
  struct Item {
    std::string symbol;  // SVG of the symbol, drawn at (0, 0)
    std::string label;
  };
  std::vector<Item> items;
  auto line = [](const std::string& colour, const std::string& extra) {
    return "<line x1=\"-12\" y1=\"0\" x2=\"12\" y2=\"0\" stroke=\"" + colour + "\" stroke-width=\"2\" " + extra + "/>";
  };
  items.push_back({"<circle r=\"4\" fill=\"none\" stroke=\"" + std::string(kMissionStart) + "\" stroke-width=\"1.5\"/>",
                   "mission UAV start"});
  items.push_back({"<circle r=\"4\" fill=\"none\" stroke=\"" + std::string(kTargetStart) + "\" stroke-width=\"1.5\"/>",
                   "target start"});
  for (int j = 0; j < r.params.target.count; ++j)
    items.push_back({line(team_colour(r, target_id(j)), ""), "rounding up T" + std::to_string(target_id(j))});
  items.push_back({line(kNoTeam, ""), "no target"});
  items.push_back({line(kTargetColour, ""), "target path"});
  items.push_back({"<circle r=\"6\" fill=\"#000\"/>", "static obstacle"});
  items.push_back({"<circle r=\"6\" fill=\"" + std::string(kDynamicColour) + "\" fill-opacity=\"0.45\" stroke=\"" +
                       kDynamicColour + "\"/>",
                   "dynamic obstacle, track"});
  items.push_back(
      {"<polygon points=\"8,0 -4.8,4.8 -4.8,-4.8\" fill=\"#bbb\" stroke=\"#000\" "
       "stroke-width=\"0.6\"/>",
       "final position, heading"});
  items.push_back({star(0, 0, 7.0, "legend-capture"), "capture (target, time)"});
  items.push_back({"<circle r=\"5\" fill=\"none\" stroke=\"#b8860b\" stroke-width=\"1.2\"/>", "capture lost again"});
  items.push_back({"<path d=\"M-5,-5 L5,5 M-5,5 L5,-5\" stroke=\"#000\" stroke-width=\"1.5\"/>", "lost UAV"});
  o << "<g class=\"legend\" font-size=\"11\">\n";
  double x = x0;
  double y = y0;
  for (const Item& it : items) {
    const double w = legend_item_width(it.label);
    if (x > x0 && x + w > x0 + width) {
      x = x0;
      y += kLegendRow;
    }
    o << "<g transform=\"translate(" << f1(x + 14) << " " << f1(y) << ")\">" << it.symbol << "<text x=\"20\" y=\"4\">"
      << xml_escape(it.label) << "</text></g>\n";
    x += w;
  }
  o << "</g>\n";
  return y + kLegendRow - y0;
}

std::string title_text(const RunRecord& r) {
  std::string t = r.params.name + " — " + to_string(r.params.method) + ", seed " + std::to_string(r.params.seed) +
                  ", " + to_string(r.params.target.escape) + " escape, on capture " +
                  to_string(r.params.mission.on_capture) + " — ";
  if (r.state == MissionState::Succeeded)
    t += "succeeded, roundup at t = " + f1(r.time_to_roundup.value_or(r.sim_time)) + " s";
  else if (r.state == MissionState::Failed)
    t += "failed (" + r.reason + ") at t = " + f1(r.sim_time) + " s";
  else
    t += "running, t = " + f1(r.sim_time) + " s";
  return t;
}

void open_figure(std::ostringstream& o, double width, double height, const std::string& title, int title_y) {
  o << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"" << f1(width) << "\" height=\"" << f1(height)
    << "\" viewBox=\"0 0 " << f1(width) << " " << f1(height) << "\" font-family=\"Helvetica, Arial, sans-serif\">\n";
  o << "<rect width=\"100%\" height=\"100%\" fill=\"#fff\"/>\n";
  o << "<text x=\"" << f1(width / 2) << "\" y=\"" << title_y << "\" text-anchor=\"middle\" font-size=\"16\">"
    << xml_escape(title) << "</text>\n";
}

}  // namespace roundup::world::svg
