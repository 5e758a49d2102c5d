// Work-arounds for two Fast DDS 2.9.1 asserts that abort a process, with
// real participants on DDS domains of the test's own: the lease-check race
// (common/dds/src/fastdds_fixes.cpp) and the sample read after its release by a
// writer with positive ACKs disabled (Node::writer_qos, dds/src/node.cpp).

#include <unistd.h>

#include <chrono>
#include <memory>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include "roundup/common/messages.hpp"
#include "roundup/dds/convert.hpp"
#include "roundup/dds/fastdds_fixes.hpp"
#include "roundup/dds/node.hpp"

namespace {

using roundup::dds::Node;
using roundup::dds::NodeOptions;
using roundup::dds::TopicKind;
namespace fdds = eprosima::fastdds::dds;

// Until `done()` holds, at most `seconds`.
template <class F>
bool wait_until(F done, double seconds) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!done()) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

// Writes ticks 0..n-1 of UAV 1 (`Sample`: Perception or Command), each
// followed by taking what `r` got within 1 s. Returns the count taken, or
// -1 if a write failed.
template <class Sample, class Msg>
int write_and_take(fdds::DataWriter* w, fdds::DataReader* r, int n) {
  int taken = 0;
  for (int tick = 0; tick < n; ++tick) {
    Sample sample;
    sample.uav_id = 1;
    sample.tick = tick;
    Msg m = roundup::dds::to_msg(sample);
    if (!w->write(&m)) return -1;
    Msg got;
    fdds::SampleInfo info;
    wait_until([&] { return r->get_unread_count() > 0; }, 1.0);
    while (r->take_next_sample(&got, &info) == ReturnCode_t::RETCODE_OK) taken += info.valid_data ? 1 : 0;
  }
  return taken;
}

TEST(FastddsFixes, TheLibraryCallsTheRaceFreeLeaseCheck) { EXPECT_TRUE(roundup::dds::lease_check_fix_active()); }

TEST(FastddsFixes, TheLibraryCallsThePerReaderHeartbeat) { EXPECT_TRUE(roundup::dds::heartbeat_fix_active()); }

TEST(FastddsFixes, TheLibraryCallsTheNewcomerOnlyAnnouncement) { EXPECT_TRUE(roundup::dds::announce_fix_active()); }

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

// Fast DDS 2.9.1, a reliable writer with positive ACKs disabled: when every
// matched reader acknowledges a sample while it is delivered, a volatile
// writer frees it before it reads its timestamp, and the assert
// `interval.count() >= 0` (StatefulWriter.cpp:446) aborts the process. An
// agent reads its own perception writer, intraprocess: it aborted on its
// first write when it was the only mission UAV, or the last one left. With
// the writers transient-local (Node::writer_qos) the sample stays intact.
// Without that, this test aborts on its first write.
TEST(FastddsFixes, APeriodicWriterWhoseOnlyReaderIsInItsOwnParticipantDoesNotAbort) {
  NodeOptions opt;
  // Domains 18 and 19: the launcher's tests use 20..220, the lease test
  // 221..230, and above 230 a process that has made many participants (the
  // lease test, when the binary runs all its tests) has no ports left.
  opt.domain = 18;
  opt.name = "roundup-agent-1";
  Node node(opt);
  fdds::DataWriter* w = node.writer(TopicKind::Perception);
  fdds::DataReader* r = node.reader(TopicKind::Perception);
  ASSERT_TRUE(wait_until([&] { return roundup::dds::matched(w) >= 1; }, 5.0))
      << "the perception writer did not match the reader of its own participant";
  const int taken = write_and_take<roundup::Perception, roundup::msg::Perception>(w, r, 20);
  ASSERT_GE(taken, 0) << "a write failed";
  EXPECT_EQ(taken, 20) << "the reader in the writer's own participant should get every sample";
}

// The same with a DDS tool's best-effort reader as the only reader: it
// counts as acknowledged once the sample is sent. A tool watching
// roundup/command after the world has gone must not abort the UAVs.
TEST(FastddsFixes, APeriodicWriterWhoseOnlyReaderIsBestEffortDoesNotAbort) {
  NodeOptions opt;
  opt.domain = 19;
  opt.name = "roundup-agent-1";
  Node agent(opt);
  fdds::DataWriter* w = agent.writer(TopicKind::Command);

  // The tool: a participant of its own with one best-effort reader.
  opt.name = "a-dds-tool";
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipant* tool = factory->create_participant(opt.domain, roundup::dds::participant_qos(opt));
  ASSERT_NE(tool, nullptr);
  fdds::TypeSupport ts = roundup::dds::make_type_support(TopicKind::Command);
  ASSERT_EQ(ts.register_type(tool), ReturnCode_t::RETCODE_OK);
  fdds::Topic* topic =
      tool->create_topic(roundup::dds::topic_name(TopicKind::Command), ts.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  fdds::Subscriber* sub = tool->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  ASSERT_NE(topic, nullptr);
  ASSERT_NE(sub, nullptr);
  fdds::DataReaderQos rq = fdds::DATAREADER_QOS_DEFAULT;
  rq.reliability().kind = fdds::BEST_EFFORT_RELIABILITY_QOS;
  fdds::DataReader* r = sub->create_datareader(topic, rq);
  ASSERT_NE(r, nullptr);
  ASSERT_TRUE(wait_until([&] { return roundup::dds::matched(w) == 1; }, 5.0))
      << "the command writer did not match the tool's best-effort reader";

  const int taken = write_and_take<roundup::Command, roundup::msg::Command>(w, r, 20);
  EXPECT_GE(taken, 0) << "a write failed";
  EXPECT_GE(taken, 15) << "the best-effort reader should get (almost) every sample";
  tool->delete_contained_entities();
  factory->delete_participant(tool);
}

}  // namespace
