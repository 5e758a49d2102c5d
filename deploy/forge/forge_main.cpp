// roundup-forge: a misbehaving participant, for tests. It joins a run's DDS
// domain and, at every tick of the world's clock, publishes samples that the
// edge validation (common/validate.hpp) must reject: NaN and infinite
// numbers, positions far outside the arena, ids not in the roster, stale and
// future ticks, oversized sequences, a clock and sensor frames not from the
// world, and (with --as agent:N) valid-looking samples from a second process
// using an id that is already alive. A run with the forge must end exactly as
// without it.
//
//   roundup-forge --domain D [--as agent:N] [--kinds k1,k2,...] [--duration S]
//
// Exit code 0 when the world ended the run (or --duration passed), 4 if no
// scenario appeared within --startup-timeout, 2 on bad usage.
#include <chrono>
#include <cmath>
#include <iostream>
#include <limits>
#include <optional>
#include <set>
#include <sstream>

#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>

#include "roundup.h"
#include "roundup/dds/cli.hpp"
#include "roundup/dds/convert.hpp"
#include "roundup/dds/logging.hpp"
#include "roundup/dds/node.hpp"
#include "roundup/dds/process.hpp"
#include "roundup/dds/session.hpp"

namespace roundup {
namespace {

using dds::TopicKind;
using steady = std::chrono::steady_clock;

// Every kind the forge knows, and the rejection it should cause.
const std::vector<std::pair<std::string, std::string>> kKinds = {
    {"command-nan", "command with v = NaN (not_finite)"},
    {"command-unknown-id", "command of uav 77, not in the roster (unknown_id)"},
    {"command-stale", "command 100 ticks behind, from tick 100 on (stale_tick)"},
    {"command-future", "command 1000 ticks ahead (future_tick)"},
    {"claim-inf", "claim with an infinite cost (not_finite)"},
    {"claim-wrong-role", "claim of a target id (wrong_role)"},
    {"claim-bad-target", "claim of target 999 (unknown_id)"},
    {"perception-inf", "perception at an infinite position (not_finite)"},
    {"perception-far", "perception 1e6 m outside the arena (out_of_arena)"},
    {"perception-oversized", "perception with 200 targets (oversized)"},
    {"perception-bad-claim", "perception whose claim in short names target 999 (unknown_id)"},
    {"sensor-nan", "sensor frame with a NaN heading (not_finite)"},
    {"sensor-foreign", "well-formed sensor frame, not from the world (foreign_source)"},
    {"clock-foreign", "well-formed clock saying the run is over, not from the world (foreign_source)"},
    {"clock-unknown-id", "clock listing uav 77 as live (unknown_id)"},
    {"duplicate", "with --as agent:N: valid-looking command/perception/claim of uav N (duplicate_id)"},
};

// The command line.
struct ForgeArgs {
  int domain = 0;
  double startup_timeout = 30.0;
  double duration = 120.0;
  std::string level = "info";
  int as_id = -1;               ///< --as agent:N, -1 without
  std::set<std::string> kinds;  ///< the kinds to forge, checked
};

std::string kinds_help() {
  std::string s;
  for (const auto& [k, d] : kKinds) s += "  " + k + ": " + d + "\n";
  return s;
}

// --as agent:N -> N; an exit code if malformed.
std::optional<int> parse_as(const std::string& as, int& as_id) {
  if (as.empty()) return std::nullopt;
  if (as.rfind("agent:", 0) != 0) {
    std::cerr << "roundup-forge: error: --as '" << as << "': expected agent:N\n";
    return kExitBadInput;
  }
  try {
    as_id = std::stoi(as.substr(6));
  } catch (const std::exception&) {
    as_id = -1;
  }
  if (as_id < 1) {
    std::cerr << "roundup-forge: error: --as '" << as << "': N must be a mission UAV id >= 1\n";
    return kExitBadInput;
  }
  return std::nullopt;
}

// --kinds (default: all but duplicate; with --as: duplicate), checked against
// kKinds; an exit code if one is unknown or duplicate lacks --as.
std::optional<int> parse_kinds(const std::string& kinds_arg, int as_id, std::set<std::string>& kinds) {
  std::stringstream ks(kinds_arg);
  for (std::string k; std::getline(ks, k, ',');)
    if (!k.empty()) kinds.insert(k);
  if (kinds.empty()) {
    if (as_id > 0)
      kinds.insert("duplicate");
    else
      for (const auto& [k, d] : kKinds)
        if (k != "duplicate") kinds.insert(k);
  }
  for (const auto& k : kinds) {
    bool known = false;
    for (const auto& kk : kKinds) known = known || kk.first == k;
    if (!known) {
      std::cerr << "roundup-forge: error: unknown kind '" << k << "' (see --help)\n";
      return kExitBadInput;
    }
  }
  if (kinds.count("duplicate") && as_id < 0) {
    std::cerr << "roundup-forge: error: kind 'duplicate' needs --as agent:N\n";
    return kExitBadInput;
  }
  return std::nullopt;
}

// An exit code if the command line is not one to run.
std::optional<int> parse_args(int argc, char** argv, ForgeArgs& a) {
  std::string as, kinds_arg;
  CLI::App app{
      "roundup-forge: a misbehaving participant that publishes invalid samples into a run, to test the "
      "edge validation. Kinds:\n" +
      kinds_help()};
  add_process_options(app, a.domain, a.startup_timeout, a.level);
  app.add_option("--as", as, "take the participant name of agent:N (a second process with a live id)");
  app.add_option("--kinds", kinds_arg, "comma-separated kinds (default: all but duplicate; with --as: duplicate)");
  app.add_option("--duration", a.duration, "longest run time, s")->check(CLI::PositiveNumber);
  if (const int rc = parse_process_options(app, argc, argv); rc >= 0) return rc;
  if (auto code = parse_as(as, a.as_id)) return code;
  return parse_kinds(kinds_arg, a.as_id, a.kinds);
}

// Publishes the forged samples of one world tick into the run.
class Forger {
 public:
  /// Creates the writers (before the scenario comes, so that they are
  /// matched by the first tick).
  explicit Forger(dds::Node& node)
      : node_(node),
        command_w_(node.writer(TopicKind::Command)),
        claim_w_(node.writer(TopicKind::Claim)),
        perception_w_(node.writer(TopicKind::Perception)),
        clock_w_(node.writer(TopicKind::Clock)) {}

  /// The run's scenario and roster; the victim is --as N or the first
  /// mission UAV.
  void set_run(const dds::ScenarioInfo& info, int as_id) {
    p_ = info.params;
    victim_ = as_id > 0 ? as_id : mission_id(0);
    target_ = p_.target.count > 0 ? target_id(0) : 101;
    for (const auto& e : info.roster) roster_ids_.push_back(e.uav_id);
  }

  /// Every sample of `kinds` for world tick `tick`.
  void forge(const std::set<std::string>& kinds, int64_t tick);
  uint64_t written() const { return written_; }

 private:
  void command(int id, int64_t t, double v);
  void claim(int id, int tgt, double cost);
  void perception(Vec2 pos, int n_targets, int claimed = -1);
  void sensor(double heading);
  void clock(std::vector<int> live, bool fin);

  dds::Node& node_;
  dds::fdds::DataWriter* command_w_;
  dds::fdds::DataWriter* claim_w_;
  dds::fdds::DataWriter* perception_w_;
  dds::fdds::DataWriter* clock_w_;
  Params p_;
  int victim_ = -1;
  int target_ = -1;
  std::vector<int> roster_ids_;
  int64_t tick_ = 0;
  uint64_t written_ = 0;
};

void Forger::command(int id, int64_t t, double v) {
  msg::Command m = dds::to_msg(Command{id, t, v, 0.0});
  command_w_->write(&m);
  ++written_;
}

void Forger::claim(int id, int tgt, double cost) {
  Claim c;
  c.uav_id = id;
  c.tick = tick_;
  c.target_id = tgt;
  c.cost = cost;
  msg::Claim m = dds::to_msg(c);
  claim_w_->write(&m);
  ++written_;
}

void Forger::perception(Vec2 pos, int n_targets, int claimed) {
  Perception pe;
  pe.claim.target_id = claimed;
  pe.uav_id = victim_;
  pe.tick = tick_;
  pe.position = pos;
  for (int j = 0; j < n_targets; ++j)
    pe.targets.push_back(TargetObservation{target_, tick_, Vec2(100, 100), Vec2(0, 0)});
  msg::Perception m = dds::to_msg(pe);
  perception_w_->write(&m);
  ++written_;
}

void Forger::sensor(double heading) {
  SensorFrame f;
  f.uav_id = mission_id(p_.uav.count > 1 ? 1 : 0);
  f.tick = tick_ + 1;
  f.position = Vec2(p_.arena.width / 2, p_.arena.height / 2);
  f.heading = heading;
  msg::SensorFrame m = dds::to_msg(f);
  node_.writer(TopicKind::Sensor, f.uav_id)->write(&m);  // into the victim's partition
  ++written_;
}

void Forger::clock(std::vector<int> live, bool fin) {
  msg::Clock m;
  m.tick(tick_ + 1);
  m.sim_time_ns(static_cast<int64_t>(static_cast<double>(tick_ + 1) * p_.time.dt * 1e9));
  for (int id : live) m.live_ids().push_back(static_cast<uint16_t>(id));
  m.roster_version(static_cast<uint32_t>(live.size()));
  m.finished(fin);
  clock_w_->write(&m);
  ++written_;
}

void Forger::forge(const std::set<std::string>& kinds, int64_t tick) {
  tick_ = tick;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const int victim = victim_, target = target_;
  if (kinds.count("command-nan")) command(victim, tick, nan);
  if (kinds.count("command-unknown-id")) command(77, tick, 1.0);
  if (kinds.count("command-stale") && tick >= 100) command(victim, tick - 100, 1.0);
  if (kinds.count("command-future")) command(victim, tick + 1000, 1.0);
  if (kinds.count("claim-inf")) claim(victim, target, inf);
  if (kinds.count("claim-wrong-role")) claim(target, target, 1.0);
  if (kinds.count("claim-bad-target")) claim(victim, 999, 1.0);
  if (kinds.count("perception-inf")) perception(Vec2(inf, 0), 1);
  if (kinds.count("perception-far")) perception(Vec2(1e6, 1e6), 1);
  if (kinds.count("perception-oversized")) perception(Vec2(100, 100), 200);
  if (kinds.count("perception-bad-claim")) perception(Vec2(100, 100), 1, 999);
  if (kinds.count("sensor-nan")) sensor(nan);
  if (kinds.count("sensor-foreign")) sensor(0.0);
  if (kinds.count("clock-foreign")) clock(roster_ids_, true);
  if (kinds.count("clock-unknown-id")) {
    std::vector<int> live = roster_ids_;
    live.push_back(77);
    std::sort(live.begin(), live.end());
    clock(live, false);
  }
  if (kinds.count("duplicate")) {
    command(victim, tick, 0.0);
    perception(Vec2(p_.arena.width / 2, p_.arena.height / 2), 0);
    claim(victim, -1, 0.0);
  }
}

// Until the world's clock says the run is over, --duration passes or a stop:
// the forged samples once per world tick (or every 50 ms before the clock
// starts).
int run_forge(dds::Node& node, const ForgeArgs& a, const std::string& name, const std::atomic<bool>& stop) {
  auto* scenario_r = node.reader(TopicKind::Scenario);
  auto* clock_r = node.reader(TopicKind::Clock);
  Forger forger(node);
  const auto info = dds::wait_for_scenario(node, scenario_r, a.startup_timeout, stop);
  if (!info) {
    if (stop) return kExitSuccess;
    spdlog::error("no scenario on domain {} within {:.0f} s", a.domain, a.startup_timeout);
    return kExitPeerLost;
  }
  forger.set_run(*info, a.as_id);
  spdlog::info("forging {} kind(s) as '{}' into scenario '{}' on domain {}", a.kinds.size(), name, info->params.name,
               a.domain);
  const std::string world = dds::participant_name("world");
  std::vector<msg::Clock> clock_in;
  std::vector<dds::fdds::InstanceHandle_t> from;
  int64_t tick = 0;
  const auto t_end = steady::now() + std::chrono::duration<double>(a.duration);
  auto last_sent = steady::now() - std::chrono::seconds(1);
  int64_t last_tick_sent = -1;
  while (!stop.load() && steady::now() < t_end) {
    clock_in.clear();
    from.clear();
    dds::take_all(clock_r, clock_in, from);
    bool finished = false;
    for (std::size_t i = 0; i < clock_in.size(); ++i) {
      if (node.check_source(from[i], world) != dds::SourceCheck::Ok) continue;  // our own, for one
      tick = std::max<int64_t>(tick, clock_in[i].tick());
      finished = finished || clock_in[i].finished();
    }
    if (finished) break;
    if (tick == last_tick_sent && steady::now() - last_sent < std::chrono::milliseconds(50)) {
      node.wait(std::chrono::milliseconds(20));
      continue;
    }
    last_tick_sent = tick;
    last_sent = steady::now();
    forger.forge(a.kinds, tick);
  }
  spdlog::info("wrote {} forged samples; last world tick seen {}", forger.written(), tick);
  return kExitSuccess;
}

}  // namespace

int forge_main(int argc, char** argv) {
  ForgeArgs a;
  if (const auto code = parse_args(argc, argv, a)) return *code;
  block_stop_signals();
  setup_logging("forge", a.level);
  const std::string name = a.as_id > 0 ? dds::participant_name("agent", a.as_id) : dds::participant_name("forge");
  std::unique_ptr<dds::Node> node_ptr;
  try {
    dds::NodeOptions no;
    no.domain = a.domain;
    no.name = name;
    node_ptr = std::make_unique<dds::Node>(no);
  } catch (const std::exception& e) {
    spdlog::error("cannot start: {}", e.what());
    return kExitInternal;
  }
  dds::Node& node = *node_ptr;
  std::atomic<bool> stop{false};
  return run_process([&]() -> int { return run_forge(node, a, name, stop); },
                     [&] {
                       stop.store(true);
                       node.wake();
                     });
}

}  // namespace roundup

int main(int argc, char** argv) { return roundup::forge_main(argc, argv); }
