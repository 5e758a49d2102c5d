#include "roundup/dds/topics.hpp"

#include <stdexcept>

#include "roundupPubSubTypes.h"
#include "topic_qos.hpp"

namespace roundup::dds {

const char* topic_name(TopicKind k) {
  switch (k) {
    case TopicKind::Scenario:
      return "roundup/scenario";
    case TopicKind::Clock:
      return "roundup/clock";
    case TopicKind::Sensor:
      return "roundup/sensor";
    case TopicKind::Command:
      return "roundup/command";
    case TopicKind::State:
      return "roundup/state";
    case TopicKind::Perception:
      return "roundup/perception";
    case TopicKind::Claim:
      return "roundup/claim";
    case TopicKind::Bid:
      return "roundup/bid";
    case TopicKind::Event:
      return "roundup/event";
    case TopicKind::Status:
      return "roundup/status";
  }
  return "roundup/unknown";
}

const std::vector<TopicKind>& all_topics() {
  static const std::vector<TopicKind> all = {
      TopicKind::Scenario,   TopicKind::Clock, TopicKind::Sensor, TopicKind::Command, TopicKind::State,
      TopicKind::Perception, TopicKind::Claim, TopicKind::Bid,    TopicKind::Event,   TopicKind::Status};
  return all;
}

namespace {

fdds::TopicDataType* make_type(TopicKind k) {
  using namespace roundup::msg;
  switch (k) {
    case TopicKind::Scenario:
      return new ScenarioPubSubType();
    case TopicKind::Clock:
      return new ClockPubSubType();
    case TopicKind::Sensor:
      return new SensorFramePubSubType();
    case TopicKind::Command:
      return new CommandPubSubType();
    case TopicKind::State:
      return new StatePubSubType();
    case TopicKind::Perception:
      return new PerceptionPubSubType();
    case TopicKind::Claim:
      return new ClaimPubSubType();
    case TopicKind::Bid:
      return new BidPubSubType();
    case TopicKind::Event:
      return new EventPubSubType();
    case TopicKind::Status:
      return new StatusPubSubType();
  }
  throw std::logic_error("unknown topic kind");
}

}  // namespace

fdds::TypeSupport make_type_support(TopicKind k) {
  // Endpoints match by type name, and their announcements carry neither
  // the type information nor the type object: those were two thirds of
  // each announcement (528 of 825 bytes), which every process sends to
  // every other for each of its endpoints and parses on receipt; and
  // Cyclone DDS 0.10 rejects Fast DDS 2.9.1's TYPE_INFORMATION as malformed
  // and ignores the endpoint (docs/operations.md "Interoperability").
  fdds::TopicDataType* t = make_type(k);
  t->auto_fill_type_information(false);
  t->auto_fill_type_object(false);
  return fdds::TypeSupport(t);
}

TopicInfo topic_info(TopicKind k) {
  const TopicQos q = topic_qos(k);
  TopicInfo t{topic_name(k),
              make_type_support(k).get_type_name(),
              keyed(k),
              q.reliable,
              q.transient_local,
              q.keep_all,
              q.depth,
              q.reader_depth,
              q.deadline ? kPeriodicDeadline : 0.0};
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

std::string uav_partition(int id) { return "uav_" + std::to_string(id); }

bool partitioned(TopicKind k) { return k == TopicKind::Sensor; }

}  // namespace roundup::dds
