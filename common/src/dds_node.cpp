#include "roundup/common/dds_node.hpp"

#include <algorithm>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

#include <fastdds/dds/core/condition/StatusCondition.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/IContentFilter.hpp>
#include <fastdds/dds/topic/IContentFilterFactory.hpp>
#include <fastdds/rtps/common/InstanceHandle.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>

#include <spdlog/spdlog.h>

#include "roundup/common/fastdds_fixes.hpp"

#include "roundupPubSubTypes.h"
#include "roundupTypeObject.h"

namespace roundup::dds {

using eprosima::fastrtps::Duration_t;
using eprosima::fastrtps::rtps::ParticipantDiscoveryInfo;

const char* topic_name(TopicKind k) {
  switch (k) {
    case TopicKind::Scenario: return "roundup/scenario";
    case TopicKind::Clock: return "roundup/clock";
    case TopicKind::Sensor: return "roundup/sensor";
    case TopicKind::Command: return "roundup/command";
    case TopicKind::State: return "roundup/state";
    case TopicKind::Perception: return "roundup/perception";
    case TopicKind::Claim: return "roundup/claim";
    case TopicKind::Bid: return "roundup/bid";
    case TopicKind::Event: return "roundup/event";
    case TopicKind::Status: return "roundup/status";
  }
  return "roundup/unknown";
}

const std::vector<TopicKind>& all_topics() {
  static const std::vector<TopicKind> all = {
      TopicKind::Scenario, TopicKind::Clock,      TopicKind::Sensor,
      TopicKind::Command,  TopicKind::State,      TopicKind::Perception,
      TopicKind::Claim,    TopicKind::Bid,        TopicKind::Event,
      TopicKind::Status};
  return all;
}

namespace {

Duration_t to_duration(double s) {
  const auto sec = static_cast<int32_t>(s);
  return Duration_t(sec, static_cast<uint32_t>((s - sec) * 1e9));
}

}  // namespace

fdds::TypeSupport make_type_support(TopicKind k) {
  using namespace roundup::msg;
  switch (k) {
    case TopicKind::Scenario: return fdds::TypeSupport(new ScenarioPubSubType());
    case TopicKind::Clock: return fdds::TypeSupport(new ClockPubSubType());
    case TopicKind::Sensor: return fdds::TypeSupport(new SensorFramePubSubType());
    case TopicKind::Command: return fdds::TypeSupport(new CommandPubSubType());
    case TopicKind::State: {
      // roundup/state is for observers, other DDS implementations included:
      // Cyclone DDS 0.10 rejects the TYPE_INFORMATION parameter Fast DDS
      // 2.9.1 puts in its endpoint announcements as malformed and ignores
      // the endpoint, so this topic's endpoints match by type name only
      // (docs/operations.md "Interoperability").
      auto* t = new StatePubSubType();
      t->auto_fill_type_information(false);
      t->auto_fill_type_object(false);
      return fdds::TypeSupport(t);
    }
    case TopicKind::Perception: return fdds::TypeSupport(new PerceptionPubSubType());
    case TopicKind::Claim: return fdds::TypeSupport(new ClaimPubSubType());
    case TopicKind::Bid: return fdds::TypeSupport(new BidPubSubType());
    case TopicKind::Event: return fdds::TypeSupport(new EventPubSubType());
    case TopicKind::Status: return fdds::TypeSupport(new StatusPubSubType());
  }
  throw std::logic_error("unknown topic kind");
}

namespace {

bool keyed(TopicKind k) {
  return k == TopicKind::Sensor || k == TopicKind::Command || k == TopicKind::State ||
         k == TopicKind::Perception || k == TopicKind::Claim || k == TopicKind::Bid;
}

// DESIGN.md "Topics": reliability, durability and history of each topic.
// Keyed topics size max_instances from the roster (Fast DDS defaults to 10
// instances per reader, which silently drops the 11th UAV).
struct TopicQos {
  bool reliable = true;
  bool transient_local = false;
  bool keep_all = false;
  int depth = 1;         // writer side, per instance
  int reader_depth = 1;  // reader side, per instance
  bool periodic = false; // one sample per UAV per tick
  bool deadline = false; // Deadline QoS of kPeriodicDeadline
};

// Deadline of the periodic topics (DESIGN.md: loss of a peer is seen with a
// short participant lease plus Deadline QoS). Wall-clock seconds: one tick is
// milliseconds in lockstep and dt in realtime, so a UAV silent for this long
// is gone either way; the world counts missed deadlines per UAV.
//
// Only on `command`, the one periodic topic whose deadline status anybody
// reads (the world's count of missed commands per UAV). Fast DDS 2.9.1
// re-arms an instance's deadline timer on every sample written and taken,
// each re-arm waking the participant's event thread: on sensor,
// perception, claim and bid too, nobody read it, and it cost 17 % of all
// context switches of a run (docs/benchmarks.md, 2026-12-15).
constexpr double kPeriodicDeadline = 2.0;

TopicQos topic_qos(TopicKind k) {
  TopicQos q;
  switch (k) {
    case TopicKind::Scenario:
    case TopicKind::Status: q.transient_local = true; break;
    case TopicKind::Event:
      q.transient_local = true;
      q.keep_all = true;
      break;
    case TopicKind::State:
      q.reliable = false;
      break;
    case TopicKind::Sensor:
    case TopicKind::Command:
      q.periodic = true;
      q.deadline = k == TopicKind::Command;
      // Readers keep 8 per UAV: a reader's history is per instance, not per
      // writer, so a misbehaving participant writing the same uav_id would
      // otherwise push the genuine sample out before the edge check sees
      // it (docs/design-notes.md "Bad samples").
      q.reader_depth = 8;
      break;
    case TopicKind::Perception:
    case TopicKind::Claim:
      // Writers keep the last sample per UAV as designed. Readers keep
      // more: in lockstep a peer may publish tick k+1 before this reader has
      // taken tick k, and the decision of tick k+1 needs exactly tick k;
      // and forged samples of the same uav_id must not push it out.
      q.reader_depth = 16;
      q.periodic = true;
      break;
    case TopicKind::Bid:
      // As main has it (the auction's rounds rely on it; not yet hardened
      // against forged bids, see docs/design-notes.md "Bad samples").
      q.reader_depth = 4;
      q.periodic = true;
      break;
    case TopicKind::Clock:
      q.reader_depth = 8;  // one instance: forged clocks must not push the world's out
      break;
    default: break;
  }
  return q;
}

template <class Q>
void apply_common(Q& qos, const TopicQos& q, int max_uavs, bool key, int depth) {
  qos.reliability().kind = q.reliable ? fdds::RELIABLE_RELIABILITY_QOS : fdds::BEST_EFFORT_RELIABILITY_QOS;
  qos.durability().kind = q.transient_local ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS : fdds::VOLATILE_DURABILITY_QOS;
  if (q.keep_all) {
    qos.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
    qos.resource_limits().max_samples = 200000;
    qos.resource_limits().max_instances = 1;
    qos.resource_limits().max_samples_per_instance = 200000;
    qos.resource_limits().allocated_samples = 64;
  } else {
    qos.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
    qos.history().depth = depth;
    const int instances = key ? max_uavs : 1;
    qos.resource_limits().max_instances = instances;
    qos.resource_limits().max_samples_per_instance = depth;
    qos.resource_limits().max_samples = instances * depth;
    qos.resource_limits().allocated_samples = std::min(instances * depth, 64);
  }
  // Samples vary a lot in size (sensor frames, the scenario text): allocate
  // payloads on demand instead of preallocating the type's maximum size.
  qos.endpoint().history_memory_policy = eprosima::fastrtps::rtps::DYNAMIC_REUSABLE_MEMORY_MODE;
  qos.data_sharing().off();
  if (q.deadline) qos.deadline().period = to_duration(kPeriodicDeadline);
}

// The content filter of the sensor readers: "uav_id = %0". Fast DDS's
// default SQL filter deserializes every sample into DynamicData for every
// reader, which cost ~100 ms per tick for 12 readers of sensor frames; all
// our keyed types start with `@key uint16 uav_id`, so this filter reads
// those two bytes of the serialized payload. Every roundup participant
// registers it, so filtering happens on the writer side.
constexpr const char* kUavIdFilter = "ROUNDUP_UAV_ID";

class UavIdFilter final : public fdds::IContentFilter {
 public:
  explicit UavIdFilter(uint16_t id) : id_(id) {}
  void set(uint16_t id) { id_ = id; }
  bool evaluate(const SerializedPayload& payload, const FilterSampleInfo&, const GUID_t&) const override {
    if (payload.length < 6) return true;
    const uint8_t kind = payload.data[1];  // representation identifier, low byte
    std::size_t offset = 4;                // XCDR1 / PLAIN_CDR2: first member right after the header
    if (kind == 0x08 || kind == 0x09) offset = 8;  // DELIMIT_CDR2: a 4-byte DHEADER first
    else if (kind > 0x09) return true;              // unknown representation: let it through
    if (payload.length < offset + 2) return true;
    const bool little = (kind & 1) != 0;
    const uint16_t v = little ? static_cast<uint16_t>(payload.data[offset] | (payload.data[offset + 1] << 8))
                              : static_cast<uint16_t>((payload.data[offset] << 8) | payload.data[offset + 1]);
    return v == id_;
  }

 private:
  uint16_t id_;
};

class UavIdFilterFactory : public fdds::IContentFilterFactory {
 public:
  ReturnCode_t create_content_filter(const char*, const char*, const fdds::TopicDataType*,
                                     const char* expression, const ParameterSeq& params,
                                     fdds::IContentFilter*& instance) override {
    if (params.length() != 1) return ReturnCode_t::RETCODE_BAD_PARAMETER;
    unsigned long id = 0;
    try {
      id = std::stoul(std::string(params[0]));
    } catch (...) {
      return ReturnCode_t::RETCODE_BAD_PARAMETER;
    }
    if (id > 0xFFFF) return ReturnCode_t::RETCODE_BAD_PARAMETER;
    if (expression == nullptr && instance != nullptr) {  // parameters update
      static_cast<UavIdFilter*>(instance)->set(static_cast<uint16_t>(id));
      return ReturnCode_t::RETCODE_OK;
    }
    instance = new UavIdFilter(static_cast<uint16_t>(id));
    return ReturnCode_t::RETCODE_OK;
  }
  ReturnCode_t delete_content_filter(const char*, fdds::IContentFilter* instance) override {
    delete static_cast<UavIdFilter*>(instance);
    return ReturnCode_t::RETCODE_OK;
  }
};

UavIdFilterFactory& uav_id_filter_factory() {
  static UavIdFilterFactory f;
  return f;
}

}  // namespace

namespace {

std::atomic<bool> g_udp_only{false};  // use_udp_only()

// The builtin transports (shared memory + UDPv4), with a larger shared-
// memory segment. A killed peer's port never releases the buffers queued to
// it (up to its 512-message queue); with the default 512 KB segment those
// fill a sender's whole segment within ~0.1 s of lockstep traffic and every
// process writing to the dead peer stalls until Fast DDS drops the port
// (docs/design-notes.md "Failures and recovery"). 2 MB holds a full queue
// of the largest samples sent to one peer (sensor frames, ~1.5 KB, one per
// tick since they are partitioned per UAV); Fast DDS touches the whole
// segment, so it counts in every process's resident memory (4 MB put the
// world at 31.7 MB, over the 30 MB bar). ROUNDUP_DDS_TRANSPORT=udp (roundup-launch --transport udp): UDPv4
// only. Only when the QoS still has the builtin transports: transports set
// otherwise (an XML profile, say) are left alone; so does use_udp_only().
void apply_transports(fdds::DomainParticipantQos& pqos, const NodeOptions& opt) {
  if (!pqos.transport().use_builtin_transports || !pqos.transport().user_transports.empty()) return;
  pqos.transport().use_builtin_transports = false;
  const char* transport = std::getenv("ROUNDUP_DDS_TRANSPORT");
  if (!g_udp_only.load() && (!transport || std::string(transport) != "udp")) {
    auto shm = std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>();
    shm->segment_size(opt.shm_segment_bytes);
    pqos.transport().user_transports.push_back(shm);
  }
  pqos.transport().user_transports.push_back(std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>());
}

}  // namespace


TopicInfo topic_info(TopicKind k) {
  const TopicQos q = topic_qos(k);
  TopicInfo t{topic_name(k), make_type_support(k).get_type_name(), keyed(k), q.reliable, q.transient_local,
              q.keep_all, q.depth, q.reader_depth, q.deadline ? kPeriodicDeadline : 0.0};
  return t;
}

bool topic_kind_from_name(const std::string& name, TopicKind& k) {
  for (TopicKind t : all_topics()) {
    const std::string full = topic_name(t);
    if (name == full || "roundup/" + name == full) {
      k = t;
      return true;
    }
  }
  return false;
}

void use_udp_only() { g_udp_only.store(true); }

fdds::DomainParticipantQos participant_qos(const NodeOptions& opt) {
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  // An explicit load of the profile file, so that a bad file is an error
  // naming it rather than a log line and the built-in defaults.
  if (const char* file = std::getenv("FASTRTPS_DEFAULT_PROFILES_FILE"); file && *file) {
    if (factory->load_XML_profiles_file(file) != ReturnCode_t::RETCODE_OK)
      throw std::invalid_argument(std::string("cannot load the Fast DDS XML profile '") + file +
                               "' (FASTRTPS_DEFAULT_PROFILES_FILE / --profile)");
  }
  // Loads the default files once and takes the default participant profile
  // into the factory's default QoS (an explicit load alone does not, 2.9.1).
  factory->load_profiles();
  fdds::DomainParticipantQos pqos;
  factory->get_default_participant_qos(pqos);
  spdlog::debug("participant QoS: builtin transports {}, {} user transports, discovery protocol {}",
                pqos.transport().use_builtin_transports, pqos.transport().user_transports.size(),
                static_cast<int>(pqos.wire_protocol().builtin.discovery_config.discoveryProtocol));
  pqos.name(opt.name);
  auto& disc = pqos.wire_protocol().builtin.discovery_config;
  // Short lease so that a killed peer is dropped in ~lease_s (DESIGN.md).
  disc.leaseDuration = to_duration(opt.lease_s);
  disc.leaseDuration_announcementperiod = to_duration(opt.lease_s / 3.0);
  disc.initial_announcements.count = 10;
  disc.initial_announcements.period = to_duration(0.05);
  apply_transports(pqos, opt);
  return pqos;
}

Node::Node(const NodeOptions& opt) : opt_(opt) {
  registerroundupTypes();
  warn_unless_lease_fix_active();
  const fdds::DomainParticipantQos pqos = participant_qos(opt);
  participant_ = fdds::DomainParticipantFactory::get_instance()->create_participant(
      opt.domain, pqos, this, fdds::StatusMask::none());
  if (!participant_)
    throw std::runtime_error("cannot create a DDS participant on domain " +
                             std::to_string(opt.domain));
  {
    std::ostringstream g;
    g << participant_->guid().guidPrefix;
    spdlog::debug("DDS participant {} on domain {}, GUID prefix {}", opt.name, opt.domain, g.str());
  }
  publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  if (!publisher_ || !subscriber_) {
    participant_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
    throw std::runtime_error("cannot create the DDS publisher/subscriber");
  }
  if (participant_->register_content_filter_factory(kUavIdFilter, &uav_id_filter_factory()) !=
      ReturnCode_t::RETCODE_OK) {
    participant_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
    throw std::runtime_error("cannot register the uav_id content filter");
  }
  waitset_.attach_condition(guard_);
}

Node::~Node() {
  close();
  waitset_.detach_condition(guard_);
}

void Node::close() {
  if (!participant_) return;
  for (auto* r : readers_) waitset_.detach_condition(r->get_statuscondition());  // no-op if not attached
  participant_->set_listener(nullptr);
  participant_->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  participant_ = nullptr;
  publisher_ = nullptr;
  subscriber_ = nullptr;
  topics_.clear();
  writers_.clear();
  partition_writers_.clear();
  partition_publishers_.clear();
  partition_subscribers_.clear();
  readers_.clear();
}

fdds::Topic* Node::topic(TopicKind k) {
  auto it = topics_.find(k);
  if (it != topics_.end()) return it->second;
  fdds::TypeSupport ts = make_type_support(k);
  if (ts.register_type(participant_) != ReturnCode_t::RETCODE_OK)
    throw std::runtime_error(std::string("cannot register the type of ") + topic_name(k));
  fdds::Topic* t = participant_->create_topic(topic_name(k), ts.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  if (!t) throw std::runtime_error(std::string("cannot create topic ") + topic_name(k));
  topics_[k] = t;
  return t;
}

fdds::DataWriterQos Node::writer_qos(TopicKind k) const {
  const TopicQos q = topic_qos(k);
  fdds::DataWriterQos wqos = fdds::DATAWRITER_QOS_DEFAULT;
  apply_common(wqos, q, opt_.max_uavs, keyed(k), q.depth);
  wqos.publish_mode().kind = fdds::SYNCHRONOUS_PUBLISH_MODE;
  // A reliable writer announces what it has every 0.2 s (Fast DDS default:
  // 3 s), so a sample lost on the network is repaired within a fraction of
  // a second instead of seconds: on a lossy link (the netns test, 5 % loss)
  // the last clock of a run otherwise missed the world's 2 s wait for its
  // acknowledgement and the UAV processes saw the world vanish (exit 4).
  wqos.reliable_writer_qos().times.heartbeatPeriod = to_duration(0.2);
  if (q.periodic && q.reliable) {
    // The periodic topics carry one sample per UAV per tick, each replaced
    // by the next: no positive ACKNACK per sample and no heartbeat
    // piggybacked on each DATA (which made every reader answer with one).
    // Reliability stays: the periodic heartbeat (0.2 s) lets a reader
    // that missed a sample NACK it, and the writer resends it. This halves
    // the messages on the tick path (docs/benchmarks.md: 200 -> ~290
    // lockstep ticks/s). Readers disable positive ACKs too (readers
    // without it, such as other vendors' tools, still match).
    //
    // The keep duration (after which an unacknowledged sample counts as
    // acknowledged) is 5 s, not 1 s: Fast DDS 2.9.1 asserts
    // (StatefulWriter::unsent_change_added_to_history, `interval.count() >=
    // 0`; Debian builds keep asserts) that a write returns within the keep
    // duration of its source timestamp, and a write to a just-killed peer's
    // shared-memory port can wait out the port health check, 1 s by default
    // per dead port: with 1 s, agents aborted in about one kill-world fault
    // test in 20 (docs/design-notes.md "Fast DDS").
    wqos.reliable_writer_qos().disable_positive_acks.enabled = true;
    wqos.reliable_writer_qos().disable_positive_acks.duration = to_duration(5.0);
    wqos.reliable_writer_qos().disable_heartbeat_piggyback = true;
    // Transient-local writers (readers stay volatile, so nothing changes on
    // the wire: a volatile reader gets no history). Fast DDS 2.9.1 with
    // positive ACKs disabled reads the sample it has just written after
    // delivering it (StatefulWriter::unsent_change_added_to_history, to arm
    // the keep-duration timer). When every matched reader acknowledges the
    // sample during that delivery (a reader in the same participant, which
    // gets it intraprocess; a best-effort reader; or one that filters it
    // out), a volatile writer has already removed it from its history and
    // returned it to the pool, which zeroes its source timestamp, and the
    // assert `interval.count() >= 0` aborts the process. An agent reads its
    // own perception writer: it aborted on its first write when it was the
    // only mission UAV (a one-pursuer scenario) or the last one left, as at
    // the end of a lossy run when its peers had left first (the netns
    // test, about one run in ten at 20 % loss). A transient-local writer
    // keeps acknowledged samples until the next one replaces them
    // (keep-last), so the sample is intact (docs/design-notes.md "Fast DDS").
    wqos.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
  }
  return wqos;
}

fdds::DataWriter* Node::writer(TopicKind k) {
  auto it = writers_.find(k);
  if (it != writers_.end()) return it->second;
  fdds::DataWriter* w = publisher_->create_datawriter(topic(k), writer_qos(k));
  if (!w) throw std::runtime_error(std::string("cannot create a writer on ") + topic_name(k));
  writers_[k] = w;
  return w;
}

std::string uav_partition(int id) { return "uav_" + std::to_string(id); }

bool partitioned(TopicKind k) { return k == TopicKind::Sensor; }

fdds::DataWriter* Node::writer(TopicKind k, int partition_id) {
  if (partition_id < 0) return writer(k);
  auto it = partition_writers_.find({k, partition_id});
  if (it != partition_writers_.end()) return it->second;
  fdds::Publisher*& pub = partition_publishers_[partition_id];
  if (!pub) {
    fdds::PublisherQos pq = fdds::PUBLISHER_QOS_DEFAULT;
    pq.partition().push_back(uav_partition(partition_id).c_str());
    pub = participant_->create_publisher(pq);
    if (!pub) throw std::runtime_error("cannot create the publisher of partition " + uav_partition(partition_id));
  }
  fdds::DataWriter* w = pub->create_datawriter(topic(k), writer_qos(k));
  if (!w) throw std::runtime_error(std::string("cannot create a writer on ") + topic_name(k));
  partition_writers_[{k, partition_id}] = w;
  return w;
}

fdds::DataReader* Node::reader(TopicKind k, int filter_id) {
  const TopicQos q = topic_qos(k);
  fdds::DataReaderQos rqos = fdds::DATAREADER_QOS_DEFAULT;
  apply_common(rqos, q, opt_.max_uavs, keyed(k), q.reader_depth);
  if (q.periodic && q.reliable) rqos.reliable_reader_qos().disable_positive_ACKs.enabled = true;  // see writer()
  fdds::TopicDescription* desc = topic(k);
  if (filter_id >= 0) {
    // DESIGN.md: a reader takes only its own id (content-filtered topic).
    const std::string name = std::string(topic_name(k)) + "/uav_" + std::to_string(filter_id);
    desc = participant_->create_contentfilteredtopic(name, topic(k), "uav_id = %0",
                                                     {std::to_string(filter_id)}, kUavIdFilter);
    if (!desc) throw std::runtime_error("cannot create content-filtered topic " + name);
  }
  fdds::Subscriber* sub = subscriber_;
  if (filter_id >= 0 && partitioned(k)) {
    fdds::Subscriber*& ps = partition_subscribers_[filter_id];
    if (!ps) {
      fdds::SubscriberQos sq = fdds::SUBSCRIBER_QOS_DEFAULT;
      sq.partition().push_back(uav_partition(filter_id).c_str());
      ps = participant_->create_subscriber(sq);
      if (!ps) throw std::runtime_error("cannot create the subscriber of partition " + uav_partition(filter_id));
    }
    sub = ps;
  }
  fdds::DataReader* r = sub->create_datareader(desc, rqos);
  if (!r) throw std::runtime_error(std::string("cannot create a reader on ") + topic_name(k));
  r->get_statuscondition().set_enabled_statuses(fdds::StatusMask::data_available());
  waitset_.attach_condition(r->get_statuscondition());
  readers_.push_back(r);
  return r;
}

void Node::set_wakeup(fdds::DataReader* r, bool wake) {
  if (wake)
    waitset_.attach_condition(r->get_statuscondition());
  else
    waitset_.detach_condition(r->get_statuscondition());
}

void Node::wait(std::chrono::duration<double> timeout) {
  fdds::ConditionSeq active;
  const double s = std::max(0.0, timeout.count());
  waitset_.wait(active, to_duration(s));
  guard_.set_trigger_value(false);
}

void Node::wake() { guard_.set_trigger_value(true); }

std::vector<PeerEvent> Node::take_peer_events() {
  std::lock_guard<std::mutex> lk(peers_mu_);
  std::vector<PeerEvent> out;
  out.swap(peer_events_);
  return out;
}

std::vector<std::string> Node::peers() const {
  std::lock_guard<std::mutex> lk(peers_mu_);
  std::vector<std::string> out;
  for (const auto& [name, n] : peers_)
    if (n > 0) out.push_back(name);
  return out;
}

void Node::on_participant_discovery(fdds::DomainParticipant*, ParticipantDiscoveryInfo&& info) {
  // Listener callbacks only copy data and notify (STYLE.md).
  PeerEvent ev{PeerEvent::Discovered, info.info.m_participantName.to_string()};
  {
    std::lock_guard<std::mutex> lk(peers_mu_);
    switch (info.status) {
      case ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT:
        ev.kind = PeerEvent::Discovered;
        peers_[ev.name]++;
        break;
      case ParticipantDiscoveryInfo::REMOVED_PARTICIPANT:
        ev.kind = PeerEvent::Removed;
        peers_[ev.name]--;
        break;
      case ParticipantDiscoveryInfo::DROPPED_PARTICIPANT:
        ev.kind = PeerEvent::Dropped;
        peers_[ev.name]--;
        break;
      default: return;
    }
    // Who owns a name (check_source): participants in discovery order. A
    // dropped one (lease expired) is kept, marked: it may only have stalled
    // and its data may keep coming; a removed one (clean exit) is forgotten.
    const Prefix prefix = info.info.m_guid.guidPrefix;
    auto& same = by_name_[ev.name];
    if (ev.kind == PeerEvent::Discovered) {
      if (!name_of_.count(prefix)) same.push_back(prefix);
      name_of_[prefix] = ev.name;
      dropped_.erase(prefix);
    } else if (ev.kind == PeerEvent::Dropped) {
      dropped_.insert(prefix);
    } else {
      name_of_.erase(prefix);
      dropped_.erase(prefix);
      same.erase(std::remove(same.begin(), same.end(), prefix), same.end());
    }
    peer_events_.push_back(ev);
  }
  wake();
}

SourceCheck Node::check_source(const fdds::InstanceHandle_t& publication, const std::string& expected) const {
  const Prefix prefix = eprosima::fastrtps::rtps::iHandle2GUID(publication).guidPrefix;
  if (prefix == participant_->guid().guidPrefix) return expected == opt_.name ? SourceCheck::Ok : SourceCheck::Foreign;
  std::lock_guard<std::mutex> lk(peers_mu_);
  const auto it = name_of_.find(prefix);
  if (it == name_of_.end() || it->second != expected) return SourceCheck::Foreign;
  // The owner: the first live participant with the name; if every one was
  // dropped, the newest (a stalled one whose data still comes).
  const auto same = by_name_.find(expected);
  if (same == by_name_.end() || same->second.empty()) return SourceCheck::Foreign;
  const auto live = std::find_if(same->second.begin(), same->second.end(),
                                 [&](const Prefix& q) { return !dropped_.count(q); });
  const Prefix owner = live != same->second.end() ? *live : same->second.back();
  return owner == prefix ? SourceCheck::Ok : SourceCheck::Duplicate;
}

std::string Node::source_name(const fdds::InstanceHandle_t& publication) const {
  const Prefix prefix = eprosima::fastrtps::rtps::iHandle2GUID(publication).guidPrefix;
  if (prefix == participant_->guid().guidPrefix) return opt_.name;
  std::lock_guard<std::mutex> lk(peers_mu_);
  const auto it = name_of_.find(prefix);
  std::ostringstream s;
  s << (it == name_of_.end() ? std::string("?") : it->second) << " [" << prefix << "]";
  return s.str();
}

int matched(fdds::DataWriter* w) {
  fdds::PublicationMatchedStatus st;
  w->get_publication_matched_status(st);
  return st.current_count;
}

int matched(fdds::DataReader* r) {
  fdds::SubscriptionMatchedStatus st;
  r->get_subscription_matched_status(st);
  return st.current_count;
}

std::string participant_name(const std::string& role, int id) {
  return id >= 0 ? "roundup-" + role + "-" + std::to_string(id) : "roundup-" + role;
}

bool parse_participant_name(const std::string& name, std::string& role, int& id) {
  const std::string prefix = "roundup-";
  if (name.rfind(prefix, 0) != 0) return false;
  const std::string rest = name.substr(prefix.size());
  const auto dash = rest.find('-');
  role = rest.substr(0, dash);
  id = -1;
  if (dash != std::string::npos) {
    try {
      id = std::stoi(rest.substr(dash + 1));
    } catch (...) {
      return false;
    }
  }
  return true;
}

}  // namespace roundup::dds
