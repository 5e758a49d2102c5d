#pragma once

// Fixes for bugs of the Fast DDS release the project builds against (Debian
// 12's 2.9.1), applied inside every process that links roundup_dds.

namespace roundup::dds {

/// True when this process's Fast DDS calls the project's race-free
/// replacement of PDP::check_remote_participant_liveliness (see
/// fastdds_fixes.cpp) instead of the library's own.
bool lease_check_fix_active();

/// lease_check_fix_active(), with a warning in the log (once per process)
/// when it is false. Every process that creates a participant calls it
/// (participant_qos() does), which also links the fix into the executable.
bool warn_unless_lease_fix_active();

}  // namespace roundup::dds
