// The DDS side of the observation tools (roundup-echo, roundup-record): a
// participant of its own ("roundup-echo", ...) with the participant QoS of
// every roundup process (dds::participant_qos: the same XML profile and
// discovery), readers of the roundup topics with a QoS that matches every
// writer of them, and Fast DDS's built-in discovery (participants, writers,
// readers with their topic, type and QoS) for `roundup-echo --list`.
#pragma once

#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include <fastdds/rtps/common/SerializedPayload.h>
#include <fastdds/dds/core/condition/GuardCondition.hpp>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "roundup/dds/node.hpp"

namespace roundup::tools {

namespace fdds = eprosima::fastdds::dds;

/// A participant seen by discovery.
struct PeerInfo {
  std::string guid_prefix;
  std::string name;    ///< participant name ("roundup-agent-3")
  std::string role;    ///< "agent", "world", ... ("" if not a roundup name)
  int id = -1;         ///< the id in the name, -1 if none
  std::string vendor;  ///< "eProsima", "Eclipse Cyclone DDS", or the vendor id
};

/// A remote writer or reader seen by discovery.
struct EndpointInfo {
  std::string guid;
  std::string participant;  ///< its participant's guid prefix
  bool writer = true;
  std::string topic, type;
  bool reliable = false;
  bool transient_local = false;
  double deadline_s = 0;  ///< 0 = infinite
};

/// Serialized size and bytes (CDR with its encapsulation header) of samples.
std::vector<uint8_t> serialize(fdds::TypeSupport& ts, const void* sample);
/// The other way: `cdr` (as serialize gives it) into `sample`; false if it
/// does not deserialize.
bool deserialize(fdds::TypeSupport& ts, const std::vector<uint8_t>& cdr, void* sample);

class Tap : public fdds::DomainParticipantListener {
 public:
  /// A participant named `name` on `domain` (throws on failure).
  Tap(int domain, const std::string& name);
  ~Tap() override;
  Tap(const Tap&) = delete;
  Tap& operator=(const Tap&) = delete;

  /// A reader of topic k: the topic's reliability and durability (topics.hpp),
  /// keep-last `depth` per instance (keep-all for the event topic), or
  /// keep-all with room for a backlog of 10^6 samples when `depth` <= 0 (the
  /// recorder: a lockstep run writes faster than a sample is turned into
  /// JSON, and keep-last would drop the oldest).
  void subscribe(dds::TopicKind k, int depth = 64);

  using SampleFn =
      std::function<void(dds::TopicKind, const void* sample, const fdds::SampleInfo& info, fdds::TypeSupport& ts)>;
  /// Wait up to `timeout_s` for data (or wake()), then hand every sample
  /// taken from every reader to `fn`.
  void poll(double timeout_s, const SampleFn& fn);
  void wake();

  std::vector<PeerInfo> peers() const;
  std::vector<EndpointInfo> endpoints() const;
  std::string own_guid_prefix() const { return own_prefix_; }

  void on_participant_discovery(fdds::DomainParticipant*,
                                eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override;
  void on_subscriber_discovery(fdds::DomainParticipant*, eprosima::fastrtps::rtps::ReaderDiscoveryInfo&& info) override;
  void on_publisher_discovery(fdds::DomainParticipant*, eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override;

 private:
  struct Sub {
    dds::TopicKind kind;
    fdds::TypeSupport ts;
    fdds::DataReader* reader = nullptr;
    void* sample = nullptr;
  };
  fdds::DomainParticipant* participant_ = nullptr;
  fdds::Subscriber* subscriber_ = nullptr;
  fdds::Subscriber* any_partition_ = nullptr;  // partition "*": partitioned topics
  std::vector<Sub> subs_;
  fdds::WaitSet waitset_;
  fdds::GuardCondition guard_;
  std::string own_prefix_;
  mutable std::mutex mu_;
  std::map<std::string, PeerInfo> peers_;          // guid prefix -> peer
  std::map<std::string, EndpointInfo> endpoints_;  // guid -> endpoint
};

}  // namespace roundup::tools
