#pragma once

// Fixes for bugs of the Fast DDS release the project builds against (Debian
// 12's 2.9.1), applied inside every process that links roundup_dds.

namespace roundup::dds {

/// True when this process's Fast DDS calls the project's race-free
/// replacement of PDP::check_remote_participant_liveliness (see
/// fastdds_fixes.cpp) instead of the library's own.
bool lease_check_fix_active();

/// True when this process's Fast DDS calls the project's replacement of
/// StatefulWriter::send_heartbeat_to_all_readers, which heartbeats only the
/// readers that have something unacknowledged (fastdds_heartbeat_fix.cpp).
bool heartbeat_fix_active();

/// True when this process's Fast DDS calls the project's replacement of
/// StatelessWriter::unsent_changes_reset, which answers a newly discovered
/// participant alone instead of every known one (fastdds_announce_fix.cpp).
bool announce_fix_active();

/// Whether the dynamic linker resolves `symbol` into the object (executable
/// or library) that holds `code_here`.
bool resolves_here(const char* symbol, const void* code_here);

/// lease_check_fix_active(), heartbeat_fix_active() and
/// announce_fix_active(), with a warning in the log (once per process) for
/// each that is false; returns the first. Every process that creates a
/// participant calls it (participant_qos() does), which also links the fixes
/// into the executable.
bool warn_unless_lease_fix_active();

}  // namespace roundup::dds
