// The Fast DDS layer every roundup process shares: one participant with a
// short lease (loss of a peer is seen in about 1-2 s, docs/design.md
// "Start-up, loss and rejoin"), the topics with their QoS (topics.hpp),
// typed writers and readers, a WaitSet with a shutdown guard condition, and
// peer-discovery callbacks. Each process core stays free of DDS; its node
// converts with roundup/dds/convert.hpp.
#pragma once

#include <atomic>
#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include <fastdds/dds/core/condition/GuardCondition.hpp>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/ContentFilteredTopic.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/rtps/common/GuidPrefix_t.hpp>

#include "roundup/dds/participant.hpp"
#include "roundup/dds/topics.hpp"

namespace roundup::dds {

namespace fdds = eprosima::fastdds::dds;

/// Who wrote a sample (Node::check_source).
enum class SourceCheck {
  Ok,         ///< the first live participant with the expected name
  Duplicate,  ///< a second live participant with the expected name
  Foreign,    ///< a participant with another name (or an unknown one)
};

/// One discovered or lost peer process, from its participant name
/// ("roundup-agent-3", "roundup-world", ...).
struct PeerEvent {
  enum Kind { Discovered, Removed, Dropped } kind;
  std::string name;
};

/// Owns a DomainParticipant and everything in it.
class Node : public fdds::DomainParticipantListener {
 public:
  explicit Node(const NodeOptions& opt);
  ~Node() override;
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;

  /// A writer for topic k with the topic's QoS (created once; cached).
  fdds::DataWriter* writer(TopicKind k);
  /// A writer for topic k in the partition of one UAV ("uav_<id>"): it
  /// reaches only that UAV's reader(k, id) and readers of every partition
  /// ("*", the tools). Used for the sensor frames, see reader().
  fdds::DataWriter* writer(TopicKind k, int partition_id);
  /// A reader for topic k; `filter_id >= 0` makes it a content-filtered
  /// reader of that uav_id only ("uav_id = %0"), and on a partitioned()
  /// topic also a reader of partition uav_partition(id) only: the writer
  /// sends each sample to its one reader instead of a GAP to every other
  /// (writer-side content filtering in Fast DDS 2.9 does). Its status
  /// condition is attached to the node's WaitSet (data available).
  fdds::DataReader* reader(TopicKind k, int filter_id = -1);

  /// Whether new data on `r` wakes wait() (default: yes). Readers whose
  /// samples are only needed together with another reader's can stay quiet,
  /// which saves a context switch per sample on the tick path.
  void set_wakeup(fdds::DataReader* r, bool wake);

  /// Block until a reader has data, wake() is called, or `timeout` passes.
  void wait(std::chrono::duration<double> timeout);
  /// Wake wait() from any thread or a signal-safe context.
  void wake();

  /// Peer events collected by the discovery callback since the last call.
  std::vector<PeerEvent> take_peer_events();
  /// Participant names currently known (alive), for diagnostics.
  std::vector<std::string> peers() const;

  /// Whether a sample's writer (SampleInfo::publication_handle) belongs to
  /// the participant named `expected` ("roundup-agent-3", ...) that was
  /// discovered first among the live ones with that name. A restarted
  /// process takes over once the old one's lease has expired.
  SourceCheck check_source(const fdds::InstanceHandle_t& publication, const std::string& expected) const;
  /// The participant name of a sample's writer ("?" if unknown), for logs.
  std::string source_name(const fdds::InstanceHandle_t& publication) const;

  /// Leave the domain: delete every entity and the participant (its
  /// shared-memory segment goes with it). Every reader and writer pointer of
  /// this node is invalid afterwards; wake() stays safe. The destructor
  /// calls it.
  void close();

  fdds::DomainParticipant* participant() { return participant_; }
  const NodeOptions& options() const { return opt_; }

  /// Samples written and received through this node (for summary.json).
  uint64_t samples_written() const { return written_; }
  void count_written(uint64_t n = 1) { written_ += n; }

  void on_participant_discovery(fdds::DomainParticipant* p,
                                eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override;

 private:
  fdds::Topic* topic(TopicKind k);

  NodeOptions opt_;
  fdds::DomainParticipant* participant_ = nullptr;
  fdds::Publisher* publisher_ = nullptr;
  fdds::Subscriber* subscriber_ = nullptr;
  std::map<TopicKind, fdds::Topic*> topics_;
  std::map<TopicKind, fdds::DataWriter*> writers_;
  std::map<std::pair<TopicKind, int>, fdds::DataWriter*> partition_writers_;
  std::map<int, fdds::Publisher*> partition_publishers_;
  std::map<int, fdds::Subscriber*> partition_subscribers_;
  std::vector<fdds::DataReader*> readers_;
  fdds::WaitSet waitset_;
  fdds::GuardCondition guard_;
  mutable std::mutex peers_mu_;
  std::vector<PeerEvent> peer_events_;
  std::map<std::string, int> peers_;  // name -> count of live participants with it
  using Prefix = eprosima::fastrtps::rtps::GuidPrefix_t;
  std::map<Prefix, std::string> name_of_;               // live participant -> its name
  std::map<std::string, std::vector<Prefix>> by_name_;  // name -> participants, in discovery order
  std::set<Prefix> dropped_;                            // of those, the ones whose lease expired
  std::atomic<uint64_t> written_{0};
};

/// What every process application holds: its node and a stop flag.
/// stop() is thread-safe and wakes the node's wait.
class NodeApp {
 public:
  virtual ~NodeApp() = default;
  void stop() {
    stop_.store(true);
    node_->wake();
  }

 protected:
  /// Creates the participant; throws if it cannot be created.
  NodeApp(int domain, const std::string& participant) {
    NodeOptions no;
    no.domain = domain;
    no.name = participant;
    node_ = std::make_unique<Node>(no);
  }
  std::atomic<bool> stop_{false};
  std::unique_ptr<Node> node_;
};

/// Take every available sample of type T from `r` into `out`; returns the
/// number taken. Samples without valid data (disposals) are skipped.
template <class T>
std::size_t take_all(fdds::DataReader* r, std::vector<T>& out) {
  std::size_t n = 0;
  T sample;
  fdds::SampleInfo info;
  while (r->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
    if (info.valid_data) {
      out.push_back(sample);
      ++n;
    }
  }
  return n;
}

/// take_all, plus each sample's writer (SampleInfo::publication_handle).
template <class T>
std::size_t take_all(fdds::DataReader* r, std::vector<T>& out, std::vector<fdds::InstanceHandle_t>& from) {
  std::size_t n = 0;
  T sample;
  fdds::SampleInfo info;
  while (r->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
    if (info.valid_data) {
      out.push_back(sample);
      from.push_back(info.publication_handle);
      ++n;
    }
  }
  return n;
}

/// Number of remote + local endpoints matched with a writer / reader.
int matched(fdds::DataWriter* w);
int matched(fdds::DataReader* r);

}  // namespace roundup::dds
