// roundup-discovery-server: a Fast DDS discovery SERVER (server id 0, the
// GUID prefix fast-discovery-server -i 0 uses, so ROS_DISCOVERY_SERVER and
// deploy/qos/discovery-server.xml reach it) that has the roundup types
// registered. Fast DDS 2.9.1's own fast-discovery-server crashes (SIGSEGV in
// TypeObjectFactory, building a dynamic type) as soon as a roundup client
// announces its endpoints, because it knows no type object of ours; a
// participant that registered them does not.
#include <chrono>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastrtps/utils/IPLocator.h>
#include <spdlog/spdlog.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>

#include "roundup/dds/fastdds_fixes.hpp"
#include "roundupTypeObject.h"
#include "tools.hpp"

namespace roundup::tools {

namespace fdds = eprosima::fastdds::dds;

int run_discovery_server(const DiscoveryServerOptions& opt, const std::atomic<bool>& stop) {
  registerroundupTypes();
  // The server drops its clients by the same lease check as every participant.
  dds::warn_unless_lease_fix_active();
  fdds::DomainParticipantQos q;
  q.name("roundup-discovery-server");
  auto& disc = q.wire_protocol().builtin.discovery_config;
  disc.discoveryProtocol = eprosima::fastrtps::rtps::DiscoveryProtocol_t::SERVER;
  eprosima::fastrtps::rtps::GuidPrefix_t prefix;
  if (!eprosima::fastdds::rtps::get_server_client_default_guidPrefix(opt.server_id, prefix))
    throw std::invalid_argument("--server-id " + std::to_string(opt.server_id) + " has no default GUID prefix");
  q.wire_protocol().prefix = prefix;
  eprosima::fastrtps::rtps::Locator_t loc;
  if (!eprosima::fastrtps::rtps::IPLocator::setIPv4(loc, opt.ip) ||
      !eprosima::fastrtps::rtps::IPLocator::isIPv4(opt.ip))
    throw std::invalid_argument("--ip '" + opt.ip + "' is not an IPv4 address");
  loc.port = static_cast<uint32_t>(opt.port);
  q.wire_protocol().builtin.metatrafficUnicastLocatorList.push_back(loc);
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipant* p = factory->create_participant(0, q);
  if (!p)
    throw std::runtime_error("cannot create the discovery server on " + opt.ip + ":" + std::to_string(opt.port) +
                             " (address not on this host, or port in use?)");
  std::ostringstream pre;
  pre << prefix;
  std::cout << "roundup-discovery-server: listening on UDPv4 " << opt.ip << ":" << opt.port << ", server id "
            << opt.server_id << ", GUID prefix " << pre.str() << std::endl;
  while (!stop.load()) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  factory->delete_participant(p);
  std::cout << "roundup-discovery-server: stopped" << std::endl;
  return kToolOk;
}

}  // namespace roundup::tools
