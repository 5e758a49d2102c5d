// The fix for Fast DDS 2.9.1's lease-check race (common/src/fastdds_fixes.cpp),
// with real participants on a DDS domain of the test's own.

#include <unistd.h>

#include <chrono>
#include <memory>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "roundup/common/dds_node.hpp"
#include "roundup/common/fastdds_fixes.hpp"

namespace {

using roundup::dds::Node;
using roundup::dds::NodeOptions;

TEST(FastddsFixes, TheLibraryCallsTheRaceFreeLeaseCheck) {
  EXPECT_TRUE(roundup::dds::lease_check_fix_active());
}

// Without the fix this aborts the test process (SIGABRT on the assert in
// PDP.cpp) in about one run in three: ten participants with a 20 ms lease,
// so every peer's lease timer fires fifty times a second, leave together,
// thirty times over. Domain 221..230 (the launcher's tests use 20..220).
TEST(FastddsFixes, ParticipantsLeavingTogetherWithShortLeasesDoNotAbortTheOthers) {
  constexpr int kParticipants = 10;
  constexpr int kRounds = 30;
  const int domain = 221 + static_cast<int>(getpid() % 10);
  for (int round = 0; round < kRounds; ++round) {
    std::vector<std::unique_ptr<Node>> nodes;
    for (int i = 0; i < kParticipants; ++i) {
      NodeOptions opt;
      opt.domain = domain;
      opt.name = "roundup-lease-race-" + std::to_string(i);
      opt.lease_s = 0.02;
      nodes.push_back(std::make_unique<Node>(opt));
    }
    // Until every node has discovered the nine others (bounded: 5 s). Seen
    // at least once: with a 20 ms lease a busy machine may drop and
    // rediscover a peer meanwhile.
    std::vector<std::set<std::string>> seen(nodes.size());
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    auto all_discovered = [&] {
      bool all = true;
      for (std::size_t i = 0; i < nodes.size(); ++i) {
        for (const auto& ev : nodes[i]->take_peer_events())
          if (ev.kind == roundup::dds::PeerEvent::Discovered && ev.name != nodes[i]->options().name)
            seen[i].insert(ev.name);
        all = all && static_cast<int>(seen[i].size()) >= kParticipants - 1;
      }
      return all;
    };
    while (!all_discovered() && std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    ASSERT_TRUE(all_discovered()) << "round " << round << ": the participants did not discover each other";
    // A varying phase against the lease timers, then all leave at once.
    std::this_thread::sleep_for(std::chrono::milliseconds(50 + (round * 37) % 100));
    nodes.clear();
  }
}

}  // namespace
