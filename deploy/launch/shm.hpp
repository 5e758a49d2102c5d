// The Fast DDS shared-memory files a killed process leaves in /dev/shm.
#pragma once

namespace roundup::launch {

/// Remove the Fast DDS shared-memory files of `domain` that no live
/// process holds (left by killed processes); returns how many were removed.
/// `segments`: also run `fastdds shm clean` for the unlocked data segments
/// (a few hundred ms; the port files alone are removed at once).
int clean_shm(int domain, bool segments = true);

}  // namespace roundup::launch
