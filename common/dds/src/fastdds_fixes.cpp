// A race in Fast DDS 2.9.1 that aborts a process when a peer leaves.
//
// What happens: every remote participant has a lease timer whose callback,
// PDP::check_remote_participant_liveliness, runs on the participant's event
// thread and takes the PDP mutex. When a peer leaves gracefully (it deletes
// its participant and announces it), a receive thread runs
// PDP::remove_remote_participant, which under the same mutex cancels that
// timer, clears the peer's proxy (its GUID becomes GUID_t::unknown()) and
// returns it to a pool. A timer callback that fired just before the cancel
// and was waiting for the mutex then runs on the cleared proxy and trips
//     assert(GUID_t::unknown() != remote_participant->m_guid)
// (PDP.cpp:1140). Debian builds the library without NDEBUG, so the assert is
// live and the process aborts with SIGABRT. It is seen at the end of a run,
// when every process leaves within milliseconds of the others (it aborted
// the world of a CI run after it had written its outputs), and more often
// the shorter the lease (we use 1.5 s, docs/design.md "Start-up, loss and
// rejoin"). tests/system/test_fastdds_fixes.cpp reproduces it with a 20 ms
// lease (about one 8 s run in three aborts without this file).
//
// The fix: this file defines the same member function, so the dynamic
// linker resolves the library's calls (made through its PLT, the symbol is
// exported) to this definition, which does what 2.9.1 does except that a
// cleared proxy is skipped, as a build with NDEBUG would in effect do (the
// cleared proxy has a zero lease, so the library would call
// remove_remote_participant for GUID_t::unknown(), a no-op). It uses only
// members the installed PDP.h and ParticipantProxyData.h declare, and is
// compiled only against 2.9.x, whose layout it was checked on.
// lease_check_fix_active() tells whether the replacement is the one in use.

#include "roundup/dds/fastdds_fixes.hpp"

#include <dlfcn.h>

#include <chrono>
#include <mutex>

#include <fastrtps/config.h>
#include <spdlog/spdlog.h>

#if FASTRTPS_VERSION_MAJOR == 2 && FASTRTPS_VERSION_MINOR == 9
#define ROUNDUP_FIX_LEASE_CHECK 1
#include <fastdds/rtps/builtin/data/ParticipantProxyData.h>
#include <fastdds/rtps/builtin/discovery/participant/PDP.h>
#include <fastdds/rtps/resources/TimedEvent.h>
#include <fastrtps/utils/TimeConversion.h>

namespace eprosima::fastrtps::rtps {

void PDP::check_remote_participant_liveliness(ParticipantProxyData* remote) {
  std::unique_lock<std::recursive_mutex> lock(*mp_mutex);
  if (!remote->should_check_lease_duration) return;
  // The fix: the peer was removed while this callback waited for the mutex;
  // its proxy is cleared and back in the pool, there is nothing to check.
  if (remote->m_guid == GUID_t::unknown()) return;

  // Lease check: the peer is dropped when nothing has been received from it
  // for its announced lease duration; otherwise check again when it would
  // expire.
  const auto now = std::chrono::steady_clock::now();
  const auto expiry = remote->last_received_message_tm() +
                      std::chrono::microseconds(TimeConv::Duration_t2MicroSecondsInt64(remote->m_leaseDuration));
  if (now > expiry) {
    const GUID_t guid = remote->m_guid;  // copied: the proxy may be cleared once unlocked
    lock.unlock();
    remove_remote_participant(guid, ParticipantDiscoveryInfo::DROPPED_PARTICIPANT);
    return;
  }
  const auto wait = std::chrono::duration_cast<std::chrono::milliseconds>(expiry - now);
  remote->lease_duration_event->update_interval_millisec(static_cast<double>(wait.count()));
  remote->lease_duration_event->restart_timer();
}

}  // namespace eprosima::fastrtps::rtps
#endif

namespace roundup::dds {

bool resolves_here(const char* symbol, const void* code_here) {
  // The library calls the function through the global symbol lookup; ask the
  // dynamic linker where that lookup lands: in the object that holds
  // `code_here` (the executable), or in libfastrtps.
  void* resolved = dlsym(RTLD_DEFAULT, symbol);
  Dl_info where_resolved{}, where_this{};
  if (resolved == nullptr || dladdr(resolved, &where_resolved) == 0 || dladdr(code_here, &where_this) == 0)
    return false;
  return where_resolved.dli_fbase == where_this.dli_fbase;
}

bool lease_check_fix_active() {
#ifdef ROUNDUP_FIX_LEASE_CHECK
  return resolves_here(
      "_ZN8eprosima8fastrtps4rtps3PDP35check_remote_participant_livelinessEPNS1_20ParticipantProxyDataE",
      reinterpret_cast<const void*>(&lease_check_fix_active));
#else
  return false;
#endif
}

bool warn_unless_lease_fix_active() {
  static const bool active = [] {
    const bool a = lease_check_fix_active();
    if (!a)
      spdlog::warn(
          "the fix for Fast DDS 2.9.1's lease-check race is not in effect in this process "
          "(common/dds/src/fastdds_fixes.cpp); it may abort when a peer leaves");
    if (!heartbeat_fix_active())
      spdlog::warn(
          "the fix for Fast DDS 2.9.1's heartbeats to every reader is not in effect in this process "
          "(common/dds/src/fastdds_heartbeat_fix.cpp); start-up with many processes will be slow");
    if (!announce_fix_active())
      spdlog::warn(
          "the fix for Fast DDS 2.9.1's announcements to every peer on each discovery is not in effect in this "
          "process (common/dds/src/fastdds_announce_fix.cpp); start-up with many processes will be slow");
    return a;
  }();
  return active;
}

}  // namespace roundup::dds
