// The QoS of every roundup endpoint, per topic (docs/design.md "Topics and
// QoS"), and the Fast DDS duration of a time in seconds. Internal to
// roundup_dds.
#pragma once

#include <cstdint>

#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include "roundup/dds/topics.hpp"

namespace roundup::dds {

inline eprosima::fastrtps::Duration_t to_duration(double s) {
  const auto sec = static_cast<int32_t>(s);
  return eprosima::fastrtps::Duration_t(sec, static_cast<uint32_t>((s - sec) * 1e9));
}

/// Keyed by uav_id.
bool keyed(TopicKind k);

// Reliability, durability and history of a topic. Keyed topics size
// max_instances from the roster (Fast DDS defaults to 10
// instances per reader, which silently drops the 11th UAV).
struct TopicQos {
  bool reliable = true;
  bool transient_local = false;
  bool keep_all = false;
  int depth = 1;          // writer side, per instance
  int reader_depth = 1;   // reader side, per instance
  bool periodic = false;  // one sample per UAV per tick
  bool deadline = false;  // Deadline QoS of kPeriodicDeadline
};

// Deadline of the periodic topics (loss of a peer is seen with a short
// participant lease plus Deadline QoS, docs/design.md "Start-up, loss and
// rejoin"). Wall-clock seconds: one tick is
// milliseconds in lockstep and dt in realtime, so a UAV silent for this long
// is gone either way; the world counts missed deadlines per UAV.
//
// Only on `command`, the one periodic topic whose deadline status anybody
// reads (the world's count of missed commands per UAV). Fast DDS 2.9.1
// re-arms an instance's deadline timer on every sample written and taken,
// each re-arm waking the participant's event thread: on sensor,
// perception, claim and bid too, nobody read it, and it cost 17 % of all
// context switches of a run (docs/benchmarks.md).
constexpr double kPeriodicDeadline = 2.0;

/// Reliability, durability and history of topic k.
TopicQos topic_qos(TopicKind k);

/// The QoS of a writer / a reader of topic k; keyed topics size their
/// instances for `max_uavs`.
fdds::DataWriterQos writer_qos(TopicKind k, int max_uavs);
fdds::DataReaderQos reader_qos(TopicKind k, int max_uavs);

}  // namespace roundup::dds
