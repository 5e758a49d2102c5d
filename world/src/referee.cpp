// The referee (docs/design.md "Referee"): collisions, counted once per
// contact episode (one involving a mission UAV fails the mission; target-
// obstacle and target-target contacts are counted but do not, targets are
// not ours to fly), captures and the end of the mission. Its geometry: a
// target is enclosed when enough pursuers are close and it lies strictly
// inside their convex hull, i.e. no angular gap between their bearings
// reaches 180 degrees.
#include "roundup/world/referee.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "world_impl.hpp"

namespace roundup::world {

namespace {
// A pursuer closer than this to the target has no bearing; it is ignored
// by the gap (it is a collision anyway).
constexpr double kSameSpot = 1e-9;
// Gaps within this of pi count as pi: a target on the hull's edge is not
// strictly inside it.
constexpr double kGapTolerance = 1e-9;
}  // namespace

double largest_angular_gap(const Vec2& centre, const std::vector<Vec2>& points) {
  std::vector<double> bearings;
  bearings.reserve(points.size());
  for (const Vec2& q : points) {
    const Vec2 d = q - centre;
    if (d.norm() < kSameSpot) continue;
    bearings.push_back(std::atan2(d.y(), d.x()));
  }
  if (bearings.size() < 2) return 2.0 * kPi;
  std::sort(bearings.begin(), bearings.end());
  double gap = 2.0 * kPi - (bearings.back() - bearings.front());  // across +-pi
  for (std::size_t i = 1; i < bearings.size(); ++i) gap = std::max(gap, bearings[i] - bearings[i - 1]);
  return gap;
}

bool enclosed(const Vec2& target, const std::vector<Vec2>& pursuers, double radius, int min_pursuers) {
  std::vector<Vec2> near;
  for (const Vec2& q : pursuers)
    if ((q - target).norm() <= radius) near.push_back(q);
  if (static_cast<int>(near.size()) < std::max(min_pursuers, 1)) return false;
  return largest_angular_gap(target, near) < kPi - kGapTolerance;
}

// --- the World's referee ----------------------------------------------------

using detail::body_name;
using detail::kEps;
using detail::num;
using detail::r3;
using detail::surface_gap;
using nlohmann::json;

namespace {

void count_collision(CollisionCounts& n, const std::string& kind) {
  if (kind == "uav_uav")
    ++n.uav_uav;
  else if (kind == "uav_target")
    ++n.uav_target;
  else if (kind == "uav_obstacle")
    ++n.uav_obstacle;
  else if (kind == "target_obstacle")
    ++n.target_obstacle;
  else
    ++n.target_target;
}

}  // namespace

void World::track_clearances() {
  Impl& im = *impl_;
  for (std::size_t i = 0; i < bodies_.size(); ++i) {
    const Body& a = bodies_[i];
    if (!a.alive || a.role != Role::Mission) continue;
    for (std::size_t j = 0; j < bodies_.size(); ++j) {
      const Body& b = bodies_[j];
      if (j == i || !b.alive) continue;
      const double gap = surface_gap(a.position, a.radius, b.position, b.radius);
      if (b.role == Role::Mission) {
        if (j > i) im.min_uav_uav = std::min(im.min_uav_uav, gap);
      } else {
        im.min_uav_target = std::min(im.min_uav_target, gap);
      }
    }
    for (const Obstacle& o : obstacles_)
      im.min_uav_obstacle = std::min(im.min_uav_obstacle, surface_gap(a.position, a.radius, o.position, o.radius));
  }
}

void World::referee(int64_t now) {
  const std::string mission_collision = referee_collisions(now);
  track_clearances();
  if (!mission_collision.empty()) {
    end_mission(now, MissionState::Failed, "collision", mission_collision);
    return;
  }
  referee_captures(now);
  referee_mission_end(now);
}

std::string World::referee_collisions(int64_t now) {
  Impl& im = *impl_;
  const double t_now = static_cast<double>(now) * p_.time.dt;
  char where[64];
  std::snprintf(where, sizeof where, " at t=%.1f s", t_now);
  std::set<std::pair<int, int>> contacts;
  std::string mission_collision;
  auto report = [&](const std::string& kind, int a, const json& detail, const std::string& text) {
    emit(now, "collision", a, detail.dump());
    count_collision(im.collisions, kind);
    if (kind.rfind("uav_", 0) == 0 && mission_collision.empty()) mission_collision = text + where;
  };
  for (std::size_t i = 0; i < bodies_.size(); ++i) {
    const Body& a = bodies_[i];
    if (!a.alive) continue;
    for (std::size_t j = i + 1; j < bodies_.size(); ++j) {
      const Body& b = bodies_[j];
      if (!b.alive) continue;
      const double gap = surface_gap(a.position, a.radius, b.position, b.radius);
      if (gap >= 0) continue;
      const auto key = std::make_pair(a.id, b.id);
      contacts.insert(key);
      if (im.contacts.count(key)) continue;
      const bool am = a.role == Role::Mission;
      const bool bm = b.role == Role::Mission;
      const std::string kind = am && bm ? "uav_uav" : (am || bm) ? "uav_target" : "target_target";
      report(kind, a.id, json{{"kind", kind}, {"other", b.id}, {"gap", r3(gap)}},
             body_name(a) + " and " + body_name(b) + " collided");
    }
    for (const Obstacle& o : obstacles_) {
      const double gap = surface_gap(a.position, a.radius, o.position, o.radius);
      if (gap >= 0) continue;
      const auto key = std::make_pair(a.id, -o.id);
      contacts.insert(key);
      if (im.contacts.count(key)) continue;
      const std::string kind = a.role == Role::Mission ? "uav_obstacle" : "target_obstacle";
      report(kind, a.id, json{{"kind", kind}, {"obstacle_id", o.id}, {"dynamic", o.dynamic}, {"gap", r3(gap)}},
             body_name(a) + " hit " + (o.dynamic ? "dynamic" : "static") + " obstacle " + std::to_string(o.id));
    }
  }
  im.contacts = std::move(contacts);
  return mission_collision;
}

namespace {

/// The capture of `t` at tick `now`, with the pursuers within `radius`.
CaptureMark capture_mark(const Body& t, int64_t now, double t_now, const std::vector<Vec2>& pursuers,
                         const std::vector<int>& pursuer_ids, double radius) {
  CaptureMark cm;
  cm.target_id = t.id;
  cm.tick = now;
  cm.time = t_now;
  cm.position = t.position;
  for (std::size_t k = 0; k < pursuers.size(); ++k)
    if ((pursuers[k] - t.position).norm() <= radius) cm.pursuers.push_back(pursuer_ids[k]);
  return cm;
}

}  // namespace

void World::referee_captures(int64_t now) {
  Impl& im = *impl_;
  const double t_now = static_cast<double>(now) * p_.time.dt;
  // Captures: enclosure by the mission UAVs present (lost ones hover but are there).
  std::vector<Vec2> pursuers;
  std::vector<int> pursuer_ids;
  for (const Body& b : bodies_)
    if (b.alive && b.role == Role::Mission) {
      pursuers.push_back(b.position);
      pursuer_ids.push_back(b.id);
    }
  const double radius = p_.mission.capture_radius;
  for (Body& t : bodies_) {
    if (t.role != Role::Target || !t.alive) continue;
    Impl::TargetRef& tr = im.targets[t.id];
    // A lost target (its process is gone; it hovers until removed) is not
    // captured: the agents have dropped it, so an enclosure of it is chance.
    const bool lost = im.lost_tick.count(t.id) > 0;
    if (!lost && enclosed(t.position, pursuers, radius, p_.mission.min_pursuers)) {
      if (tr.enclosed_since < 0) tr.enclosed_since = now;
      const double held = static_cast<double>(now - tr.enclosed_since) * p_.time.dt;
      if (!tr.captured && held >= p_.time.t_hold - kEps) {
        tr.captured = true;
        tr.captured_tick = now;
        if (tr.first_capture_tick < 0) tr.first_capture_tick = now;
        const CaptureMark cm = capture_mark(t, now, t_now, pursuers, pursuer_ids, radius);
        im.captures.push_back(cm);
        emit(now, "capture", t.id,
             json{{"target", t.id},
                  {"pursuers", cm.pursuers},
                  {"hold_s", r3(held)},
                  {"x", r3(t.position.x())},
                  {"y", r3(t.position.y())}}
                 .dump());
        if (p_.mission.on_capture == OnCapture::Land) {
          t.alive = false;
          t.landed = true;
          t.speed = 0;
          t.omega = 0;
          emit(now, "target_landed", t.id, json{{"target", t.id}}.dump());
        }
      }
    } else {
      tr.enclosed_since = -1;
      if (tr.captured) {
        tr.captured = false;
        tr.captured_tick = -1;
        emit(now, "capture_lost", t.id, json{{"target", t.id}}.dump());
      }
    }
  }
}

void World::referee_mission_end(int64_t now) {
  Impl& im = *impl_;
  const double t_now = static_cast<double>(now) * p_.time.dt;
  // Mission end. Targets removed after their process was lost do not count;
  // a scenario without targets runs until t_max (obstacle-only tools).
  int required = 0;
  int captured = 0;
  for (const Body& t : bodies_) {
    if (t.role != Role::Target || (!t.alive && !t.landed)) continue;
    ++required;
    if (im.targets[t.id].captured) ++captured;
  }
  if (p_.target.count > 0 && required == 0) {
    end_mission(now, MissionState::Failed, "no targets left", "every target was removed before its capture");
  } else if (p_.target.count > 0 && captured == required) {
    im.roundup_tick = now;
    end_mission(now, MissionState::Succeeded, "all targets captured", "");
  } else if (t_now >= p_.time.t_max - kEps) {
    end_mission(now, MissionState::Failed, "timeout",
                std::to_string(captured) + " of " + std::to_string(required) +
                    " targets captured at t_max = " + num(p_.time.t_max) + " s");
  }
}

void World::end_mission(int64_t now, MissionState state, const std::string& reason, const std::string& detail) {
  Impl& im = *impl_;
  state_ = state;
  im.reason = reason;
  im.failure_detail = detail;
  json d{{"outcome", state == MissionState::Succeeded ? "succeeded" : "failed"}, {"reason", reason}};
  if (!detail.empty()) d["failure_detail"] = detail;
  if (im.roundup_tick) d["time_to_roundup"] = static_cast<double>(*im.roundup_tick) * p_.time.dt;
  emit(now, "mission_end", -1, d.dump());
}

}  // namespace roundup::world
