#include "tap.hpp"

#include <algorithm>
#include <cstdio>

#include <sstream>
#include <stdexcept>

#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastdds/rtps/common/SerializedPayload.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>

#include "roundupTypeObject.h"

namespace roundup::tools {

using eprosima::fastrtps::rtps::ParticipantDiscoveryInfo;
using eprosima::fastrtps::rtps::ReaderDiscoveryInfo;
using eprosima::fastrtps::rtps::WriterDiscoveryInfo;

namespace {

template <class T>
std::string str(const T& v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

std::string vendor_name(const eprosima::fastrtps::rtps::VendorId_t& v) {
  const int id = (v[0] << 8) | v[1];
  switch (id) {
    case 0x010f:
      return "eProsima";
    case 0x0110:
      return "Eclipse Cyclone DDS";
    case 0x0101:
      return "RTI Connext";
    case 0x0102:
      return "OpenSplice";
    case 0x0103:
      return "OpenDDS";
    default: {
      char buf[16];
      std::snprintf(buf, sizeof buf, "vendor %02x.%02x", v[0], v[1]);
      return buf;
    }
  }
}

double seconds(const eprosima::fastrtps::Duration_t& d) {
  if (d == eprosima::fastrtps::c_TimeInfinite) return 0;
  return d.seconds + d.nanosec * 1e-9;
}

}  // namespace

std::vector<uint8_t> serialize(fdds::TypeSupport& ts, const void* sample) {
  void* p = const_cast<void*>(sample);
  const uint32_t size = ts->getSerializedSizeProvider(p)();
  eprosima::fastrtps::rtps::SerializedPayload_t payload(size);
  if (!ts->serialize(p, &payload)) throw std::runtime_error("cannot serialize a sample of " + ts.get_type_name());
  return std::vector<uint8_t>(payload.data, payload.data + payload.length);
}

bool deserialize(fdds::TypeSupport& ts, const std::vector<uint8_t>& cdr, void* sample) {
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<uint32_t>(cdr.size()));
  std::copy(cdr.begin(), cdr.end(), payload.data);
  payload.length = static_cast<uint32_t>(cdr.size());
  return ts->deserialize(&payload, sample);
}

Tap::Tap(int domain, const std::string& name) {
  // The type objects first, as every roundup process does (dds/src/node.cpp):
  // discovery of a remote endpoint looks its type up in this factory, and
  // without ours Fast DDS 2.9.1 crashes building a dynamic type of them.
  registerroundupTypes();
  dds::NodeOptions no;
  no.domain = domain;
  no.name = name;
  fdds::DomainParticipantQos pqos = dds::participant_qos(no);
  // With a discovery server (the profile's CLIENT, or ROS_DISCOVERY_SERVER)
  // a client learns only the participants it shares topics with; a tool
  // must see all of them, so it is a SUPER_CLIENT of the same servers.
  auto& disc = pqos.wire_protocol().builtin.discovery_config;
  using eprosima::fastrtps::rtps::DiscoveryProtocol_t;
  if (disc.discoveryProtocol == DiscoveryProtocol_t::SIMPLE &&
      !eprosima::fastdds::rtps::ros_discovery_server_env().empty()) {
    if (!eprosima::fastdds::rtps::load_environment_server_info(disc.m_DiscoveryServers))
      throw std::invalid_argument("ROS_DISCOVERY_SERVER='" + eprosima::fastdds::rtps::ros_discovery_server_env() +
                                  "' is not a list of IPv4:PORT");
    disc.discoveryProtocol = DiscoveryProtocol_t::SUPER_CLIENT;
  } else if (disc.discoveryProtocol == DiscoveryProtocol_t::CLIENT) {
    disc.discoveryProtocol = DiscoveryProtocol_t::SUPER_CLIENT;
  }
  // Discovery callbacks only: no data status goes to the listener.
  participant_ =
      fdds::DomainParticipantFactory::get_instance()->create_participant(domain, pqos, this, fdds::StatusMask::none());
  if (!participant_) throw std::runtime_error("cannot create a DDS participant on domain " + std::to_string(domain));
  own_prefix_ = str(participant_->guid().guidPrefix);
  subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  if (!subscriber_) {
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
    throw std::runtime_error("cannot create a DDS subscriber");
  }
  waitset_.attach_condition(guard_);
}

Tap::~Tap() {
  for (auto& s : subs_) {
    waitset_.detach_condition(s.reader->get_statuscondition());
    s.ts.delete_data(s.sample);
  }
  waitset_.detach_condition(guard_);
  participant_->set_listener(nullptr);
  participant_->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

void Tap::subscribe(dds::TopicKind k, int depth) {
  const dds::TopicInfo info = dds::topic_info(k);
  Sub s{k, dds::make_type_support(k)};
  if (s.ts.register_type(participant_) != ReturnCode_t::RETCODE_OK)
    throw std::runtime_error(std::string("cannot register the type of ") + info.name);
  fdds::Topic* topic = participant_->create_topic(info.name, s.ts.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  if (!topic) throw std::runtime_error(std::string("cannot create topic ") + info.name);
  fdds::DataReaderQos q = fdds::DATAREADER_QOS_DEFAULT;
  q.reliability().kind = info.reliable ? fdds::RELIABLE_RELIABILITY_QOS : fdds::BEST_EFFORT_RELIABILITY_QOS;
  q.durability().kind = info.transient_local ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS : fdds::VOLATILE_DURABILITY_QOS;
  const int instances = info.keyed ? 256 : 1;
  if (info.keep_all || depth <= 0) {
    const int n = depth <= 0 ? 1000000 : 200000;
    q.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
    q.resource_limits().max_samples = n;
    q.resource_limits().max_instances = instances;
    q.resource_limits().max_samples_per_instance = n / instances;  // Fast DDS: max_samples >= their product
  } else {
    q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
    q.history().depth = depth;
    q.resource_limits().max_instances = instances;
    q.resource_limits().max_samples_per_instance = depth;
    q.resource_limits().max_samples = instances * depth;
  }
  q.resource_limits().allocated_samples = 64;
  q.endpoint().history_memory_policy = eprosima::fastrtps::rtps::DYNAMIC_REUSABLE_MEMORY_MODE;
  q.data_sharing().off();
  // Samples of a partitioned topic (the sensor frames) are in one
  // partition per UAV: read them all.
  fdds::Subscriber* sub = subscriber_;
  if (dds::partitioned(k)) {
    if (!any_partition_) {
      fdds::SubscriberQos sq = fdds::SUBSCRIBER_QOS_DEFAULT;
      sq.partition().push_back("*");
      any_partition_ = participant_->create_subscriber(sq);
      if (!any_partition_) throw std::runtime_error("cannot create a DDS subscriber of every partition");
    }
    sub = any_partition_;
  }
  s.reader = sub->create_datareader(topic, q);
  if (!s.reader) throw std::runtime_error(std::string("cannot create a reader on ") + info.name);
  s.reader->get_statuscondition().set_enabled_statuses(fdds::StatusMask::data_available());
  waitset_.attach_condition(s.reader->get_statuscondition());
  s.sample = s.ts.create_data();
  subs_.push_back(s);
}

void Tap::poll(double timeout_s, const SampleFn& fn) {
  fdds::ConditionSeq active;
  const double t = std::max(0.0, timeout_s);
  waitset_.wait(active, eprosima::fastrtps::Duration_t(static_cast<int32_t>(t),
                                                       static_cast<uint32_t>((t - static_cast<int32_t>(t)) * 1e9)));
  guard_.set_trigger_value(false);
  for (auto& s : subs_) {
    fdds::SampleInfo info;
    while (s.reader->take_next_sample(s.sample, &info) == ReturnCode_t::RETCODE_OK)
      if (info.valid_data) fn(s.kind, s.sample, info, s.ts);
  }
}

void Tap::wake() { guard_.set_trigger_value(true); }

std::vector<PeerInfo> Tap::peers() const {
  std::lock_guard<std::mutex> lk(mu_);
  std::vector<PeerInfo> out;
  for (const auto& [k, p] : peers_) out.push_back(p);
  return out;
}

std::vector<EndpointInfo> Tap::endpoints() const {
  std::lock_guard<std::mutex> lk(mu_);
  std::vector<EndpointInfo> out;
  for (const auto& [k, e] : endpoints_) out.push_back(e);
  return out;
}

void Tap::on_participant_discovery(fdds::DomainParticipant*, ParticipantDiscoveryInfo&& info) {
  const std::string prefix = str(info.info.m_guid.guidPrefix);
  std::lock_guard<std::mutex> lk(mu_);
  switch (info.status) {
    case ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT:
    case ParticipantDiscoveryInfo::CHANGED_QOS_PARTICIPANT: {
      PeerInfo p;
      p.guid_prefix = prefix;
      p.name = info.info.m_participantName.to_string();
      if (!dds::parse_participant_name(p.name, p.role, p.id)) {
        p.role.clear();
        p.id = -1;
      }
      p.vendor = vendor_name(info.info.m_VendorId);
      peers_[prefix] = p;
      break;
    }
    default:  // REMOVED, DROPPED, IGNORED
      peers_.erase(prefix);
      for (auto it = endpoints_.begin(); it != endpoints_.end();)
        it = it->second.participant == prefix ? endpoints_.erase(it) : std::next(it);
      break;
  }
}

namespace {

/// What --list shows of a discovered reader or writer (ReaderProxyData and
/// WriterProxyData have the same accessors for it).
template <class ProxyData>
EndpointInfo endpoint_info(const ProxyData& d, bool writer) {
  EndpointInfo e;
  e.guid = str(d.guid());
  e.participant = str(d.guid().guidPrefix);
  e.writer = writer;
  e.topic = d.topicName().to_string();
  e.type = d.typeName().to_string();
  e.reliable = d.m_qos.m_reliability.kind == fdds::RELIABLE_RELIABILITY_QOS;
  e.transient_local = d.m_qos.m_durability.kind != fdds::VOLATILE_DURABILITY_QOS;
  e.deadline_s = seconds(d.m_qos.m_deadline.period);
  return e;
}

}  // namespace

void Tap::on_subscriber_discovery(fdds::DomainParticipant*, ReaderDiscoveryInfo&& info) {
  const std::string guid = str(info.info.guid());
  std::lock_guard<std::mutex> lk(mu_);
  if (info.status == ReaderDiscoveryInfo::REMOVED_READER)
    endpoints_.erase(guid);
  else
    endpoints_[guid] = endpoint_info(info.info, false);
}

void Tap::on_publisher_discovery(fdds::DomainParticipant*, WriterDiscoveryInfo&& info) {
  const std::string guid = str(info.info.guid());
  std::lock_guard<std::mutex> lk(mu_);
  if (info.status == WriterDiscoveryInfo::REMOVED_WRITER)
    endpoints_.erase(guid);
  else
    endpoints_[guid] = endpoint_info(info.info, true);
}

}  // namespace roundup::tools
