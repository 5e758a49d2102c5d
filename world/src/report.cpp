// The run's outputs: summary.json (DESIGN.md "Metrics of a run"),
// trajectories.csv, obstacles.csv, events.ndjson and the figure in the main
// paper's style (section 4: green circles = mission UAV starts, magenta =
// target starts, pursuers' paths coloured by their target, static obstacles
// black, dynamic obstacles red with their tracks; panel (b) Bezier-smoothed).
#include "roundup/world/report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "roundup/common/bezier.hpp"

namespace roundup::world {

using nlohmann::json;

namespace {

/// Rounded so that JSON shows 12.3, not 12.300000000000001.
double r6(double v) { return std::round(v * 1e6) / 1e6; }

json finite_or_null(double v) { return std::isfinite(v) ? json(r6(v)) : json(nullptr); }

const char* role_name(Role r) { return r == Role::Mission ? "mission" : "target"; }

const char* state_name(MissionState s) {
  switch (s) {
    case MissionState::Waiting:
      return "waiting";
    case MissionState::Running:
      return "running";
    case MissionState::Succeeded:
      return "succeeded";
    case MissionState::Failed:
      return "failed";
  }
  return "unknown";
}

std::string f1(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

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
    if (std::find(c.pursuers.begin(), c.pursuers.end(), b.id) != c.pursuers.end())
      team = c.target_id;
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

std::string path_d(const Frame& fr, const std::vector<Vec2>& pts) {
  std::string d;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    d += (i == 0 ? "M" : (i == 1 ? " L" : " "));
    d += fr.pt(pts[i]);
  }
  return d;
}

/// A triangle at `p` pointing along `heading` (rad, world frame).
std::string triangle(const Frame& fr, const Vec2& p, double heading, double size,
                     const std::string& fill, const std::string& cls) {
  const double cx = fr.x(p.x());
  const double cy = fr.y(p.y());
  const double dx = std::cos(heading);
  const double dy = -std::sin(heading);  // screen y points down
  const double nx = -dy;
  const double ny = dx;
  auto xy = [](double a, double b) { return f1(a) + "," + f1(b); };
  return "<polygon class=\"" + cls + "\" points=\"" + xy(cx + size * dx, cy + size * dy) + " " +
         xy(cx - 0.6 * size * dx + 0.6 * size * nx, cy - 0.6 * size * dy + 0.6 * size * ny) + " " +
         xy(cx - 0.6 * size * dx - 0.6 * size * nx, cy - 0.6 * size * dy - 0.6 * size * ny) +
         "\" fill=\"" + fill + "\" stroke=\"#000\" stroke-width=\"0.6\"/>\n";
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

struct Paths {
  std::map<int, std::vector<Vec2>> by_id;  ///< per body, one point per recorded tick
};

Paths collect_paths(const RunRecord& r) {
  Paths p;
  for (const TrajectoryRow& row : r.rows) p.by_id[row.id].push_back(row.position);
  return p;
}

void draw_panel(std::ostringstream& o, const RunRecord& r, const Paths& paths, const Frame& fr,
                bool smoothed, const std::string& caption) {
  const double W = r.params.arena.width;
  const double H = r.params.arena.height;
  o << "<g class=\"panel\">\n";
  o << "<text x=\"" << f1(fr.x(W / 2)) << "\" y=\"" << f1(fr.oy - 10)
    << "\" text-anchor=\"middle\" font-size=\"14\">" << xml_escape(caption) << "</text>\n";
  o << "<rect x=\"" << f1(fr.x(0)) << "\" y=\"" << f1(fr.y(H)) << "\" width=\"" << f1(W * fr.scale)
    << "\" height=\"" << f1(H * fr.scale)
    << "\" fill=\"#fff\" stroke=\"#000\" stroke-width=\"1\"/>\n";
  // Grid and ticks every 20 m.
  for (double t = 0; t <= W + 1e-9; t += 20.0) {
    o << "<line x1=\"" << f1(fr.x(t)) << "\" y1=\"" << f1(fr.y(0)) << "\" x2=\"" << f1(fr.x(t))
      << "\" y2=\"" << f1(fr.y(H)) << "\" stroke=\"#eee\" stroke-width=\"0.6\"/>\n";
    o << "<line x1=\"" << f1(fr.x(t)) << "\" y1=\"" << f1(fr.y(0)) << "\" x2=\"" << f1(fr.x(t))
      << "\" y2=\"" << f1(fr.y(0) + 5) << "\" stroke=\"#000\"/>\n";
    o << "<text x=\"" << f1(fr.x(t)) << "\" y=\"" << f1(fr.y(0) + 17)
      << "\" text-anchor=\"middle\" font-size=\"10\">" << static_cast<int>(t) << "</text>\n";
  }
  for (double t = 0; t <= H + 1e-9; t += 20.0) {
    o << "<line x1=\"" << f1(fr.x(0)) << "\" y1=\"" << f1(fr.y(t)) << "\" x2=\"" << f1(fr.x(W))
      << "\" y2=\"" << f1(fr.y(t)) << "\" stroke=\"#eee\" stroke-width=\"0.6\"/>\n";
    o << "<line x1=\"" << f1(fr.x(0) - 5) << "\" y1=\"" << f1(fr.y(t)) << "\" x2=\"" << f1(fr.x(0))
      << "\" y2=\"" << f1(fr.y(t)) << "\" stroke=\"#000\"/>\n";
    o << "<text x=\"" << f1(fr.x(0) - 8) << "\" y=\"" << f1(fr.y(t) + 3.5)
      << "\" text-anchor=\"end\" font-size=\"10\">" << static_cast<int>(t) << "</text>\n";
  }
  o << "<text x=\"" << f1(fr.x(W / 2)) << "\" y=\"" << f1(fr.y(0) + 33)
    << "\" text-anchor=\"middle\" font-size=\"11\">x (m)</text>\n";
  o << "<text x=\"" << f1(fr.x(0) - 36) << "\" y=\"" << f1(fr.y(H / 2))
    << "\" text-anchor=\"middle\" font-size=\"11\" transform=\"rotate(-90 " << f1(fr.x(0) - 36)
    << " " << f1(fr.y(H / 2)) << ")\">y (m)</text>\n";

  // Obstacles: dynamic tracks first (faint), then the discs.
  for (const Obstacle& ob : r.obstacles) {
    if (!ob.dynamic) continue;
    const auto it = r.obstacle_tracks.find(ob.id);
    if (it == r.obstacle_tracks.end() || it->second.size() < 2) continue;
    o << "<path class=\"track dynamic\" d=\"" << path_d(fr, decimate(it->second, 1.0))
      << "\" fill=\"none\" stroke=\"" << kDynamicColour
      << "\" stroke-opacity=\"0.35\" stroke-width=\"1\" stroke-dasharray=\"3,2\"/>\n";
  }
  for (const Obstacle& ob : r.obstacles) {
    o << "<circle class=\"obstacle " << (ob.dynamic ? "dynamic" : "static") << "\" cx=\""
      << f1(fr.x(ob.position.x())) << "\" cy=\"" << f1(fr.y(ob.position.y())) << "\" r=\""
      << f1(ob.radius * fr.scale) << "\" ";
    if (ob.dynamic)
      o << "fill=\"" << kDynamicColour << "\" fill-opacity=\"0.45\" stroke=\"" << kDynamicColour
        << "\"/>\n";
    else
      o << "fill=\"#000\"/>\n";
  }

  // Paths: targets in red, mission UAVs in the colour of their final target.
  for (const Body& b : r.bodies) {
    const auto it = paths.by_id.find(b.id);
    if (it == paths.by_id.end()) continue;
    std::vector<Vec2> pts = smoothed ? bezier_smooth(it->second, 8, 8) : it->second;
    pts = decimate(pts, std::max(0.75, polyline_length(pts) / 1200.0));
    const bool mission = b.role == Role::Mission;
    const std::string colour = mission ? team_colour(r, final_team(r, b)) : kTargetColour;
    o << "<path class=\"path " << role_name(b.role) << "\" data-id=\"" << b.id << "\" d=\""
      << path_d(fr, pts) << "\" fill=\"none\" stroke=\"" << colour << "\" stroke-width=\""
      << (mission ? "1.2" : "1.6") << "\" stroke-linejoin=\"round\"/>\n";
  }
  // Starts.
  for (const Body& b : r.bodies)
    o << "<circle class=\"start " << role_name(b.role) << "\" cx=\"" << f1(fr.x(b.start.x()))
      << "\" cy=\"" << f1(fr.y(b.start.y())) << "\" r=\"4\" fill=\"none\" stroke=\""
      << (b.role == Role::Mission ? kMissionStart : kTargetStart) << "\" stroke-width=\"1.5\"/>\n";
  // Final positions (last recorded pose), lost UAVs crossed out.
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
    o << "<text x=\"" << f1(fr.x(row.position.x()) + 6) << "\" y=\""
      << f1(fr.y(row.position.y()) - 6) << "\" font-size=\"9\" fill=\"#333\">"
      << (mission ? std::to_string(b.id) : "T" + std::to_string(b.id)) << "</text>\n";
    if (b.lost) {
      const double cx = fr.x(row.position.x());
      const double cy = fr.y(row.position.y());
      o << "<path class=\"lost\" d=\"M" << f1(cx - 6) << "," << f1(cy - 6) << " L" << f1(cx + 6)
        << "," << f1(cy + 6) << " M" << f1(cx - 6) << "," << f1(cy + 6) << " L" << f1(cx + 6) << ","
        << f1(cy - 6) << "\" stroke=\"#000\" stroke-width=\"1.5\"/>\n";
    }
  }
  // Captures: a star with the time at each target's last capture (the one
  // that counted); earlier captures that were lost again (hold mode) as rings.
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
      << "\" font-size=\"10\" font-weight=\"bold\" fill=\"#000\">T" << c.target_id << " "
      << f1(c.time) << " s</text>\n";
  }
  o << "</g>\n";
}

constexpr double kLegendRow = 20.0;

/// Room for one legend entry (symbol + label at 11 px).
double legend_item_width(const std::string& label) {
  return 44.0 + 6.4 * static_cast<double>(label.size());
}

/// Draws the legend in rows within `width`; returns its height.
double draw_legend(std::ostringstream& o, const RunRecord& r, double x0, double y0, double width) {
  struct Item {
    std::string symbol;  // SVG of the symbol, drawn at (0, 0)
    std::string label;
  };
  std::vector<Item> items;
  auto line = [](const std::string& colour, const std::string& extra) {
    return "<line x1=\"-12\" y1=\"0\" x2=\"12\" y2=\"0\" stroke=\"" + colour +
           "\" stroke-width=\"2\" " + extra + "/>";
  };
  items.push_back({"<circle r=\"4\" fill=\"none\" stroke=\"" + std::string(kMissionStart) +
                       "\" stroke-width=\"1.5\"/>",
                   "mission UAV start"});
  items.push_back({"<circle r=\"4\" fill=\"none\" stroke=\"" + std::string(kTargetStart) +
                       "\" stroke-width=\"1.5\"/>",
                   "target start"});
  for (int j = 0; j < r.params.target.count; ++j)
    items.push_back(
        {line(team_colour(r, target_id(j)), ""), "rounding up T" + std::to_string(target_id(j))});
  items.push_back({line(kNoTeam, ""), "no target"});
  items.push_back({line(kTargetColour, ""), "target path"});
  items.push_back({"<circle r=\"6\" fill=\"#000\"/>", "static obstacle"});
  items.push_back({"<circle r=\"6\" fill=\"" + std::string(kDynamicColour) +
                       "\" fill-opacity=\"0.45\" stroke=\"" + kDynamicColour + "\"/>",
                   "dynamic obstacle, track"});
  items.push_back(
      {"<polygon points=\"8,0 -4.8,4.8 -4.8,-4.8\" fill=\"#bbb\" stroke=\"#000\" "
       "stroke-width=\"0.6\"/>",
       "final position, heading"});
  items.push_back({star(0, 0, 7.0, "legend-capture"), "capture (target, time)"});
  items.push_back({"<circle r=\"5\" fill=\"none\" stroke=\"#b8860b\" stroke-width=\"1.2\"/>",
                   "capture lost again"});
  items.push_back(
      {"<path d=\"M-5,-5 L5,5 M-5,5 L5,-5\" stroke=\"#000\" stroke-width=\"1.5\"/>", "lost UAV"});
  o << "<g class=\"legend\" font-size=\"11\">\n";
  double x = x0;
  double y = y0;
  for (const Item& it : items) {
    const double w = legend_item_width(it.label);
    if (x > x0 && x + w > x0 + width) {
      x = x0;
      y += kLegendRow;
    }
    o << "<g transform=\"translate(" << f1(x + 14) << " " << f1(y) << ")\">" << it.symbol
      << "<text x=\"20\" y=\"4\">" << xml_escape(it.label) << "</text></g>\n";
    x += w;
  }
  o << "</g>\n";
  return y + kLegendRow - y0;
}

std::string title_text(const RunRecord& r) {
  std::string t = r.params.name + " — " + to_string(r.params.method) + ", seed " +
                  std::to_string(r.params.seed) + ", " + to_string(r.params.target.escape) +
                  " escape, on capture " + to_string(r.params.mission.on_capture) + " — ";
  if (r.state == MissionState::Succeeded)
    t += "succeeded, roundup at t = " + f1(r.time_to_roundup.value_or(r.sim_time)) + " s";
  else if (r.state == MissionState::Failed)
    t += "failed (" + r.reason + ") at t = " + f1(r.sim_time) + " s";
  else
    t += "running, t = " + f1(r.sim_time) + " s";
  return t;
}

}  // namespace

std::string summary_json(const RunRecord& r) {
  const Params& p = r.params;
  json j;
  j["scenario"] = p.name;
  j["seed"] = p.seed;
  j["method"] = to_string(p.method);
  j["clock"] = to_string(p.clock);
  j["escape_mode"] = to_string(p.target.escape);
  j["on_capture"] = to_string(p.mission.on_capture);
  j["mission_uavs"] = p.uav.count;
  j["targets"] = p.target.count;
  j["success"] = r.state == MissionState::Succeeded;
  j["outcome"] = state_name(r.state);
  j["reason"] = r.reason;
  j["failure_detail"] = r.failure_detail;
  j["time_to_roundup"] = r.time_to_roundup ? json(r6(*r.time_to_roundup)) : json(nullptr);
  j["ticks"] = r.ticks;
  j["sim_time"] = r6(r.sim_time);
  j["dt"] = p.time.dt;
  j["t_max"] = p.time.t_max;
  json ct = json::object();
  for (const auto& [id, t] : r.capture_time)
    ct[std::to_string(id)] = t ? json(r6(*t)) : json(nullptr);
  j["capture_time"] = ct;
  j["collisions"] = {{"total", r.collisions.total()},
                     {"uav_uav", r.collisions.uav_uav},
                     {"uav_target", r.collisions.uav_target},
                     {"uav_obstacle", r.collisions.uav_obstacle},
                     {"target_obstacle", r.collisions.target_obstacle},
                     {"target_target", r.collisions.target_target}};
  j["min_clearance"] = {{"uav_uav", finite_or_null(r.min_clearance_uav_uav)},
                        {"uav_target", finite_or_null(r.min_clearance_uav_target)},
                        {"uav_obstacle", finite_or_null(r.min_clearance_uav_obstacle)}};

  json ids = json::array(), roles = json::array(), length = json::array(), smooth = json::array(),
       per_m = json::array(), switches = json::array(), stale = json::array(),
       saturated = json::array(), walls = json::array();
  int64_t switches_total = 0, stale_total = 0, saturated_total = 0;
  double mission_length = 0, mission_turning = 0;
  int mission_count = 0;
  for (const UavStats& s : r.uavs) {
    ids.push_back(s.id);
    roles.push_back(role_name(s.role));
    length.push_back(r6(s.path_length));
    smooth.push_back(r6(s.turning));
    per_m.push_back(s.path_length > 0 ? json(r6(s.turning / s.path_length)) : json(nullptr));
    switches.push_back(s.switches);
    stale.push_back(s.stale_commands);
    saturated.push_back(s.saturated_commands);
    walls.push_back(s.wall_contacts);
    if (s.role == Role::Mission) {
      switches_total += s.switches;
      stale_total += s.stale_commands;
      saturated_total += s.saturated_commands;
      mission_length += s.path_length;
      mission_turning += s.turning;
      ++mission_count;
    }
  }
  j["per_uav"] = {{"id", ids},
                  {"role", roles},
                  {"path_length", length},
                  {"smoothness", smooth},
                  {"turning_per_m", per_m},
                  {"switches", switches},
                  {"stale_commands", stale},
                  {"saturated_commands", saturated},
                  {"wall_contacts", walls}};
  j["smoothness_definition"] = "sum of |omega| * dt over the run, rad (lower is smoother)";
  j["switches_total"] = switches_total;
  j["stale_commands_total"] = stale_total;
  j["saturated_commands_total"] = saturated_total;
  j["path_length_mean"] = mission_count ? json(r6(mission_length / mission_count)) : json(nullptr);
  j["smoothness_mean"] = mission_count ? json(r6(mission_turning / mission_count)) : json(nullptr);

  const ClaimAgreement& a = r.agreement;
  j["claim_agreement"] = {{"rate", a.ticks_checked ? json(r6(static_cast<double>(a.ticks_agreed) /
                                                             static_cast<double>(a.ticks_checked)))
                                                   : json(nullptr)},
                          {"ticks_checked", a.ticks_checked},
                          {"ticks_agreed", a.ticks_agreed},
                          {"ticks_with_claims", a.ticks_with_claims},
                          {"claims_received", a.claims_received},
                          {"digest_mismatch_ticks", a.digest_mismatch_ticks},
                          {"slot_conflict_ticks", a.slot_conflict_ticks},
                          {"same_input_different_allocation", a.same_input_different_allocation},
                          {"conflicts_detected", a.conflicts_detected},
                          {"conflicts_resolved", a.conflicts_resolved},
                          {"agreed_at_end", a.agreed_at_end}};
  {
    json changes = json::array();
    for (const auto& c : a.changes)
      changes.push_back({{"tick", c.tick},
                         {"time", r6(static_cast<double>(c.tick) * r.params.time.dt)},
                         {"kind", c.kind},
                         {"periods_to_agree", c.periods >= 0 ? json(c.periods) : json(nullptr)}});
    j["claim_agreement"]["changes"] = changes;
  }
  {
    const OracleRecord& o = r.oracle;
    json unscored = json::object();
    for (const auto& [why, n] : o.unscored) unscored[why] = n;
    j["oracle"] = {{"periods", o.periods},
                   {"scored", o.scored},
                   {"optimal", o.optimal},
                   {"gap_mean", o.scored ? json(r6(o.gap_sum / static_cast<double>(o.scored))) : json(nullptr)},
                   {"gap_max", o.scored ? json(r6(o.gap_max)) : json(nullptr)},
                   {"unscored", unscored}};
  }
  if (r.params.method == Method::Auction)
    j["auction"] = {{"bids", r.auction_bids}, {"bid_messages", a.claims_received}};
  j["uavs_lost"] = r.uavs_lost;
  j["uavs_removed"] = r.uavs_removed;
  for (const auto& [key, text] : r.extra) {
    json v = json::parse(text, nullptr, false);
    j[key] = v.is_discarded() ? json(text) : v;
  }
  return j.dump(2) + "\n";
}

std::string trajectories_csv(const RunRecord& r) {
  std::string out = "tick,time,id,role,x,y,heading,v,assigned_target\n";
  out.reserve(out.size() + r.rows.size() * 56);
  char buf[160];
  for (const TrajectoryRow& row : r.rows) {
    std::snprintf(buf, sizeof buf, "%lld,%.3f,%d,%s,%.3f,%.3f,%.4f,%.3f,%d\n",
                  static_cast<long long>(row.tick), row.time, row.id, role_name(row.role),
                  row.position.x(), row.position.y(), row.heading, row.speed, row.assigned_target);
    out += buf;
  }
  return out;
}

std::string obstacles_csv(const RunRecord& r) {
  std::string out = "tick,time,id,kind,x,y,radius\n";
  char buf[160];
  const double dt = r.params.time.dt;
  std::size_t longest = 0;
  for (const auto& [id, track] : r.obstacle_tracks) longest = std::max(longest, track.size());
  for (std::size_t k = 0; k < std::max<std::size_t>(longest, 1); ++k) {
    for (const Obstacle& o : r.obstacles) {
      Vec2 pos = o.position;
      if (o.dynamic) {
        const auto it = r.obstacle_tracks.find(o.id);
        if (it == r.obstacle_tracks.end() || k >= it->second.size()) continue;
        pos = it->second[k];
      } else if (k > 0) {
        continue;
      }
      std::snprintf(buf, sizeof buf, "%zu,%.3f,%d,%s,%.3f,%.3f,%.3f\n", k,
                    static_cast<double>(k) * dt, o.id, o.dynamic ? "dynamic" : "static", pos.x(),
                    pos.y(), o.radius);
      out += buf;
    }
  }
  return out;
}

std::string events_ndjson(const RunRecord& r) {
  std::string out;
  for (const Event& e : r.events) {
    json o;
    o["tick"] = e.tick;
    o["time"] = r6(static_cast<double>(e.sim_time_ns) * 1e-9);
    o["kind"] = e.kind;
    o["uav_id"] = e.uav_id;
    const json d = json::parse(e.detail, nullptr, false);
    if (d.is_object()) {
      for (auto it = d.begin(); it != d.end(); ++it)
        if (!o.contains(it.key())) o[it.key()] = it.value();
    } else if (!e.detail.empty()) {
      o["detail"] = e.detail;
    }
    out += o.dump() + "\n";
  }
  return out;
}

namespace {

/// The SVG prologue of a figure: the root element, a white page, the title.
void open_figure(std::ostringstream& o, double width, double height, const std::string& title, int title_y) {
  o << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"" << f1(width)
    << "\" height=\"" << f1(height) << "\" viewBox=\"0 0 " << f1(width) << " " << f1(height)
    << "\" font-family=\"Helvetica, Arial, sans-serif\">\n";
  o << "<rect width=\"100%\" height=\"100%\" fill=\"#fff\"/>\n";
  o << "<text x=\"" << f1(width / 2) << "\" y=\"" << title_y
    << "\" text-anchor=\"middle\" font-size=\"16\">" << xml_escape(title) << "</text>\n";
}

}  // namespace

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
  const double height = legend_y + draw_legend(legend, r, 20, legend_y, width - 40) + 6;

  const Paths paths = collect_paths(r);
  std::ostringstream o;
  open_figure(o, width, height, title_text(r), 28);
  Frame a{left, top, scale, H};
  Frame b{left + pw + gap, top, scale, H};
  draw_panel(o, r, paths, a, false, "(a) roundup process");
  draw_panel(o, r, paths, b, true, "(b) Bezier-smoothed");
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
  const double height = legend_y + draw_legend(legend, r, 20, legend_y, width - 40) + 6;
  std::ostringstream o;
  open_figure(o, width, height, title_text(r), 26);
  const double dt = r.params.time.dt;
  for (std::size_t k = 0; k < times.size(); ++k) {
    const auto tick = static_cast<int64_t>(std::llround(times[k] / dt));
    const RunRecord s = record_at(r, std::min<int64_t>(tick, r.ticks));
    Frame fr{left + static_cast<double>(k) * (pw + gap), top, scale, H};
    std::string caption = "t = " + f1(times[k]) + " s";
    if (tick > r.ticks) caption += " (ended at " + f1(r.sim_time) + " s)";
    draw_panel(o, s, collect_paths(s), fr, false, caption);
  }
  o << legend.str();
  o << "</svg>\n";
  return o.str();
}

void write_run_outputs(const RunRecord& r, const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create output folder " + dir + ": " + ec.message());
  auto write = [&](const std::string& name, const std::string& text) {
    const fs::path path = fs::path(dir) / name;
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    f << text;
    f.close();
    if (!f) throw std::runtime_error("cannot write " + path.string());
  };
  write("summary.json", summary_json(r));
  write("trajectories.csv", trajectories_csv(r));
  write("obstacles.csv", obstacles_csv(r));
  write("events.ndjson", events_ndjson(r));
  write("trajectories.svg", trajectories_svg(r));
  write("snapshots.svg", snapshots_svg(r, snapshot_times(r)));
}

}  // namespace roundup::world
