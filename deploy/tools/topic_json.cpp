#include "topic_json.hpp"

#include <string>

#include "roundup.h"

namespace roundup::tools {

using nlohmann::json;
namespace m = roundup::msg;

namespace {

json vec(const m::Vec2& v) { return {{"x", v.x()}, {"y", v.y()}}; }

json detection(const m::Detection& d) {
  return {{"uav_id", d.uav_id()}, {"position", vec(d.position())}, {"velocity", vec(d.velocity())}};
}

json to_json(const m::Scenario& s) {
  json roster = json::array();
  for (const auto& r : s.roster()) roster.push_back({{"uav_id", r.uav_id()}, {"role", r.role()}});
  return {{"name", s.name().to_string()},
          {"seed", s.seed()},
          {"clock_mode", s.clock_mode()},
          {"method", s.method()},
          {"arena_width", s.arena_width()},
          {"arena_height", s.arena_height()},
          {"dt", s.dt()},
          {"roster", roster},
          {"params_yaml", s.params_yaml()}};
}

json to_json(const m::Clock& c) {
  return {{"tick", c.tick()},
          {"sim_time_ns", c.sim_time_ns()},
          {"roster_version", c.roster_version()},
          {"live_ids", c.live_ids()},
          {"finished", c.finished()}};
}

json to_json(const m::SensorFrame& f) {
  json targets = json::array(), uavs = json::array(), obstacles = json::array();
  for (const auto& d : f.targets()) targets.push_back(detection(d));
  for (const auto& d : f.uavs()) uavs.push_back(detection(d));
  for (const auto& o : f.obstacles())
    obstacles.push_back({{"obstacle_id", o.obstacle_id()},
                         {"position", vec(o.position())},
                         {"velocity", vec(o.velocity())},
                         {"radius", o.radius()},
                         {"dynamic", o.dynamic()}});
  return {{"uav_id", f.uav_id()},
          {"tick", f.tick()},
          {"sim_time_ns", f.sim_time_ns()},
          {"position", vec(f.position())},
          {"heading", f.heading()},
          {"speed", f.speed()},
          {"targets", targets},
          {"uavs", uavs},
          {"obstacles", obstacles}};
}

json to_json(const m::Command& c) {
  return {{"uav_id", c.uav_id()}, {"tick", c.tick()}, {"v", c.v()}, {"omega", c.omega()}};
}

json to_json(const m::State& s) {
  return {
      {"uav_id", s.uav_id()},   {"tick", s.tick()},   {"role", s.role()},   {"position", vec(s.position())},
      {"heading", s.heading()}, {"speed", s.speed()}, {"alive", s.alive()}, {"assigned_target", s.assigned_target()}};
}

json observation(const m::TargetObservation& t) {
  return {{"target_id", t.target_id()},
          {"stamp_tick", t.stamp_tick()},
          {"position", vec(t.position())},
          {"velocity", vec(t.velocity())}};
}

json claim_summary(const m::ClaimSummary& c) {
  return {{"version", c.version()},
          {"input_digest", c.input_digest()},
          {"allocation_digest", c.allocation_digest()},
          {"target_id", c.target_id()},
          {"cluster", c.cluster()},
          {"slot", c.slot()},
          {"cost", c.cost()}};
}

// What a perception relays (range- or loss-limited radio; empty otherwise).
json relay_lists(const m::Perception& p) {
  json uavs = json::array(), tracks = json::array(), bids = json::array();
  for (const auto& u : p.relayed_uavs())
    uavs.push_back({{"uav_id", u.uav_id()},
                    {"tick", u.tick()},
                    {"hops", u.hops()},
                    {"position", vec(u.position())},
                    {"heading", u.heading()},
                    {"claim", claim_summary(u.claim())}});
  for (const auto& t : p.relayed_tracks())
    tracks.push_back({{"source", t.source()}, {"observation", observation(t.observation())}});
  for (const auto& b : p.relayed_bids())
    bids.push_back({{"uav_id", b.uav_id()},
                    {"tick", b.tick()},
                    {"hops", b.hops()},
                    {"layout", b.layout()},
                    {"cluster", b.cluster()},
                    {"slot", b.slot()},
                    {"price", b.price()}});
  return {{"uavs", uavs}, {"tracks", tracks}, {"bids", bids}};
}

json to_json(const m::Perception& p) {
  json targets = json::array();
  for (const auto& t : p.targets()) targets.push_back(observation(t));
  const json relay = relay_lists(p);
  return {{"uav_id", p.uav_id()},
          {"tick", p.tick()},
          {"position", vec(p.position())},
          {"heading", p.heading()},
          {"targets", targets},
          {"claim", claim_summary(p.claim())},
          {"relayed_uavs", relay.at("uavs")},
          {"relayed_tracks", relay.at("tracks")},
          {"relayed_bids", relay.at("bids")}};
}

json to_json(const m::Claim& c) {
  return {{"uav_id", c.uav_id()},
          {"tick", c.tick()},
          {"version", c.version()},
          {"input_digest", c.input_digest()},
          {"allocation_digest", c.allocation_digest()},
          {"target_id", c.target_id()},
          {"cluster", c.cluster()},
          {"slot", c.slot()},
          {"slot_position", vec(c.slot_position())},
          {"cost", c.cost()},
          {"escape_mode", c.escape_mode()},
          {"conflicts_resolved", c.conflicts_resolved()},
          {"auction_round", c.auction_round()},
          {"auction_bids", c.auction_bids()},
          {"candidates",
           [&] {
             json a = json::array();
             for (const auto& s : c.candidates())
               a.push_back({{"cluster", s.cluster()}, {"slot", s.slot()}, {"cost", s.cost()}});
             return a;
           }()},
          {"change_reason", c.change_reason().to_string()}};
}

json to_json(const m::Bid& b) {
  json prices = json::array();
  for (const auto& p : b.prices())
    prices.push_back({{"cluster", p.cluster()}, {"slot", p.slot()}, {"price", p.price()}});
  return {{"uav_id", b.uav_id()},   {"tick", b.tick()}, {"layout", b.layout()}, {"round", b.round()},
          {"cluster", b.cluster()}, {"slot", b.slot()}, {"price", b.price()},   {"prices", prices}};
}

json to_json(const m::Event& e) {
  // detail is a JSON object (world): embedded as such when it parses.
  json detail = json::parse(e.detail(), nullptr, false);
  if (detail.is_discarded()) detail = e.detail();
  return {{"tick", e.tick()},
          {"sim_time_ns", e.sim_time_ns()},
          {"kind", e.kind().to_string()},
          {"uav_id", e.uav_id()},
          {"detail", detail}};
}

json to_json(const m::Status& s) {
  json targets = json::array();
  for (const auto& t : s.targets())
    targets.push_back({{"target_id", t.target_id()},
                       {"captured", t.captured()},
                       {"landed", t.landed()},
                       {"captured_tick", t.captured_tick()}});
  return {{"tick", s.tick()},
          {"mission_state", s.mission_state()},
          {"targets", targets},
          {"reason", s.reason().to_string()}};
}

}  // namespace

json sample_to_json(dds::TopicKind k, const void* p) {
  using K = dds::TopicKind;
  switch (k) {
    case K::Scenario:
      return to_json(*static_cast<const m::Scenario*>(p));
    case K::Clock:
      return to_json(*static_cast<const m::Clock*>(p));
    case K::Sensor:
      return to_json(*static_cast<const m::SensorFrame*>(p));
    case K::Command:
      return to_json(*static_cast<const m::Command*>(p));
    case K::State:
      return to_json(*static_cast<const m::State*>(p));
    case K::Perception:
      return to_json(*static_cast<const m::Perception*>(p));
    case K::Claim:
      return to_json(*static_cast<const m::Claim*>(p));
    case K::Bid:
      return to_json(*static_cast<const m::Bid*>(p));
    case K::Event:
      return to_json(*static_cast<const m::Event*>(p));
    case K::Status:
      return to_json(*static_cast<const m::Status*>(p));
  }
  return json();
}

int sample_uav_id(dds::TopicKind k, const void* p) {
  using K = dds::TopicKind;
  switch (k) {
    case K::Sensor:
      return static_cast<const m::SensorFrame*>(p)->uav_id();
    case K::Command:
      return static_cast<const m::Command*>(p)->uav_id();
    case K::State:
      return static_cast<const m::State*>(p)->uav_id();
    case K::Perception:
      return static_cast<const m::Perception*>(p)->uav_id();
    case K::Claim:
      return static_cast<const m::Claim*>(p)->uav_id();
    case K::Bid:
      return static_cast<const m::Bid*>(p)->uav_id();
    case K::Event:
      return static_cast<const m::Event*>(p)->uav_id();
    default:
      return -1;
  }
}

}  // namespace roundup::tools
