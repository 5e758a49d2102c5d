// The run record (report.hpp): everything the outputs are made of, taken
// from the World's state at the end of the run.
#include <optional>
#include <string>

#include "world_impl.hpp"

namespace roundup::world {

RunRecord World::run_record() const {
  const Impl& im = *impl_;
  RunRecord r;
  r.params = p_;
  r.ticks = tick_;
  r.sim_time = time();
  r.state = state_;
  r.reason = im.reason;
  r.failure_detail = im.failure_detail;
  if (im.roundup_tick) r.time_to_roundup = static_cast<double>(*im.roundup_tick) * p_.time.dt;
  for (const auto& [id, tr] : im.targets)
    r.capture_time[id] = tr.first_capture_tick >= 0
                             ? std::optional<double>(static_cast<double>(tr.first_capture_tick) * p_.time.dt)
                             : std::nullopt;
  r.collisions = im.collisions;
  r.min_clearance_uav_uav = im.min_uav_uav;
  r.min_clearance_uav_target = im.min_uav_target;
  r.min_clearance_uav_obstacle = im.min_uav_obstacle;
  for (const auto& [id, st] : im.stats) r.uavs.push_back(st);
  r.agreement = detail::claim_agreement(im.claims, im.claims_received, bodies_, im.lost_tick, im.truth_groups,
                                        im.truth_mode, p_.allocation.period_ticks, im.radio_groups);
  r.oracle = im.oracle;
  for (const auto& [id, n] : im.auction_bids) r.auction_bids += n;

  r.uavs_lost = im.lost_ids;
  r.uavs_removed = im.removed_ids;
  r.bodies = bodies_;
  r.obstacles = obstacles_;
  r.obstacle_tracks = im.obstacle_tracks;
  r.rows = rows_;
  r.events = events_;
  r.captures = im.captures;
  r.extra = extra_;
  return r;
}

std::string World::summary_json() const { return ::roundup::world::summary_json(run_record()); }

void World::write_outputs(const std::string& dir) const { write_run_outputs(run_record(), dir); }

}  // namespace roundup::world
