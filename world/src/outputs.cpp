// The run's tables: trajectories.csv, obstacles.csv and events.ndjson, and
// the writing of the whole output folder (docs/design.md "Outputs").
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "report_util.hpp"
#include "roundup/world/report.hpp"

namespace roundup::world {

using detail::r6;
using detail::role_name;
using nlohmann::json;

std::string trajectories_csv(const RunRecord& r) {
  std::string out = "tick,time,id,role,x,y,heading,v,assigned_target\n";
  out.reserve(out.size() + r.rows.size() * 56);
  char buf[160];
  for (const TrajectoryRow& row : r.rows) {
    std::snprintf(buf, sizeof buf, "%lld,%.3f,%d,%s,%.3f,%.3f,%.4f,%.3f,%d\n", static_cast<long long>(row.tick),
                  row.time, row.id, role_name(row.role), row.position.x(), row.position.y(), row.heading, row.speed,
                  row.assigned_target);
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
      std::snprintf(buf, sizeof buf, "%zu,%.3f,%d,%s,%.3f,%.3f,%.3f\n", k, static_cast<double>(k) * dt, o.id,
                    o.dynamic ? "dynamic" : "static", pos.x(), pos.y(), o.radius);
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
