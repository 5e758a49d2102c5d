#include "roundup/dds/convert.hpp"

namespace roundup::dds {

namespace {

msg::Vec2 v2(const Vec2& v) {
  msg::Vec2 m;
  m.x(v.x());
  m.y(v.y());
  return m;
}
Vec2 v2(const msg::Vec2& m) { return Vec2(m.x(), m.y()); }

msg::Detection det(const Detection& d) {
  msg::Detection m;
  m.uav_id(static_cast<uint16_t>(d.uav_id));
  m.position(v2(d.position));
  m.velocity(v2(d.velocity));
  return m;
}
Detection det(const msg::Detection& m) { return Detection{m.uav_id(), v2(m.position()), v2(m.velocity())}; }

// The fields a Claim and its ClaimSummary (inside a Perception) share, the
// same names on both sides: one copy for both directions of both types.
template <class M, class C>
void put_claim_core(M& m, const C& c) {
  m.version(c.version);
  m.input_digest(c.input_digest);
  m.allocation_digest(c.allocation_digest);
  m.target_id(c.target_id);
  m.cluster(c.cluster);
  m.slot(c.slot);
  m.cost(c.cost);
}
template <class C, class M>
void get_claim_core(C& c, const M& m) {
  c.version = m.version();
  c.input_digest = m.input_digest();
  c.allocation_digest = m.allocation_digest();
  c.target_id = m.target_id();
  c.cluster = m.cluster();
  c.slot = m.slot();
  c.cost = m.cost();
}

msg::TargetObservation observation(const TargetObservation& t) {
  msg::TargetObservation o;
  o.target_id(static_cast<uint16_t>(t.target_id));
  o.stamp_tick(t.stamp_tick);
  o.position(v2(t.position));
  o.velocity(v2(t.velocity));
  return o;
}
TargetObservation observation(const msg::TargetObservation& o) {
  return TargetObservation{o.target_id(), o.stamp_tick(), v2(o.position()), v2(o.velocity())};
}

msg::RelayedUav relayed(const RelayedUav& u) {
  msg::RelayedUav m;
  m.uav_id(static_cast<uint16_t>(u.uav_id));
  m.tick(u.tick);
  m.hops(static_cast<uint16_t>(u.hops));
  m.position(v2(u.position));
  m.heading(u.heading);
  put_claim_core(m.claim(), u.claim);
  return m;
}

msg::RelayedBid relayed(const RelayedBid& b) {
  msg::RelayedBid m;
  m.uav_id(static_cast<uint16_t>(b.uav_id));
  m.tick(b.tick);
  m.hops(static_cast<uint16_t>(b.hops));
  m.layout(b.layout);
  m.cluster(b.cluster_key);
  m.slot(b.slot);
  m.price(b.price);
  return m;
}

}  // namespace

msg::SensorFrame to_msg(const SensorFrame& f) {
  msg::SensorFrame m;
  m.uav_id(static_cast<uint16_t>(f.uav_id));
  m.tick(f.tick);
  m.sim_time_ns(f.sim_time_ns);
  m.position(v2(f.position));
  m.heading(f.heading);
  m.speed(f.speed);
  for (const auto& d : f.targets) m.targets().push_back(det(d));
  for (const auto& d : f.uavs) m.uavs().push_back(det(d));
  for (const auto& o : f.obstacles) {
    msg::ObstacleDetection od;
    od.obstacle_id(static_cast<uint16_t>(o.obstacle_id));
    od.position(v2(o.position));
    od.velocity(v2(o.velocity));
    od.radius(o.radius);
    od.dynamic(o.dynamic);
    m.obstacles().push_back(od);
  }
  return m;
}

SensorFrame from_msg(const msg::SensorFrame& m) {
  SensorFrame f;
  f.uav_id = m.uav_id();
  f.tick = m.tick();
  f.sim_time_ns = m.sim_time_ns();
  f.position = v2(m.position());
  f.heading = m.heading();
  f.speed = m.speed();
  for (const auto& d : m.targets()) f.targets.push_back(det(d));
  for (const auto& d : m.uavs()) f.uavs.push_back(det(d));
  for (const auto& o : m.obstacles())
    f.obstacles.push_back(
        ObstacleDetection{o.obstacle_id(), v2(o.position()), v2(o.velocity()), o.radius(), o.dynamic()});
  return f;
}

msg::Command to_msg(const Command& c) {
  msg::Command m;
  m.uav_id(static_cast<uint16_t>(c.uav_id));
  m.tick(c.tick);
  m.v(c.v);
  m.omega(c.omega);
  return m;
}
Command from_msg(const msg::Command& m) { return Command{m.uav_id(), m.tick(), m.v(), m.omega()}; }

msg::Perception to_msg(const Perception& p) {
  msg::Perception m;
  m.uav_id(static_cast<uint16_t>(p.uav_id));
  m.tick(p.tick);
  m.position(v2(p.position));
  m.heading(p.heading);
  for (const auto& t : p.targets) m.targets().push_back(observation(t));
  put_claim_core(m.claim(), p.claim);
  for (const auto& u : p.relayed_uavs) m.relayed_uavs().push_back(relayed(u));
  for (const auto& t : p.relayed_tracks) {
    msg::RelayedTrack r;
    r.source(static_cast<uint16_t>(t.source));
    r.observation(observation(t.observation));
    m.relayed_tracks().push_back(r);
  }
  for (const auto& b : p.relayed_bids) m.relayed_bids().push_back(relayed(b));
  return m;
}

Perception from_msg(const msg::Perception& m) {
  Perception p;
  p.uav_id = m.uav_id();
  p.tick = m.tick();
  p.position = v2(m.position());
  p.heading = m.heading();
  for (const auto& o : m.targets()) p.targets.push_back(observation(o));
  for (const auto& u : m.relayed_uavs()) {
    RelayedUav r{u.uav_id(), u.tick(), u.hops(), v2(u.position()), u.heading(), {}};
    get_claim_core(r.claim, u.claim());
    p.relayed_uavs.push_back(r);
  }
  for (const auto& t : m.relayed_tracks())
    p.relayed_tracks.push_back(RelayedTrack{t.source(), observation(t.observation())});
  for (const auto& b : m.relayed_bids())
    p.relayed_bids.push_back(RelayedBid{b.uav_id(), b.tick(), b.hops(), b.layout(), b.cluster(), b.slot(), b.price()});
  const msg::ClaimSummary& mc = m.claim();
  // A writer whose Perception type has no `claim` yet (an older recording,
  // another vendor's tool) leaves every field at zero: that is no claim, not
  // a claim of target 0 (no UAV has id 0), which the edge would reject.
  const bool absent = mc.version() == 0 && mc.input_digest() == 0 && mc.allocation_digest() == 0 &&
                      mc.target_id() == 0 && mc.cluster() == 0 && mc.slot() == 0 && mc.cost() == 0.0;
  if (!absent) get_claim_core(p.claim, mc);
  return p;
}

msg::Claim to_msg(const Claim& c) {
  msg::Claim m;
  m.uav_id(static_cast<uint16_t>(c.uav_id));
  m.tick(c.tick);
  put_claim_core(m, c);
  m.slot_position(v2(c.slot_position));
  m.escape_mode(c.escape_mode);
  m.conflicts_resolved(c.conflicts_resolved);
  m.auction_round(c.auction_round);
  m.auction_bids(c.auction_bids);
  for (const auto& s : c.candidates) {
    if (m.candidates().size() >= 256) break;
    msg::SlotCost sc;
    sc.cluster(s.cluster);
    sc.slot(s.slot);
    sc.cost(s.cost);
    m.candidates().push_back(sc);
  }
  m.change_reason(c.change_reason.substr(0, 128));
  return m;
}

msg::Bid to_msg(const Bid& b) {
  msg::Bid m;
  m.uav_id(static_cast<uint16_t>(b.uav_id));
  m.tick(b.tick);
  m.layout(b.layout);
  m.round(b.round);
  m.cluster(b.cluster_key);
  m.slot(b.slot);
  m.price(b.price);
  for (const auto& p : b.prices) {
    if (m.prices().size() >= 256) break;
    msg::SlotPrice sp;
    sp.cluster(p.cluster_key);
    sp.slot(p.slot);
    sp.price(p.price);
    m.prices().push_back(sp);
  }
  return m;
}

Bid from_msg(const msg::Bid& m) {
  Bid b;
  b.uav_id = m.uav_id();
  b.tick = m.tick();
  b.layout = m.layout();
  b.round = m.round();
  b.cluster_key = m.cluster();
  b.slot = m.slot();
  b.price = m.price();
  for (const auto& p : m.prices()) b.prices.push_back(SlotPrice{p.cluster(), p.slot(), p.price()});
  return b;
}

Claim from_msg(const msg::Claim& m) {
  Claim c;
  c.uav_id = m.uav_id();
  c.tick = m.tick();
  get_claim_core(c, m);
  c.slot_position = v2(m.slot_position());
  c.escape_mode = m.escape_mode();
  c.conflicts_resolved = m.conflicts_resolved();
  c.auction_round = m.auction_round();
  c.auction_bids = m.auction_bids();
  for (const auto& s : m.candidates()) c.candidates.push_back(Claim::SlotCost{s.cluster(), s.slot(), s.cost()});
  c.change_reason = m.change_reason();
  return c;
}

msg::Event to_msg(const Event& e) {
  msg::Event m;
  m.tick(e.tick);
  m.sim_time_ns(e.sim_time_ns);
  m.kind(e.kind.substr(0, 32));
  m.uav_id(e.uav_id);
  m.detail(e.detail);
  return m;
}
Event from_msg(const msg::Event& m) {
  return Event{m.tick(), m.sim_time_ns(), m.kind().to_string(), m.uav_id(), m.detail()};
}

msg::Status to_msg(const Status& s) {
  msg::Status m;
  m.tick(s.tick);
  m.mission_state(static_cast<uint8_t>(s.state));
  for (const auto& t : s.targets) {
    msg::TargetStatus ts;
    ts.target_id(static_cast<uint16_t>(t.target_id));
    ts.captured(t.captured);
    ts.landed(t.landed);
    ts.captured_tick(t.captured_tick);
    m.targets().push_back(ts);
  }
  m.reason(s.reason.substr(0, 128));
  return m;
}

Status from_msg(const msg::Status& m) {
  Status s;
  s.tick = m.tick();
  s.state = static_cast<MissionState>(m.mission_state());
  for (const auto& t : m.targets())
    s.targets.push_back(TargetStatus{t.target_id(), t.captured(), t.landed(), t.captured_tick()});
  s.reason = m.reason().to_string();
  return s;
}

}  // namespace roundup::dds
