// summary.json (docs/design.md "Outputs"): the run's outcome, collisions,
// clearances, per-UAV counters, claim agreement, the oracle and the extras.
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "report_util.hpp"
#include "roundup/world/report.hpp"

namespace roundup::world {

using detail::r6;
using detail::role_name;
using nlohmann::json;

namespace {

json finite_or_null(double v) { return std::isfinite(v) ? json(r6(v)) : json(nullptr); }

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

/// What ran and how it ended: scenario, outcome, times, collisions, clearances.
void add_outcome(json& j, const RunRecord& r) {
  const Params& p = r.params;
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
  for (const auto& [id, t] : r.capture_time) ct[std::to_string(id)] = t ? json(r6(*t)) : json(nullptr);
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
}

/// Per-UAV counters (path length, smoothness, switches, stale and saturated
/// commands, wall contacts) and their mission-UAV totals and means.
void add_uav_counters(json& j, const RunRecord& r) {
  json ids = json::array(), roles = json::array(), length = json::array(), smooth = json::array(),
       per_m = json::array(), switches = json::array(), stale = json::array(), saturated = json::array(),
       walls = json::array();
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
}

// Range-limited radio: agreement within each component of the radio graph,
// and how long the components took to agree again after the graph changed.
void add_component_agreement(json& j, const RunRecord& r) {
  const ClaimAgreement::PerComponent& c = r.agreement.per_component;
  const auto ratio = [](int64_t a, int64_t b) {
    return b ? json(r6(static_cast<double>(a) / static_cast<double>(b))) : json(nullptr);
  };
  const int64_t reagreed = c.graph_changes - c.not_reagreed;
  j["per_component"] = {
      {"rate", ratio(c.ticks_agreed, c.ticks_checked)},
      {"ticks_checked", c.ticks_checked},
      {"ticks_agreed", c.ticks_agreed},
      {"components_mean", ratio(c.components_sum, c.ticks_checked)},
      {"components_max", c.components_max},
      {"graph_changes", c.graph_changes},
      {"reagree_time_mean",
       reagreed ? json(r6(static_cast<double>(c.reagree_ticks_sum) * r.params.time.dt / static_cast<double>(reagreed)))
                : json(nullptr)},
      {"reagree_time_max",
       reagreed ? json(r6(static_cast<double>(c.reagree_ticks_max) * r.params.time.dt)) : json(nullptr)},
      {"not_reagreed", c.not_reagreed}};
}

void add_claim_agreement(json& j, const RunRecord& r) {
  const ClaimAgreement& a = r.agreement;
  j["claim_agreement"] = {
      {"rate", a.ticks_checked ? json(r6(static_cast<double>(a.ticks_agreed) / static_cast<double>(a.ticks_checked)))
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
  if (r.params.uav.comm_range > 0) add_component_agreement(j["claim_agreement"], r);
}

void add_oracle(json& j, const RunRecord& r) {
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

}  // namespace

std::string summary_json(const RunRecord& r) {
  json j;
  add_outcome(j, r);
  add_uav_counters(j, r);
  add_claim_agreement(j, r);
  add_oracle(j, r);
  if (r.params.method == Method::Auction)
    j["auction"] = {{"bids", r.auction_bids}, {"bid_messages", r.agreement.claims_received}};
  j["uavs_lost"] = r.uavs_lost;
  j["uavs_removed"] = r.uavs_removed;
  for (const auto& [key, text] : r.extra) {
    json v = json::parse(text, nullptr, false);
    j[key] = v.is_discarded() ? json(text) : v;
  }
  return j.dump(2) + "\n";
}

}  // namespace roundup::world
