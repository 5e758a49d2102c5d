// The roundup topics: their names, types and the QoS every endpoint of them
// uses (docs/design.md "Topics and QoS"), and the per-UAV partitions of the
// partitioned ones. For the node and for tools that make their own endpoints.
#pragma once

#include <string>
#include <vector>

#include <fastdds/dds/topic/TypeSupport.hpp>

namespace roundup::dds {

namespace fdds = eprosima::fastdds::dds;

/// The topics of docs/design.md "Topics and QoS".
enum class TopicKind { Scenario, Clock, Sensor, Command, State, Perception, Claim, Bid, Event, Status };

/// "roundup/scenario", ...
const char* topic_name(TopicKind k);
/// Every topic, in the order of docs/design.md "Topics and QoS".
const std::vector<TopicKind>& all_topics();

/// A topic's type name and the QoS every roundup endpoint of it uses.
struct TopicInfo {
  const char* name;       ///< "roundup/state"
  std::string type_name;  ///< registered type name, "roundup::msg::State"
  bool keyed;             ///< keyed by uav_id
  bool reliable;
  bool transient_local;
  bool keep_all;
  int depth;          ///< writer history depth per instance (keep-last)
  int reader_depth;   ///< reader history depth per instance (keep-last)
  double deadline_s;  ///< Deadline QoS period, 0 = none
};
TopicInfo topic_info(TopicKind k);
/// The topic kind of "roundup/state" or "state"; false if there is none.
bool topic_kind_from_name(const std::string& name, TopicKind& k);
/// A new type support of topic k's type (register it before use).
fdds::TypeSupport make_type_support(TopicKind k);

/// The DDS partition of one UAV's samples on a partitioned() topic.
std::string uav_partition(int id);
/// Topics whose samples go to one UAV only (roundup/sensor): written by
/// Node::writer(k, id) into uav_partition(id); tools read them in "*".
bool partitioned(TopicKind k);

}  // namespace roundup::dds
