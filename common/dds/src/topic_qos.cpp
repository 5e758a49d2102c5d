#include "topic_qos.hpp"

#include <algorithm>

namespace roundup::dds {

bool keyed(TopicKind k) {
  return k == TopicKind::Sensor || k == TopicKind::Command || k == TopicKind::State || k == TopicKind::Perception ||
         k == TopicKind::Claim || k == TopicKind::Bid;
}

TopicQos topic_qos(TopicKind k) {
  TopicQos q;
  switch (k) {
    case TopicKind::Scenario:
    case TopicKind::Status:
      q.transient_local = true;
      break;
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
      // it (docs/design.md "Edge validation").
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
      // The auction's rounds rely on 4 per UAV; not yet hardened against
      // forged bids (docs/design.md "Edge validation").
      q.reader_depth = 4;
      q.periodic = true;
      break;
    case TopicKind::Clock:
      q.reader_depth = 8;  // one instance: forged clocks must not push the world's out
      break;
    default:
      break;
  }
  return q;
}

namespace {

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

}  // namespace

fdds::DataWriterQos writer_qos(TopicKind k, int max_uavs) {
  const TopicQos q = topic_qos(k);
  fdds::DataWriterQos wqos = fdds::DATAWRITER_QOS_DEFAULT;
  apply_common(wqos, q, max_uavs, keyed(k), q.depth);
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
    // the messages on the tick path and raises the lockstep tick rate
    // (docs/benchmarks.md). Readers disable positive ACKs too (readers
    // without it, such as other vendors' tools, still match).
    //
    // The keep duration (after which an unacknowledged sample counts as
    // acknowledged) is 30 s, not 1 s: Fast DDS 2.9.1 asserts
    // (StatefulWriter::unsent_change_added_to_history, `interval.count() >=
    // 0`; Debian builds keep asserts) that a write returns within the keep
    // duration of its source timestamp. A write to a just-killed peer's
    // shared-memory port can wait out the port health check, 1 s by default
    // per dead port (with 1 s, agents aborted now and then when the world
    // was killed), and with 131 processes on two cores an agent was once
    // descheduled for more than 5 s within a write (docs/design.md "Topics
    // and QoS"). Nothing waits for these acknowledgements.
    wqos.reliable_writer_qos().disable_positive_acks.enabled = true;
    wqos.reliable_writer_qos().disable_positive_acks.duration = to_duration(30.0);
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
    // test at 20 % loss). A transient-local writer
    // keeps acknowledged samples until the next one replaces them
    // (keep-last), so the sample is intact (docs/design.md "Topics and QoS").
    wqos.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
  }
  return wqos;
}

fdds::DataReaderQos reader_qos(TopicKind k, int max_uavs) {
  const TopicQos q = topic_qos(k);
  fdds::DataReaderQos rqos = fdds::DATAREADER_QOS_DEFAULT;
  apply_common(rqos, q, max_uavs, keyed(k), q.reader_depth);
  if (q.periodic && q.reliable) rqos.reliable_reader_qos().disable_positive_ACKs.enabled = true;  // see writer_qos()
  return rqos;
}

}  // namespace roundup::dds
