#include "outcome.hpp"

#include "launcher.hpp"
#include "roundup/dds/process.hpp"

namespace roundup::launch {

int first_unexpected_exit(const std::vector<Child>& children, std::size_t world_i) {
  const bool world_injected = children[world_i].injected;
  for (std::size_t i = 0; i < children.size(); ++i) {
    const Child& c = children[i];
    if (i != world_i && !c.stopped_by_us && !c.injected && (c.signal || c.exit_code != 0) &&
        !(world_injected && c.exit_code == kExitPeerLost))
      return static_cast<int>(i);
  }
  return -1;
}

bool world_crashed(const Child& world) {
  return !world.injected && (world.signal || (world.exit_code != 0 && world.exit_code != 1));
}

int launch_exit_code(const Child& world, bool interrupted, bool crashed) {
  int code = kLaunchFailed;
  if (world.injected) {
    code = kLaunchFailed;  // no outcome: the mission did not succeed
  } else if (world_crashed(world)) {
    code = world.exit_code == 2 ? kLaunchBadInput : kLaunchCrashed;
  } else {
    code = world.exit_code == 0 ? kLaunchSuccess : kLaunchFailed;
  }
  if (interrupted && code == kLaunchSuccess) code = kLaunchFailed;
  if (crashed && code != kLaunchBadInput) code = kLaunchCrashed;
  return code;
}

int decide_outcome(const std::vector<Child>& children, std::size_t world_i, bool interrupted, bool crashed_during_run,
                   std::ostream& err) {
  bool crashed = crashed_during_run;
  if (!crashed) {
    if (const int i = first_unexpected_exit(children, world_i); i >= 0) {
      crashed = true;
      const Child& c = children[static_cast<std::size_t>(i)];
      err << "roundup-launch: " << c.name << " " << describe_exit(c) << "; see " << c.log << "\n" << tail(c.log, 5);
    }
  }
  const Child& world = children[world_i];
  if (world_crashed(world))
    err << "roundup-launch: the world " << describe_exit(world) << "; its log " << world.log << " ends with:\n"
        << tail(world.log, 8);
  return launch_exit_code(world, interrupted, crashed);
}

}  // namespace roundup::launch
