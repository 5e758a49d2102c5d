// The exit code of a roundup-launch run, from how the world and the other
// children ended: the world's exit code carries the mission's result; a
// crash of any process (not stopped by us, not an injected fault) overrides
// it; Ctrl-C never counts as success.
#pragma once

#include <cstddef>
#include <ostream>
#include <vector>

#include "child.hpp"

namespace roundup::launch {

/// The first child other than the world that ended in error on its own (not
/// stopped by us, not an injected fault; after an injected world fault, an
/// exit because the world was lost is expected); -1 if none.
int first_unexpected_exit(const std::vector<Child>& children, std::size_t world_i);

/// The world ended neither with an outcome (0 succeeded, 1 failed) nor by an
/// injected fault.
bool world_crashed(const Child& world);

/// The LaunchExit code: `interrupted` (Ctrl-C), `crashed` (a child other
/// than the world crashed).
int launch_exit_code(const Child& world, bool interrupted, bool crashed);

/// Says which process crashed (the first one found after the run when none
/// was seen during it; the world with its log's end) on `err` and returns
/// the exit code.
int decide_outcome(const std::vector<Child>& children, std::size_t world_i, bool interrupted, bool crashed_during_run,
                   std::ostream& err);

}  // namespace roundup::launch
