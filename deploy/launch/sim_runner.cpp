#include "sim_runner.hpp"

#include <chrono>
#include <map>

#include <nlohmann/json.hpp>

#include "roundup/agent/decision.hpp"
#include "roundup/target/escape.hpp"
#include "roundup/world/world.hpp"

namespace roundup::launch {

SimResult run_in_process(const Params& p, const std::string& out_dir, const SimTap& tap) {
  const auto t0 = std::chrono::steady_clock::now();
  world::World w(p);
  std::map<int, agent::AgentCore> agents;
  for (int i = 0; i < p.uav.count; ++i) agents.emplace(mission_id(i), agent::AgentCore(mission_id(i), p));
  std::map<int, Perception> perceptions;  // of the previous tick
  std::map<int, Bid> bids;
  while (!w.finished()) {
    const std::vector<SensorFrame> frames = w.sense();
    const std::vector<int> live = w.live_ids();
    std::map<int, Command> cmds;
    std::map<int, Perception> next_perceptions;
    std::map<int, Bid> next_bids;
    for (const SensorFrame& f : frames) {
      if (is_target_id(f.uav_id)) {
        cmds[f.uav_id] = target::escape_command(f, target_index(f.uav_id), p);
        continue;
      }
      agent::DecisionInput in;
      in.frame = f;
      in.live_ids = live;
      for (const auto& [id, pe] : perceptions)
        if (id != f.uav_id) in.peer_perceptions.push_back(pe);
      for (const auto& [id, b] : bids)
        if (id != f.uav_id) in.peer_bids.push_back(b);
      const agent::DecisionOutput out = agents.at(f.uav_id).step(in);
      next_perceptions[f.uav_id] = out.perception;
      if (out.has_bid) next_bids[f.uav_id] = out.bid;
      if (tap.perception) tap.perception(out.perception);
      if (tap.claim) tap.claim(out.claim);
      if (tap.bid && out.has_bid) tap.bid(out.bid);
      w.record_claim(out.claim);
      cmds[f.uav_id] = out.command;
    }
    perceptions = std::move(next_perceptions);
    bids = std::move(next_bids);
    w.step(cmds);
  }
  SimResult r;
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.ticks = static_cast<long>(w.tick());
  w.set_extra("wall_time_s", nlohmann::json(r.wall_s).dump());
  r.summary_json = w.summary_json();
  const auto j = nlohmann::json::parse(r.summary_json);
  r.success = j.value("success", false);
  if (j.contains("time_to_roundup") && j["time_to_roundup"].is_number()) r.time_to_roundup = j["time_to_roundup"];
  if (!out_dir.empty()) w.write_outputs(out_dir);
  return r;
}

}  // namespace roundup::launch
