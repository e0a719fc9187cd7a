#include "imp/dds/participant.hpp"

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/log/Log.hpp>
#include <fastdds/dds/log/StdoutErrConsumer.hpp>
#include <fastdds/dds/topic/ContentFilteredTopic.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include "imp/common/json_config.hpp"
#include "imp/common/teardown_watchdog.hpp"
#include "imp/dds/leading_string_filter.hpp"
#include "imp/dds/security.hpp"

#include <arpa/inet.h>
#include <ifaddrs.h>
#include <netdb.h>
#include <netinet/in.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>

namespace imp::dds {
namespace {

using namespace eprosima::fastdds::dds;
using eprosima::fastrtps::rtps::IPLocator;
using eprosima::fastrtps::rtps::Locator_t;

DomainParticipantQos loopback_qos(const std::string& name) {
  DomainParticipantQos qos = PARTICIPANT_QOS_DEFAULT;
  qos.name(name);
  qos.transport().use_builtin_transports = false;
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  udp->interfaceWhiteList.push_back("127.0.0.1");
  udp->maxInitialPeersRange = 32;
  qos.transport().user_transports.push_back(udp);
  qos.transport().user_transports.push_back(
      std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>());

  Locator_t loopback;
  IPLocator::setIPv4(loopback, "127.0.0.1");
  auto& builtin = qos.wire_protocol().builtin;
  builtin.metatrafficUnicastLocatorList.clear();
  builtin.metatrafficUnicastLocatorList.push_back(loopback);
  builtin.metatrafficMulticastLocatorList.clear();
  builtin.initialPeersList.clear();
  builtin.initialPeersList.push_back(loopback);
  builtin.avoid_builtin_multicast = true;
  qos.wire_protocol().default_unicast_locator_list.clear();
  qos.wire_protocol().default_unicast_locator_list.push_back(loopback);
  qos.wire_protocol().default_multicast_locator_list.clear();
  return qos;
}

// An IPv4 address in host byte order; false when `text` is not a dotted quad.
bool parse_ipv4(const std::string& text, std::uint32_t& out) {
  in_addr a{};
  if (::inet_pton(AF_INET, text.c_str(), &a) != 1) return false;
  out = ntohl(a.s_addr);
  return true;
}

std::uint32_t mask_of(int prefix_length) {
  return prefix_length <= 0 ? 0u : ~std::uint32_t{0} << (32 - prefix_length);
}

// A flag's value, else the environment variable's; `origin` says which, for error messages.
std::string setting(const std::string& flag, const std::string& flag_name, const char* variable,
                    std::string& origin) {
  if (!flag.empty()) {
    origin = flag_name + " '" + flag + "'";
    return flag;
  }
  const char* env = std::getenv(variable);
  if (env == nullptr || *env == '\0') return "";
  origin = std::string(variable) + "='" + env + "'";
  return env;
}

Locator_t udp_locator(const std::string& address, int port) {
  Locator_t l;
  IPLocator::setIPv4(l, address);
  if (port > 0) l.port = static_cast<std::uint32_t>(port);
  return l;
}

bool is_loopback(const std::string& address) { return address.rfind("127.", 0) == 0; }

// UDP only on `address` (shared memory too when it is loopback: then every participant is on
// this host). A profile's UDPv4 descriptors keep their other settings.
void restrict_transports(DomainParticipantQos& qos, const std::string& address, bool shm) {
  using eprosima::fastdds::rtps::SharedMemTransportDescriptor;
  using eprosima::fastdds::rtps::UDPv4TransportDescriptor;
  auto& transports = qos.transport().user_transports;
  std::vector<std::shared_ptr<eprosima::fastdds::rtps::TransportDescriptorInterface>> kept;
  bool have_udp = false;
  for (auto& t : transports) {
    if (auto udp = std::dynamic_pointer_cast<UDPv4TransportDescriptor>(t)) {
      udp->interfaceWhiteList = {address};
      if (udp->maxInitialPeersRange < 32) udp->maxInitialPeersRange = 32;
      have_udp = true;
      kept.push_back(t);
    }
    // Anything else (shared memory, TCP, UDPv6) is dropped: it is not restricted to `address`.
  }
  if (!have_udp) {
    auto udp = std::make_shared<UDPv4TransportDescriptor>();
    udp->interfaceWhiteList.push_back(address);
    udp->maxInitialPeersRange = 32;
    kept.push_back(udp);
  }
  if (shm && is_loopback(address)) kept.push_back(std::make_shared<SharedMemTransportDescriptor>());
  transports = kept;
  qos.transport().use_builtin_transports = false;
}

// On a network interface, UDP descriptors left at Fast DDS's default datagram size get what the
// interface's MTU carries unfragmented (udp_message_limit): a lost packet then costs one
// datagram, not the 5-45 that a large sample's IP fragments share. Not with DDS-Security: its
// handshake messages (certificates, permissions) are not fragmented by Fast DDS 2.9 ("Cannot
// serialize ParticipantGenericMessage"), and no secured participant would authenticate.
// Returns the limit set, 0 when every descriptor kept its own.
std::uint32_t fit_datagrams_to_mtu(DomainParticipantQos& qos, int mtu) {
  using eprosima::fastdds::rtps::UDPv4TransportDescriptor;
  const std::uint32_t library_default = UDPv4TransportDescriptor().maxMessageSize;
  std::uint32_t set = 0;
  for (auto& t : qos.transport().user_transports) {
    auto udp = std::dynamic_pointer_cast<UDPv4TransportDescriptor>(t);
    if (udp && udp->maxMessageSize == library_default) {
      udp->maxMessageSize = set = udp_message_limit(mtu);
    }
  }
  return set;
}

// A profile without an interface setting must restrict UDP itself, to addresses of this host.
void check_profile_transports(const DomainParticipantQos& qos, const std::string& profile,
                              const std::vector<HostInterface>& interfaces) {
  using eprosima::fastdds::rtps::UDPv4TransportDescriptor;
  if (qos.transport().use_builtin_transports) {
    throw config::ConfigError(
        profile +
        ": uses Fast DDS's builtin transports, which send on every interface: set "
        "useBuiltinTransports false with a UDPv4 interfaceWhiteList, or name the interface "
        "with IMP_DDS_INTERFACE / --dds-interface");
  }
  for (const auto& t : qos.transport().user_transports) {
    auto udp = std::dynamic_pointer_cast<UDPv4TransportDescriptor>(t);
    if (!udp) continue;
    if (udp->interfaceWhiteList.empty()) {
      throw config::ConfigError(profile +
                                ": a UDPv4 transport without interfaceWhiteList would use every "
                                "interface: name one there or with IMP_DDS_INTERFACE");
    }
    for (const auto& entry : udp->interfaceWhiteList) {
      resolve_interface(entry, interfaces, profile + ": interfaceWhiteList entry");
    }
  }
}

std::string server_prefix(std::size_t id) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "44.53.%02x.5f.45.50.52.4f.53.49.4d.41",
                static_cast<unsigned>(id));
  return buf;
}

// An alias "eth0:1" shares its device's MTU; a name the kernel does not list (or a value
// that is not a number) gives 0, unknown.
int interface_mtu(const std::string& name) {
  const std::string device = name.substr(0, name.find(':'));
  if (device.empty() || device.find('/') != std::string::npos) return 0;
  std::ifstream in("/sys/class/net/" + device + "/mtu");
  long mtu = 0;
  if (!(in >> mtu) || mtu <= 0 || mtu > (1 << 20)) return 0;
  return static_cast<int>(mtu);
}

}  // namespace

std::vector<HostInterface> host_interfaces() {
  std::vector<HostInterface> out;
  ifaddrs* list = nullptr;
  if (::getifaddrs(&list) != 0) return out;
  for (ifaddrs* i = list; i != nullptr; i = i->ifa_next) {
    if (i->ifa_addr == nullptr || i->ifa_addr->sa_family != AF_INET) continue;
    char buf[INET_ADDRSTRLEN] = {0};
    const auto* a = reinterpret_cast<const sockaddr_in*>(i->ifa_addr);
    ::inet_ntop(AF_INET, &a->sin_addr, buf, sizeof buf);
    int prefix = 32;
    if (i->ifa_netmask != nullptr) {
      const auto* m = reinterpret_cast<const sockaddr_in*>(i->ifa_netmask);
      prefix = __builtin_popcount(ntohl(m->sin_addr.s_addr));
    }
    out.push_back({i->ifa_name, buf, prefix, interface_mtu(i->ifa_name)});
  }
  ::freeifaddrs(list);
  return out;
}

std::uint32_t udp_message_limit(int mtu) {
  constexpr int kIpv4AndUdpHeaders = 20 + 8;
  constexpr int kEthernetMtu = 1500;
  constexpr int kSmallest = 576 - kIpv4AndUdpHeaders;  // IPv4's guaranteed datagram
  constexpr int kLargest = 65500;                      // Fast DDS's own limit
  const int payload = (mtu > 0 ? mtu : kEthernetMtu) - kIpv4AndUdpHeaders;
  return static_cast<std::uint32_t>(std::clamp(payload, kSmallest, kLargest));
}

std::string describe(const std::vector<HostInterface>& interfaces) {
  if (interfaces.empty()) return "none";
  std::string out;
  for (const auto& i : interfaces) {
    if (!out.empty()) out += ", ";
    out += i.name + " " + i.address + "/" + std::to_string(i.prefix_length);
  }
  return out;
}

std::string resolve_interface(const std::string& spec, const std::vector<HostInterface>& interfaces,
                              const std::string& origin) {
  const auto slash = spec.find('/');
  std::uint32_t want = 0;
  if (slash != std::string::npos) {
    int length = -1;
    try {
      std::size_t used = 0;
      length = std::stoi(spec.substr(slash + 1), &used);
      if (used != spec.size() - slash - 1) length = -1;
    } catch (const std::exception&) {
      length = -1;
    }
    if (!parse_ipv4(spec.substr(0, slash), want) || length < 0 || length > 32) {
      throw config::ConfigError(origin + ": '" + spec +
                                "' is not a subnet (expected a.b.c.d/len, len 0..32)");
    }
    for (const auto& i : interfaces) {
      std::uint32_t have = 0;
      if (parse_ipv4(i.address, have) && (have & mask_of(length)) == (want & mask_of(length))) {
        return i.address;
      }
    }
  } else {
    for (const auto& i : interfaces) {
      if (i.name == spec || i.address == spec) return i.address;
    }
  }
  throw config::ConfigError(origin + ": '" + spec +
                            "' matches no interface of this host (interfaces: " +
                            describe(interfaces) + ")");
}

std::string interface_towards(const std::string& address,
                              const std::vector<HostInterface>& interfaces) {
  std::uint32_t target = 0;
  if (!parse_ipv4(address, target)) return "";
  for (const auto& i : interfaces) {
    std::uint32_t have = 0;
    const std::uint32_t mask = mask_of(i.prefix_length);
    if (parse_ipv4(i.address, have) && (have & mask) == (target & mask)) return i.address;
  }
  return "";
}

std::vector<NetAddress> parse_addresses(const std::string& list, const std::string& origin) {
  std::vector<NetAddress> out;
  std::string item;
  std::istringstream in(list);
  auto add = [&](std::string text) {
    std::string t;
    for (const char c : text) {
      if (c != ' ' && c != '\t') t += c;
    }
    if (t.empty()) return;
    NetAddress a;
    const auto colon = t.rfind(':');
    std::string host = t.substr(0, colon);
    if (colon != std::string::npos) {
      const std::string port = t.substr(colon + 1);
      long value = 0;
      try {
        std::size_t used = 0;
        value = std::stol(port, &used);
        if (used != port.size()) value = 0;
      } catch (const std::exception&) {
        value = 0;
      }
      if (value < 1 || value > 65535) {
        throw config::ConfigError(origin + ": '" + t + "': the port must be 1..65535");
      }
      a.port = static_cast<int>(value);
    }
    std::uint32_t ip = 0;
    if (parse_ipv4(host, ip)) {
      a.host = host;
    } else {
      addrinfo hints{};
      hints.ai_family = AF_INET;
      addrinfo* found = nullptr;
      if (host.empty() || ::getaddrinfo(host.c_str(), nullptr, &hints, &found) != 0 || !found) {
        throw config::ConfigError(origin + ": '" + host + "' is not an IPv4 address or a known host");
      }
      char buf[INET_ADDRSTRLEN] = {0};
      ::inet_ntop(AF_INET, &reinterpret_cast<sockaddr_in*>(found->ai_addr)->sin_addr, buf,
                  sizeof buf);
      ::freeaddrinfo(found);
      a.host = buf;
    }
    out.push_back(a);
  };
  for (char c : list) {
    if (c == ',' || c == ';') {
      add(item);
      item.clear();
    } else {
      item += c;
    }
  }
  add(item);
  if (out.empty()) throw config::ConfigError(origin + ": expected host[:port],... and got nothing");
  return out;
}

std::string domain_partition(int domain) { return "imp.domain." + std::to_string(domain); }

std::string effective_profile(const DdsConfig& config) {
  if (!config.profile_file.empty()) return config.profile_file;
  const char* env = std::getenv("IMP_DDS_PROFILE");
  return env ? env : "";
}

namespace {
// Fast DDS 2.9 prints its own warnings and errors to stdout by default, in the middle of what
// a tool prints there (`imp ps --json` became unparsable when a rogue's sample was too large
// for a reader's history). They go to stderr instead, once per process.
void middleware_log_to_stderr() {
  static const bool done = [] {
    using eprosima::fastdds::dds::Log;
    Log::ClearConsumers();
    auto consumer = std::make_unique<eprosima::fastdds::dds::StdoutErrConsumer>();
    consumer->stderr_threshold(Log::Kind::Warning);
    Log::RegisterConsumer(std::move(consumer));
    return true;
  }();
  (void)done;
}
}  // namespace

Node::Node(const DdsConfig& config) {
  middleware_log_to_stderr();
  auto* factory = DomainParticipantFactory::get_instance();
  const std::string profile = effective_profile(config);
  std::string interface_origin, peers_origin, server_origin;
  const std::string interface_spec =
      setting(config.interface, "--dds-interface", "IMP_DDS_INTERFACE", interface_origin);
  const std::string peers_spec =
      setting(config.peers, "--dds-peers", "IMP_DDS_PEERS", peers_origin);
  const std::string server_spec = setting(config.discovery_server, "--discovery-server",
                                          "IMP_DISCOVERY_SERVER", server_origin);
  DomainParticipantQos qos;
  int datagram_mtu = -1;  // >= 0: on a network interface of this MTU (0: unknown); see fit_datagrams_to_mtu
  if (profile.empty() && interface_spec.empty() && peers_spec.empty() && server_spec.empty()) {
    qos = loopback_qos(config.name);
    network_ = "loopback only";
  } else {
    loopback_only_ = false;
    const auto interfaces = host_interfaces();
    std::string address;
    if (!interface_spec.empty()) address = resolve_interface(interface_spec, interfaces, interface_origin);
    std::vector<NetAddress> peers, servers;
    if (!peers_spec.empty()) peers = parse_addresses(peers_spec, peers_origin);
    if (!server_spec.empty()) servers = parse_addresses(server_spec, server_origin);
    if (profile.empty()) {
      qos = PARTICIPANT_QOS_DEFAULT;
    } else {
      if (factory->load_XML_profiles_file(profile) != ReturnCode_t::RETCODE_OK) {
        throw config::ConfigError(profile + ": cannot load as a Fast DDS XML profile file");
      }
      // No silent fallback: the library's defaults would multicast on every interface.
      if (factory->get_participant_qos_from_profile("imp", qos) != ReturnCode_t::RETCODE_OK) {
        throw config::ConfigError(profile +
                                  ": expected a participant profile named \"imp\", found none");
      }
    }
    qos.name(config.name);
    if (address.empty() && (!servers.empty() || !peers.empty())) {
      const NetAddress& first = servers.empty() ? peers.front() : servers.front();
      const std::string& origin = servers.empty() ? peers_origin : server_origin;
      address = interface_towards(first.host, interfaces);
      if (address.empty() && (profile.empty() || qos.transport().use_builtin_transports)) {
        throw config::ConfigError(origin + ": no interface of this host is on the subnet of " +
                                  first.host + " (interfaces: " + describe(interfaces) +
                                  "): name one with IMP_DDS_INTERFACE or --dds-interface");
      }
    }
    if (address.empty() && !profile.empty() && peers.empty() && servers.empty()) {
      // A profile that names its discovery server or peers but no interface: the interface
      // towards them (so the file works on every host of that network without editing).
      const auto& b = qos.wire_protocol().builtin;
      std::string towards;
      if (!b.discovery_config.m_DiscoveryServers.empty() &&
          !b.discovery_config.m_DiscoveryServers.front().metatrafficUnicastLocatorList.empty()) {
        towards = IPLocator::toIPv4string(
            *b.discovery_config.m_DiscoveryServers.front().metatrafficUnicastLocatorList.begin());
      } else if (!b.initialPeersList.empty()) {
        towards = IPLocator::toIPv4string(*b.initialPeersList.begin());
      }
      if (!towards.empty() && qos.transport().use_builtin_transports) {
        address = interface_towards(towards, interfaces);
        if (address.empty()) {
          throw config::ConfigError(profile + ": no interface of this host is on the subnet of " +
                                    towards + ", the profile's discovery server or peer "
                                    "(interfaces: " + describe(interfaces) +
                                    "): name one with IMP_DDS_INTERFACE or --dds-interface");
        }
      }
    }
    if (!address.empty()) {
      restrict_transports(qos, address, servers.empty());
      if (!is_loopback(address)) {
        datagram_mtu = 0;
        for (const auto& i : interfaces) {
          if (i.address == address) datagram_mtu = i.mtu;
        }
      }
    } else if (!profile.empty()) {
      check_profile_transports(qos, profile, interfaces);
    } else {
      // Unreachable: without a profile one of the three settings is given and gave an address.
      throw config::ConfigError("no interface chosen for DDS");
    }
    auto& builtin = qos.wire_protocol().builtin;
    if (!peers.empty()) {
      // Unicast discovery to the peers only: no multicast locators.
      builtin.initialPeersList.clear();
      for (const auto& p : peers) builtin.initialPeersList.push_back(udp_locator(p.host, p.port));
      builtin.metatrafficMulticastLocatorList.clear();
      builtin.metatrafficUnicastLocatorList.clear();
      if (!address.empty()) builtin.metatrafficUnicastLocatorList.push_back(udp_locator(address, 0));
      builtin.avoid_builtin_multicast = true;
      qos.wire_protocol().default_multicast_locator_list.clear();
    }
    auto& discovery = builtin.discovery_config;
    if (!servers.empty()) {
      // Discovery through the servers only: no multicast listener, and exactly `address`
      // announced (an explicit unicast list also drops Fast DDS's multicast listener).
      builtin.metatrafficUnicastLocatorList.clear();
      if (!address.empty()) builtin.metatrafficUnicastLocatorList.push_back(udp_locator(address, 0));
      builtin.metatrafficMulticastLocatorList.clear();
      builtin.avoid_builtin_multicast = true;
      qos.wire_protocol().default_multicast_locator_list.clear();
      discovery.discoveryProtocol = eprosima::fastrtps::rtps::DiscoveryProtocol_t::CLIENT;
      discovery.m_DiscoveryServers.clear();
      for (std::size_t i = 0; i < servers.size(); ++i) {
        eprosima::fastdds::rtps::RemoteServerAttributes server;
        server.ReadguidPrefix(server_prefix(i).c_str());
        server.metatrafficUnicastLocatorList.push_back(
            udp_locator(servers[i].host, servers[i].port > 0 ? servers[i].port : 11811));
        discovery.m_DiscoveryServers.push_back(server);
      }
    }
    using eprosima::fastrtps::rtps::DiscoveryProtocol_t;
    if (config.observer && discovery.discoveryProtocol == DiscoveryProtocol_t::CLIENT) {
      discovery.discoveryProtocol = DiscoveryProtocol_t::SUPER_CLIENT;
    }
    const bool server_mode = discovery.discoveryProtocol != DiscoveryProtocol_t::SIMPLE;
    if (server_mode) partition_ = domain_partition(config.domain);
    network_ = (profile.empty() ? std::string() : "profile " + profile + ", ") +
               (address.empty() ? "its interfaces" : "interface " + address) +
               (!servers.empty()  ? ", discovery server " + server_spec
                : !peers.empty()  ? ", peers " + peers_spec
                : server_mode     ? ", the profile's discovery server"
                                  : ", multicast discovery") +
               (partition_.empty() ? "" : ", partition " + partition_);
  }
  // Every participant re-announces itself every 0.5 s (Fast DDS: 3 s): a tool that joins
  // (imp ps) or a participant whose first announcement was lost finds it within that time,
  // not seconds later. A few hundred bytes per participant and period.
  qos.wire_protocol().builtin.discovery_config.leaseDuration_announcementperiod =
      eprosima::fastrtps::Duration_t(0, 500000000);
  if (config.observer) {
    // An observer (imp ps) lives for seconds and must find everyone at once: it announces
    // itself every 100 ms for 1 s (the default: 5 times), so that one lost or early
    // announcement does not delay its discovery until the others' next periodic one.
    auto& announcements = qos.wire_protocol().builtin.discovery_config.initial_announcements;
    announcements.count = 10;
    announcements.period = eprosima::fastrtps::Duration_t(0, 100000000);
  }
  const SecurityFiles security = resolve_security(config.security, config.identity, config.name);
  if (!security.dir.empty() && !partition_.empty()) {
    // Measured with Debian 12's Fast DDS 2.9.1: secured clients never matched through a server
    // (its GUID prefix changes with security, so clients look for it in vain) and both the
    // server and the clients aborted on an assertion in SecurityManager::encode_rtps_message.
    // A secure discovery server arrived in Fast DDS 2.10. Say so now instead of hanging.
    throw config::ConfigError(
        "DDS-Security (" + security.dir + ") with a discovery server (" + network_ +
        ") is not supported by this Fast DDS (2.9): a secure discovery server needs Fast DDS "
        "2.10 or later. Secure the stack with multicast on one interface (--dds-interface) or "
        "unicast peers (--dds-peers) instead (docs/security.md)");
  }
  if (!security.dir.empty()) {
    apply_security(qos, security);
    identity_ = security.identity;
    network_ += ", DDS-Security as " + identity_;
  } else if (datagram_mtu >= 0) {
    if (const std::uint32_t limit = fit_datagrams_to_mtu(qos, datagram_mtu)) {
      network_ += ", datagrams of at most " + std::to_string(limit) + " bytes";
    }
  }
  // Our own listener first: it records who each remote participant is (the learner ties
  // results to it) and forwards every discovery callback to the caller's listener.
  directory_ = std::make_unique<ParticipantDirectory>(config.listener);
  participant_ = factory->create_participant(config.domain, qos, directory_.get(),
                                             StatusMask::none());
  if (!participant_ && !security.dir.empty()) {
    // The security plugins refused this identity's files (bad signature, expired or foreign
    // certificate, permissions for another subject): a configuration error.
    throw config::ConfigError("cannot create the DDS participant '" + config.name +
                              "' with DDS-Security identity '" + identity_ + "' of " +
                              security.dir + ": Fast DDS refused its certificate, key, "
                              "governance or permissions (signed by another CA? expired? revoked? "
                              "permissions of another subject?)");
  }
  if (!participant_) {
    throw std::runtime_error("cannot create the DDS participant '" + config.name + "' on domain " +
                             std::to_string(config.domain) + " (" + network_ + ")");
  }
  // Before any writer exists: a writer filters for a remote reader only through a factory
  // registered on its own participant.
  filter_factory_ = std::make_unique<LeadingStringFilterFactory>();
  if (participant_->register_content_filter_factory(leading_string_filter_class,
                                                    filter_factory_.get()) != ReturnCode_t::RETCODE_OK) {
    factory->delete_participant(participant_);
    throw std::runtime_error("cannot register the content filter of '" + config.name + "'");
  }
  PublisherQos publisher_qos = PUBLISHER_QOS_DEFAULT;
  SubscriberQos subscriber_qos = SUBSCRIBER_QOS_DEFAULT;
  if (!partition_.empty()) {
    publisher_qos.partition().push_back(partition_.c_str());
    subscriber_qos.partition().push_back(partition_.c_str());
  }
  publisher_ = participant_->create_publisher(publisher_qos);
  subscriber_ = participant_->create_subscriber(subscriber_qos);
  if (!publisher_ || !subscriber_) {
    factory->delete_participant(participant_);
    throw std::runtime_error("cannot create the DDS publisher/subscriber of '" + config.name + "'");
  }
}

Node::~Node() {
  // Bounded (teardown_watchdog.hpp: Fast DDS 2.9.1 once spun here for good).
  TeardownWatchdog watchdog("the DDS teardown", std::chrono::seconds(10));
  participant_->delete_contained_entities();
  DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

bool Node::participant_present(const std::string& prefix) const {
  return directory_->present(prefix);
}

std::string Node::participant_identity(const std::string& prefix) const {
  return directory_->identity_of(prefix);
}

std::uint64_t Node::discoveries() const { return directory_->discoveries(); }

Topic* Node::topic(const std::string& name, TypeSupport type) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = topics_.find(name);
  if (it != topics_.end()) return it->second;
  if (type.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("cannot register DDS type " + type.get_type_name());
  }
  Topic* t = participant_->create_topic(name, type.get_type_name(), TOPIC_QOS_DEFAULT);
  if (!t) throw std::runtime_error("cannot create DDS topic " + name);
  topics_[name] = t;
  return t;
}

TopicDescription* Node::filtered_topic(const std::string& name, TypeSupport type,
                                       const std::string& field, const std::string& value) {
  if (value.empty() || value.size() > 128) return nullptr;  // the contract bounds ids
  Topic* related = topic(name, type);
  std::lock_guard<std::mutex> lock(mutex_);
  // The name is this participant's own (it never travels): one per topic, field and value.
  const std::string local = name + "?" + field + "=" + value;
  auto it = filtered_topics_.find(local);
  if (it != filtered_topics_.end()) return it->second;
  if (leading_string_member(type.get_type_name()) != field) return nullptr;
  ContentFilteredTopic* t = participant_->create_contentfilteredtopic(
      local, related, field, {value}, leading_string_filter_class);
  if (t) filtered_topics_[local] = t;
  return t;
}


}  // namespace imp::dds
