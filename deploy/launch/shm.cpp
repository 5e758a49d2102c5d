#include "shm.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace roundup::launch {

namespace fs = std::filesystem;

namespace {

bool lock_held(const fs::path& lock_file) {
  const int fd = open(lock_file.c_str(), O_RDWR);
  if (fd < 0) return false;
  const bool held = flock(fd, LOCK_EX | LOCK_NB) != 0;
  if (!held) flock(fd, LOCK_UN);
  close(fd);
  return held;
}

}  // namespace

int clean_shm(int domain, bool segments) {
  // Fast DDS's shared-memory ports of a domain are named after its RTPS
  // ports, 7400 + 250 * domain + offset. A port file whose lock file is
  // missing or unlocked belongs to no live process: a process of this run
  // was killed before it could remove it. Segments (fastrtps_<hex>) carry
  // their own lock file; `fastdds shm clean` removes the unlocked ones.
  const long lo = 7400 + 250L * domain, hi = lo + 250;
  int removed = 0;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator("/dev/shm", ec)) {
    const std::string name = e.path().filename().string();
    const std::string prefix = "fastrtps_port";
    if (name.rfind(prefix, 0) != 0) continue;
    const std::string digits = name.substr(prefix.size());
    if (digits.empty() || digits.find_first_not_of("0123456789") != std::string::npos) continue;
    const long port = std::stol(digits);
    if (port < lo || port >= hi) continue;
    const fs::path base = e.path();
    if (lock_held(base.string() + "_el") || lock_held(base.string() + "_sl")) continue;
    for (const std::string& f :
         {base.string(), base.string() + "_el", base.string() + "_sl", std::string("/dev/shm/sem.") + name + "_mutex"})
      if (fs::remove(f, ec)) ++removed;
  }
  if (segments && std::system("command -v fastdds >/dev/null 2>&1") == 0 &&
      std::system("fastdds shm clean >/dev/null 2>&1") != 0) {
    // a failed clean leaves only unlocked segments behind; the next run retries
  }
  return removed;
}

}  // namespace roundup::launch
