// Fast DDS 2.9.1's reliable writers heartbeat every matched reader when one
// of them needs it, in two places.
//
// 1. After each sample sent (the piggybacked heartbeat): while its history
// holds a sample not yet acknowledged by every reader, which in a start-up
// is always (each new peer has acknowledged nothing), the writer adds a
// heartbeat for all matched readers, not for the ones the sample went to.
// When a process sends its endpoint announcements to one new peer, each of
// them (137 for the world of a 100 v 30 run) makes a heartbeat to each of
// its other peers: a capture of a 131-process start-up saw 48 000
// heartbeats a second, 98 % from the world's announcements of its writers,
// and the kernel dropped more than half of all datagrams for a full socket
// buffer.
//
// 2. The periodic heartbeat: StatefulWriter::send_periodic_heartbeat checks whether some
// matched reader has unacknowledged changes and, if one has, calls
// send_heartbeat_to_all_readers, which (unless "separate sending" is on, and
// it is off for the builtin discovery writers) sends the heartbeat to every
// matched reader; each answers with an ACKNACK. The library says so itself
// ("TODO if separating, here sends periodic for all readers, instead of ones
// needed it"). The builtin discovery writers heartbeat every second, and in a
// start-up one peer or another always still misses some announcement, so
// with N processes on a host up to 2 N^2 heartbeats and as many ACKNACKs
// flow every second (docs/design.md "Start-up, loss and rejoin").
//
// The fix: the same member functions, defined here, so that the library's
// calls (made through its PLT: the symbols are exported) land on them. The
// piggybacked heartbeat goes to the readers of the message it rides on, in
// the same datagram; the periodic one to the readers that have something
// unacknowledged, each as the library's own per-reader path
// (send_heartbeat_to_nts, gaps included) does. A reader that has
// acknowledged everything needs no heartbeat, and one that has not gets the
// periodic one. heartbeat_fix_active() tells whether the replacements are
// the ones in use.

#include "roundup/dds/fastdds_fixes.hpp"

#include <fastrtps/config.h>

#if FASTRTPS_VERSION_MAJOR == 2 && FASTRTPS_VERSION_MINOR == 9
#define ROUNDUP_FIX_HEARTBEATS 1
#include <fastdds/rtps/history/WriterHistory.h>
#include <fastdds/rtps/messages/RTPSMessageGroup.h>
#include <fastdds/rtps/writer/ReaderProxy.h>
#include <fastdds/rtps/writer/StatefulWriter.h>
#include <fastdds/rtps/writer/LocatorSelectorSender.hpp>

namespace eprosima::fastrtps::rtps {

// Called by deliver_sample_to_network after each sample added to the group,
// whose destination is `locator_selector`, the readers the sample goes to.
void StatefulWriter::send_heartbeat_piggyback_nts_(RTPSMessageGroup& message_group,
                                                   LocatorSelectorSender& locator_selector,
                                                   uint32_t& last_bytes_processed) {
  if (disable_heartbeat_piggyback_) return;
  bool due = mp_history->isFull() || next_all_acked_notify_sequence_ < get_seq_num_min();
  if (!due) {
    // As in 2.9.1: otherwise one heartbeat per send buffer's worth of data.
    const uint32_t current_bytes = message_group.get_current_bytes_processed();
    currentUsageSendBufferSize_ -= static_cast<int32_t>(current_bytes - last_bytes_processed);
    last_bytes_processed = current_bytes;
    due = currentUsageSendBufferSize_ < 0;
  }
  if (due) send_heartbeat_nts_(locator_selector.all_remote_readers.size(), message_group, disable_positive_acks_);
}

// Called by send_periodic_heartbeat with the writer's mutex held, as in 2.9.1.
void StatefulWriter::send_heartbeat_to_all_readers() {
  for (ReaderProxy* reader : matched_local_readers_) send_heartbeat_to_nts(*reader);
  for (ReaderProxy* reader : matched_datasharing_readers_) send_heartbeat_to_nts(*reader);
  for (ReaderProxy* reader : matched_remote_readers_) send_heartbeat_to_nts(*reader);
}

}  // namespace eprosima::fastrtps::rtps
#endif

namespace roundup::dds {

bool heartbeat_fix_active() {
#ifdef ROUNDUP_FIX_HEARTBEATS
  const void* here = reinterpret_cast<const void*>(&heartbeat_fix_active);
  return resolves_here("_ZN8eprosima8fastrtps4rtps14StatefulWriter29send_heartbeat_to_all_readersEv", here) &&
         resolves_here(
             "_ZN8eprosima8fastrtps4rtps14StatefulWriter29send_heartbeat_piggyback_nts_ERNS1_16RTPSMessageGroupERNS1_"
             "21LocatorSelectorSenderERj",
             here);
#else
  return false;
#endif
}

}  // namespace roundup::dds
