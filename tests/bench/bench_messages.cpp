// Messages per tick and CDR bytes per message of the mission UAVs, measured
// on one roundup-sim run: every perception, claim and bid the cores publish
// is converted to its DDS type and serialized size-wise as Fast DDS would.
//   roundup-bench-messages SCENARIO [KEY=VALUE ...]
// prints one line per topic: messages per tick, mean and max bytes;
//   roundup-bench-messages --bound
// the largest perception the relay can make at 9 v 3, 30 v 10, 100 v 30.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <string>
#include <utility>
#include <vector>

#include "roundup/common/scenario.hpp"
#include "roundup/dds/convert.hpp"
#include "roundupPubSubTypes.h"
#include "sim_runner.hpp"

namespace {

struct Tally {
  uint64_t count = 0;
  uint64_t bytes = 0;
  uint32_t max = 0;
  void add(uint32_t b) {
    ++count;
    bytes += b;
    max = std::max(max, b);
  }
};

/// The CDR size Fast DDS gives the sample (its serialized payload).
template <class PubSub, class Msg>
uint32_t cdr_size(Msg m) {
  PubSub type;
  return type.getSerializedSizeProvider(&m)();
}

void print(const char* topic, const Tally& t, long ticks) {
  if (t.count == 0) {
    std::printf("  %-10s none\n", topic);
    return;
  }
  std::printf("  %-10s %7.2f messages/tick  %7.1f bytes mean  %6u bytes max\n", topic,
              static_cast<double>(t.count) / static_cast<double>(std::max(1L, ticks)),
              static_cast<double>(t.bytes) / static_cast<double>(t.count), t.max);
}

/// The largest perception of an n v m swarm: every target seen, every other
/// pursuer, every target track and every other pursuer's bid relayed.
uint32_t perception_bound(int n, int m) {
  roundup::Perception p;
  p.uav_id = 1;
  for (int t = 0; t < m; ++t) {
    const roundup::TargetObservation obs{roundup::target_id(t), 0, {0, 0}, {0, 0}};
    p.targets.push_back(obs);
    p.relayed_tracks.push_back({2, obs});
  }
  for (int i = 1; i < n; ++i) {
    p.relayed_uavs.push_back({roundup::mission_id(i), 0, 1, {0, 0}, 0.0, {}});
    p.relayed_bids.push_back({roundup::mission_id(i), 0, 1, 0, -1, -1, 0.0});
  }
  return cdr_size<roundup::msg::PerceptionPubSubType>(roundup::dds::to_msg(p));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 2 && std::string(argv[1]) == "--bound") {
    for (const auto& [n, m] : std::vector<std::pair<int, int>>{{9, 3}, {30, 10}, {100, 30}})
      std::printf("largest perception at %d v %d: %u bytes\n", n, m, perception_bound(n, m));
    return 0;
  }
  if (argc < 2) {
    std::fprintf(stderr, "usage: roundup-bench-messages SCENARIO [KEY=VALUE ...] | --bound\n");
    return 2;
  }
  try {
    const std::vector<std::string> sets(argv + 2, argv + argc);
    const roundup::Params p = roundup::load_scenario(argv[1], sets);
    Tally perception, claim, bid;
    roundup::launch::SimTap tap;
    tap.perception = [&](const roundup::Perception& m) {
      perception.add(cdr_size<roundup::msg::PerceptionPubSubType>(roundup::dds::to_msg(m)));
    };
    tap.claim = [&](const roundup::Claim& m) {
      claim.add(cdr_size<roundup::msg::ClaimPubSubType>(roundup::dds::to_msg(m)));
    };
    tap.bid = [&](const roundup::Bid& m) { bid.add(cdr_size<roundup::msg::BidPubSubType>(roundup::dds::to_msg(m))); };
    const auto r = roundup::launch::run_in_process(p, "", tap);
    std::printf("%s: %d v %d, %ld ticks, %s\n", argv[1], p.uav.count, p.target.count, r.ticks,
                r.success ? "succeeded" : "failed");
    for (const auto& s : sets) std::printf("  set %s\n", s.c_str());
    print("perception", perception, r.ticks);
    print("claim", claim, r.ticks);
    print("bid", bid, r.ticks);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "roundup-bench-messages: %s\n", e.what());
    return 1;
  }
}
