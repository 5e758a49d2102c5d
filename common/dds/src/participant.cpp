#include "roundup/dds/participant.hpp"

#include <atomic>
#include <cstdlib>
#include <memory>
#include <stdexcept>

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>

#include <spdlog/spdlog.h>

#include "roundup/dds/fastdds_fixes.hpp"
#include "topic_qos.hpp"

namespace roundup::dds {

namespace {

std::atomic<bool> g_udp_only{false};  // use_udp_only()

// UDPv4 with 4 MB socket buffers (the kernel's default is 208 KB; it caps a
// request at net.core.rmem_max / wmem_max). With a hundred processes
// starting on one host, their discovery datagrams came faster than the
// receivers read them, and the kernel dropped over half of them for a full
// buffer (docs/design.md "Start-up, loss and rejoin").
std::shared_ptr<eprosima::fastdds::rtps::UDPv4TransportDescriptor> udp_transport() {
  constexpr uint32_t kSocketBuffer = 4u << 20;
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  udp->receiveBufferSize = kSocketBuffer;
  udp->sendBufferSize = kSocketBuffer;
  return udp;
}

// The builtin transports (shared memory + UDPv4), with a larger shared-
// memory segment. A killed peer's port never releases the buffers queued to
// it (up to its 512-message queue); with the default 512 KB segment those
// fill a sender's whole segment within ~0.1 s of lockstep traffic and every
// process writing to the dead peer stalls until Fast DDS drops the port
// (docs/design.md "Start-up, loss and rejoin"). 2 MB holds a full queue
// of the largest samples sent to one peer (sensor frames, ~1.5 KB, one per
// tick since they are partitioned per UAV); Fast DDS touches the whole
// segment, so it counts in every process's resident memory (a larger one
// puts the world over its memory budget, docs/benchmarks.md).
// ROUNDUP_DDS_TRANSPORT=udp (roundup-launch --transport udp): UDPv4 only.
// Only when the QoS still has the builtin transports: transports set
// otherwise (an XML profile, say) are left alone; so does use_udp_only().
void apply_transports(fdds::DomainParticipantQos& pqos, const NodeOptions& opt) {
  if (!pqos.transport().use_builtin_transports || !pqos.transport().user_transports.empty()) return;
  pqos.transport().use_builtin_transports = false;
  const char* transport = std::getenv("ROUNDUP_DDS_TRANSPORT");
  if (!g_udp_only.load() && (!transport || std::string(transport) != "udp")) {
    auto shm = std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>();
    shm->segment_size(opt.shm_segment_bytes);
    pqos.transport().user_transports.push_back(shm);
  }
  pqos.transport().user_transports.push_back(udp_transport());
}

}  // namespace

void use_udp_only() { g_udp_only.store(true); }

NodeOptions with_environment(NodeOptions opt) {
  const char* text = std::getenv("ROUNDUP_DDS_LEASE_S");
  if (!text || !*text) return opt;
  char* end = nullptr;
  const double lease = std::strtod(text, &end);
  if (end == text || *end != '\0' || !(lease >= 0.5 && lease <= 60.0))
    throw std::invalid_argument(std::string("ROUNDUP_DDS_LEASE_S='") + text +
                                "': expected the participant lease in seconds, from 0.5 to 60");
  opt.lease_s = lease;
  return opt;
}

fdds::DomainParticipantQos participant_qos(const NodeOptions& opt) {
  // Every participant of ours is made from this QoS: the call also links the
  // lease-check fix into every executable that makes one.
  warn_unless_lease_fix_active();
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  // An explicit load of the profile file, so that a bad file is an error
  // naming it rather than a log line and the built-in defaults.
  if (const char* file = std::getenv("FASTRTPS_DEFAULT_PROFILES_FILE"); file && *file) {
    if (factory->load_XML_profiles_file(file) != ReturnCode_t::RETCODE_OK)
      throw std::invalid_argument(std::string("cannot load the Fast DDS XML profile '") + file +
                                  "' (FASTRTPS_DEFAULT_PROFILES_FILE / --profile)");
  }
  // Loads the default files once and takes the default participant profile
  // into the factory's default QoS (an explicit load alone does not, 2.9.1).
  factory->load_profiles();
  fdds::DomainParticipantQos pqos;
  factory->get_default_participant_qos(pqos);
  spdlog::debug("participant QoS: builtin transports {}, {} user transports, discovery protocol {}",
                pqos.transport().use_builtin_transports, pqos.transport().user_transports.size(),
                static_cast<int>(pqos.wire_protocol().builtin.discovery_config.discoveryProtocol));
  pqos.name(opt.name);
  auto& disc = pqos.wire_protocol().builtin.discovery_config;
  // Short lease so that a killed peer is dropped in ~lease_s (docs/design.md
  // "Start-up, loss and rejoin").
  disc.leaseDuration = to_duration(opt.lease_s);
  disc.leaseDuration_announcementperiod = to_duration(opt.lease_s / 3.0);
  disc.initial_announcements.count = 10;
  disc.initial_announcements.period = to_duration(0.05);
  // Each participant on a host takes the next free unicast port pair; after
  // mutation_tries (100 in Fast DDS 2.9.1) taken ones it is created without
  // unicast locators, so with more than 100 processes on one host the last
  // ones could never be reached. 131 processes and a few tools need more.
  pqos.wire_protocol().builtin.mutation_tries = 1000;
  apply_transports(pqos, opt);
  return pqos;
}

std::string participant_name(const std::string& role, int id) {
  return id >= 0 ? "roundup-" + role + "-" + std::to_string(id) : "roundup-" + role;
}

bool parse_participant_name(const std::string& name, std::string& role, int& id) {
  const std::string prefix = "roundup-";
  if (name.rfind(prefix, 0) != 0) return false;
  const std::string rest = name.substr(prefix.size());
  const auto dash = rest.find('-');
  role = rest.substr(0, dash);
  id = -1;
  if (dash != std::string::npos) {
    try {
      id = std::stoi(rest.substr(dash + 1));
    } catch (...) {
      return false;
    }
  }
  return true;
}

}  // namespace roundup::dds
