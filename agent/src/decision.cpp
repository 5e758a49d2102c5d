#include "roundup/agent/decision.hpp"

#include <algorithm>
#include <cmath>

#include "roundup/common/bezier.hpp"
#include "roundup/common/rng.hpp"

namespace roundup::agent {

using allocator::PursuerState;
using allocator::TargetTrack;

uint64_t input_digest(const allocator::FusedPicture& picture,
                      const std::vector<PursuerState>& pursuers) {
  Fnv1a h;
  h.add(picture.digest());
  for (const auto& s : pursuers) {
    h.add(s.id);
    h.add(s.position.x());
    h.add(s.position.y());
    h.add(s.previous_target);
  }
  return h.value();
}

AgentCore::AgentCore(int uav_id, const Params& params) : id_(uav_id), p_(params) {}

allocator::Allocation AgentCore::allocate(const std::vector<PursuerState>& pursuers,
                                          const std::vector<TargetTrack>& tracks,
                                          int64_t tick) const {
  if (p_.method == Method::Greedy)
    return allocator::allocate_greedy(pursuers, tracks, tick, p_.time.dt, p_.allocation, p_.arena);
  return allocator::allocate_hungarian(pursuers, tracks, tick, p_.time.dt, p_.allocation, p_.arena);
}

ControlInput AgentCore::control_input(const SensorFrame& frame,
                                      const std::vector<PursuerState>& pursuers) const {
  ControlInput in;
  in.position = frame.position;
  in.heading = frame.heading;
  in.speed = frame.speed;
  in.step_dt = p_.time.dt;  // one tick, for the safety layer's one-step rule
  for (const auto& d : frame.uavs) in.uavs.push_back(NeighbourView{d.uav_id, d.position, d.velocity});
  for (const auto& d : frame.targets)
    in.targets.push_back(NeighbourView{d.uav_id, d.position, d.velocity});
  for (const auto& o : frame.obstacles)
    in.obstacles.push_back(ObstacleView{o.position, o.velocity, o.radius});

  const allocator::Assignment* mine = has_allocation_ ? allocation_.find(id_) : nullptr;
  if (!mine || mine->cluster < 0) {
    if (picture_.empty() && p_.allocation.search_radius > 0) {
      // No target known to anyone: sweep a rotating ring around the arena
      // centre (our choice; the paper assumes the targets are sensed).
      const double t = static_cast<double>(frame.tick) * p_.time.dt;
      const double a = 2.0 * kPi * (id_ - 1) / std::max(1, p_.uav.count) + p_.allocation.search_rate * t;
      in.has_goal = true;
      in.goal = Vec2(p_.arena.width / 2, p_.arena.height / 2) +
                p_.allocation.search_radius * Vec2(std::cos(a), std::sin(a));
    }
    return in;  // spare pursuer: hold position
  }
  in.has_goal = true;
  in.goal = mine->slot_position;
  {
    const auto& members = allocation_.clusters[static_cast<std::size_t>(mine->cluster)].target_ids;
    Vec2 v(0, 0);
    int m = 0;
    for (const auto& t : picture_.tracks())
      if (std::find(members.begin(), members.end(), t.id) != members.end()) {
        v += t.velocity;
        ++m;
      }
    if (m > 0) in.goal_velocity = v / m;
  }

  // (17)-(18): the team of this cluster, its centroid and its closest and
  // farthest member, seen from the cluster's predicted centre.
  const auto& cluster = allocation_.clusters[static_cast<std::size_t>(mine->cluster)];
  Vec2 sum(0, 0);
  int n = 0;
  double dmin = INFINITY, dmax = 0;
  for (const auto& a : allocation_.assignments) {
    if (a.cluster != mine->cluster) continue;
    auto it = std::find_if(pursuers.begin(), pursuers.end(),
                           [&](const PursuerState& s) { return s.id == a.pursuer_id; });
    if (it == pursuers.end()) continue;
    const Vec2 pos = (a.pursuer_id == id_) ? frame.position : it->position;
    sum += pos;
    ++n;
    const double d = (pos - cluster.centre).norm();
    dmin = std::min(dmin, d);
    dmax = std::max(dmax, d);
  }
  if (n > 0) {
    in.swarm.valid = true;
    in.swarm.target = cluster.centre;
    in.swarm.centroid = sum / n;
    in.swarm.d_min = dmin;
    in.swarm.d_max = dmax;
  }
  return in;
}

SensorFrame AgentCore::filter_own_position(const SensorFrame& raw) {
  // Own position: dead reckoning from its last command, corrected towards
  // the noisy fix (a fixed-gain complementary filter, ours). The frame's
  // detections share the fix's error, so they are moved by the same offset:
  // relative geometry stays exact, absolute noise drops by about
  // sqrt(alpha / (2 - alpha)).
  const double alpha = p_.noise.own_filter_gain;
  if (!own_estimate_ || alpha >= 1.0) {
    own_estimate_ = raw.position;
  } else {
    const Vec2 predicted =
        *own_estimate_ + last_v_ * p_.time.dt * Vec2(std::cos(raw.heading), std::sin(raw.heading));
    own_estimate_ = predicted + alpha * (raw.position - predicted);
  }
  const Vec2 offset = *own_estimate_ - raw.position;
  SensorFrame f = raw;
  f.position += offset;
  for (auto& d : f.targets) d.position += offset;
  for (auto& d : f.uavs) d.position += offset;
  for (auto& o : f.obstacles) o.position += offset;
  return f;
}

DecisionOutput AgentCore::step(const DecisionInput& raw_in) {
  DecisionOutput out;
  DecisionInput in = raw_in;
  in.frame = filter_own_position(raw_in.frame);
  const int64_t k = in.frame.tick;
  const auto is_live = [&](int id) {
    return std::binary_search(in.live_ids.begin(), in.live_ids.end(), id);
  };

  // 1. Fusion of the previous tick's perceptions of every live mission UAV,
  // its own included (DESIGN.md "The allocation", step 1).
  std::vector<const Perception*> perceptions;
  if (own_previous_) perceptions.push_back(&*own_previous_);
  for (const auto& p : in.peer_perceptions)
    if (p.uav_id != id_ && is_live(p.uav_id)) perceptions.push_back(&p);
  std::sort(perceptions.begin(), perceptions.end(),
            [](const Perception* a, const Perception* b) { return a->uav_id < b->uav_id; });
  for (const Perception* p : perceptions)
    for (const auto& obs : p->targets) picture_.offer(p->uav_id, obs);
  const auto timeout_ticks = static_cast<int64_t>(std::ceil(p_.allocation.track_timeout / p_.time.dt));
  picture_.expire(k, timeout_ticks);
  // Targets the world no longer integrates (landed) are dropped at once.
  for (const auto& t : picture_.tracks())
    if (!is_live(t.id)) picture_.erase(t.id);

  // 2. The pursuers as their own perceptions report them, each with the
  // target of its previous claim (for the hysteresis of step 4).
  std::map<int, int> previous_target;
  if (own_previous_claim_) previous_target[id_] = own_previous_claim_->target_id;
  for (const auto& c : in.peer_claims)
    if (c.uav_id != id_) previous_target[c.uav_id] = c.target_id;
  std::vector<PursuerState> pursuers;
  for (const Perception* p : perceptions) {
    auto it = previous_target.find(p->uav_id);
    pursuers.push_back(PursuerState{p->uav_id, p->position, it == previous_target.end() ? -1 : it->second});
  }

  // 3-4. Escape mode, capacities, slots, assignment, once per period.
  const int period = std::max(1, p_.allocation.period_ticks);
  out.input_digest = input_digest(picture_, pursuers);
  if (!pursuers.empty() && (!has_allocation_ || k % period == 0)) {
    allocation_ = allocate(pursuers, picture_.tracks(), k);
    has_allocation_ = true;
    ++version_;
    out.allocated = true;
  }
  out.allocation = allocation_;

  // Control with its own frame of tick k.
  const ControlInput ci = control_input(in.frame, pursuers);
  out.terms = compute_terms(ci, p_.control, p_.uav, p_.arena);
  Vec2 desired = out.terms.total;
  if (p_.control.smoothing) {
    // Online Bezier smoothing of the reference velocity: the quadratic Bezier
    // of the last three desired velocities evaluated at t = 1/2
    // (= 1/4 d[k-2] + 1/2 d[k-1] + 1/4 d[k]).
    desired_history_.push_back(desired);
    while (desired_history_.size() > 3) desired_history_.pop_front();
    if (desired_history_.size() == 3)
      desired = bezier_point({desired_history_[0], desired_history_[1], desired_history_[2]}, 0.5);
  }
  const UnicycleCommand nominal = to_unicycle(desired, in.frame.heading, out.terms.speed_cap, p_.uav, p_.control);
  const UnicycleCommand cmd = safety_filter(ci, nominal, desired, p_.control, p_.uav, p_.arena, &out.safety_override);
  out.command = Command{id_, k, cmd.v, cmd.omega};
  last_v_ = cmd.v;

  // 5. What it perceives itself, and its claim.
  out.perception.uav_id = id_;
  out.perception.tick = k;
  out.perception.position = in.frame.position;
  out.perception.heading = in.frame.heading;
  for (const auto& d : in.frame.targets)
    out.perception.targets.push_back(TargetObservation{d.uav_id, k, d.position, d.velocity});

  out.claim.uav_id = id_;
  out.claim.tick = k;
  out.claim.version = version_;
  out.claim.input_digest = out.input_digest;
  out.claim.allocation_digest = has_allocation_ ? allocation_.digest() : 0;
  out.claim.escape_mode = static_cast<uint8_t>(allocation_.mode);
  if (const auto* a = has_allocation_ ? allocation_.find(id_) : nullptr) {
    out.claim.target_id = a->target_id;
    out.claim.cluster = a->cluster >= 0 ? allocation_.clusters[static_cast<std::size_t>(a->cluster)].key() : -1;
    out.claim.slot = a->slot;
    out.claim.slot_position = a->slot_position;
    out.claim.cost = a->cost;
  }
  own_previous_ = out.perception;
  own_previous_claim_ = out.claim;
  return out;
}

}  // namespace roundup::agent
