// Fast DDS 2.9.1 answers each newly discovered participant by announcing
// itself again to every participant it knows.
//
// What happens: PDPSimple::assignRemoteEndpoints, run when a participant is
// discovered, matches the newcomer's participant reader and then calls
// StatelessWriter::unsent_changes_reset on its own participant writer, which
// sends the participant announcement to every matched reader (one unicast
// datagram per known peer) and the multicast group. So N processes starting
// together send about N^3 announcements: at 131 processes more than 2
// million, which fills the socket buffers and stalls discovery for minutes.
// (Fast DDS fixed it in 3.x, "Filter interested readers on PDP writer",
// eProsima/Fast-DDS#5604.)
//
// The fix: the same member function, defined here, so that the library's
// calls (made through its PLT: the symbol is exported) land on it. Called
// from assignRemoteEndpoints, it sends the announcement to the newcomer
// only: the reader matched last. Everything else, the periodic announcement
// (PDPSimple::announceParticipantState) included, goes to the library's
// own. The others still hear from this participant at its next periodic
// announcement, as they always did (docs/design.md "Start-up, loss and
// rejoin"). announce_fix_active() tells whether the replacement is in use.

#include <dlfcn.h>

#include <cstring>
#include <mutex>

#include <fastrtps/config.h>

#include "roundup/dds/fastdds_fixes.hpp"

#if FASTRTPS_VERSION_MAJOR == 2 && FASTRTPS_VERSION_MINOR == 9
#define ROUNDUP_FIX_ANNOUNCE 1
#include <fastdds/rtps/history/WriterHistory.h>
#include <fastdds/rtps/messages/RTPSMessageGroup.h>
#include <fastdds/rtps/writer/ReaderLocator.h>
#include <fastdds/rtps/writer/StatelessWriter.h>

namespace {

constexpr const char* kResetSymbol = "_ZN8eprosima8fastrtps4rtps15StatelessWriter20unsent_changes_resetEv";
constexpr const char* kAssignSymbol =
    "_ZN8eprosima8fastrtps4rtps9PDPSimple21assignRemoteEndpointsEPNS1_20ParticipantProxyDataE";

using Reset = void (*)(eprosima::fastrtps::rtps::StatelessWriter*);

// The library's own unsent_changes_reset (the next definition after ours).
Reset library_reset() {
  static const Reset f = reinterpret_cast<Reset>(dlsym(RTLD_NEXT, kResetSymbol));
  return f;
}

// Whether `return_address` lies in PDPSimple::assignRemoteEndpoints.
bool called_on_discovery(void* return_address) {
  Dl_info info{};
  return dladdr(return_address, &info) != 0 && info.dli_sname != nullptr &&
         std::strcmp(info.dli_sname, kAssignSymbol) == 0;
}

}  // namespace

namespace eprosima::fastrtps::rtps {

// Sends the history (the one participant announcement) to the newest
// matched reader only; false if there is none or the send failed.
static bool announce_to_newest(StatelessWriter& w, RTPSParticipantImpl* participant, WriterHistory& history,
                               ResourceLimitedVector<std::unique_ptr<ReaderLocator>>& readers) {
  if (readers.empty()) return false;
  try {
    RTPSMessageGroup group(participant, &w, readers.back().get());
    for (auto it = history.changesBegin(); it != history.changesEnd(); ++it)
      if (!group.add_data(**it, false)) return false;
  } catch (...) {  // RTPSMessageGroup's timeout or limit: let the library send as it does
    return false;
  }
  return true;
}

void StatelessWriter::unsent_changes_reset() {
  if (called_on_discovery(__builtin_return_address(0))) {
    std::lock_guard<RecursiveTimedMutex> guard(mp_mutex);
    if (announce_to_newest(*this, mp_RTPSParticipant, *mp_history, matched_remote_readers_)) return;
  }
  if (Reset f = library_reset()) f(this);
}

}  // namespace eprosima::fastrtps::rtps
#endif

namespace roundup::dds {

bool announce_fix_active() {
#ifdef ROUNDUP_FIX_ANNOUNCE
  return library_reset() != nullptr && resolves_here(kResetSymbol, reinterpret_cast<const void*>(&announce_fix_active));
#else
  return false;
#endif
}

}  // namespace roundup::dds
