#pragma once
// The project's DDS participant: loopback-only unless the user picks another network
// (../shared/docs/NETWORK-RULES.md). In code, not by relying on an XML file being found:
// builtin transports off; UDPv4 restricted to 127.0.0.1 with maxInitialPeersRange 32 (so a
// whole stack on one host finds itself); shared memory for same-host speed; unicast
// discovery to 127.0.0.1 only (no multicast locators).
//
// Opt-in network modes (docs/deployment.md), each also an environment variable so that every
// service and tool takes it without a new option:
//   --dds-profile FILE   / IMP_DDS_PROFILE       a Fast DDS XML file; its participant profile
//                                                named "imp" is used (a file without one is an
//                                                error, never a fall-back to the defaults)
//   --dds-interface SPEC / IMP_DDS_INTERFACE     the one interface UDP may use: a name (eth1),
//                                                an IPv4 address of this host or a subnet
//                                                (10.77.0.0/24); no shared memory then, so every
//                                                exchange crosses that interface; discovery by
//                                                multicast on it unless peers or a server are set
//   --dds-peers LIST     / IMP_DDS_PEERS         unicast discovery: host[:port],... (no multicast)
//   --discovery-server LIST / IMP_DISCOVERY_SERVER  a Fast DDS discovery server: host:port,...
//                                                (position = server id, as ROS_DISCOVERY_SERVER)
// Flags win over variables. Peers or a server without an interface pick the host's interface
// on their subnet. An interface (given, or whitelisted by a profile) that matches no interface
// of this host is a configuration error (exit 2) naming it and listing the host's interfaces.
// Under a discovery server, each domain's endpoints live in their own DDS partition
// ("imp.domain.<N>"): one server can serve several domains, and endpoints of different
// domains never match (Fast DDS 2.9's server does not keep domains apart by itself).
// Profiles ship in deploy/profiles/.
// DDS-Security: IMP_DDS_SECURITY=DIR, a keystore (imp/dds/security.hpp, docs/security.md).

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

namespace imp::dds {

struct DdsConfig {
  // A constructor (not an aggregate) so that `DdsConfig{domain, profile, name}` leaves the
  // network settings below to their defaults without -Wmissing-field-initializers.
  DdsConfig(int d = 0, std::string profile = {}, std::string participant_name = "imp")
      : domain(d), profile_file(std::move(profile)), name(std::move(participant_name)) {}

  int domain = 0;
  std::string profile_file;  ///< empty: loopback-only (or IMP_DDS_PROFILE when set)
  std::string name = "imp";  ///< participant name, shown by DDS tools
  /// Told of every participant and endpoint discovered (e.g. imp ps); set at creation so that
  /// no discovery is missed. Not owned; must outlive the Node. No status callbacks (mask none).
  eprosima::fastdds::dds::DomainParticipantListener* listener = nullptr;
  std::string interface;         ///< empty: $IMP_DDS_INTERFACE
  std::string peers;             ///< empty: $IMP_DDS_PEERS
  std::string discovery_server;  ///< empty: $IMP_DISCOVERY_SERVER
  /// Sees every endpoint under a discovery server (SUPER_CLIENT), as imp ps must.
  bool observer = false;
  std::string security;  ///< keystore directory; empty: $IMP_DDS_SECURITY (empty: no security)
  std::string identity;  ///< its identity; empty: $IMP_DDS_IDENTITY, else from `name`
};

class ParticipantDirectory;
class LeadingStringFilterFactory;

/// An IPv4 interface of this host.
struct HostInterface {
  std::string name;
  std::string address;  ///< dotted quad
  int prefix_length = 32;
  int mtu = 0;  ///< bytes (/sys/class/net/NAME/mtu); 0: unknown
};
/// The host's IPv4 interfaces (getifaddrs), up or not.
std::vector<HostInterface> host_interfaces();
/// The largest UDP payload that crosses a link of `mtu` bytes in one IP packet (IPv4 and UDP
/// headers off; 0, unknown: Ethernet's 1500), within [548, 65500]: the datagram size a
/// participant on a network interface is limited to. Fast DDS's default, 65500 bytes, travels
/// as up to 45 IP fragments, and losing one loses the whole datagram: on a lossy link the
/// repairs, themselves large datagrams, are lost more often than not (docs/deployment.md,
/// "Datagrams that fit the link").
std::uint32_t udp_message_limit(int mtu);
/// "lo 127.0.0.1/8, eth1 10.77.0.2/24": for error messages.
std::string describe(const std::vector<HostInterface>& interfaces);

/// The address of the interface that `spec` names: an interface name, one of the addresses,
/// or a subnet a.b.c.d/len containing one. Throws config::ConfigError naming `origin` (where
/// the spec came from) and the spec, and listing `interfaces`, when none matches.
std::string resolve_interface(const std::string& spec, const std::vector<HostInterface>& interfaces,
                              const std::string& origin);
/// The address of the interface whose subnet contains `address` ("" if none).
std::string interface_towards(const std::string& address,
                              const std::vector<HostInterface>& interfaces);

struct NetAddress {
  std::string host;  ///< dotted quad (names are resolved)
  int port = 0;      ///< 0: none given
};
/// "host[:port],host[:port]" (commas or semicolons; spaces ignored). Throws config::ConfigError
/// naming `origin` on an empty list, an unresolvable host or a port outside 1..65535.
std::vector<NetAddress> parse_addresses(const std::string& list, const std::string& origin);

/// The DDS partition of `domain`'s endpoints under a discovery server.
std::string domain_partition(int domain);

/// The profile file in effect: config.profile_file, else $IMP_DDS_PROFILE, else "".
std::string effective_profile(const DdsConfig& config);

/// One participant with one publisher and one subscriber; creates topics on demand (one per
/// name). Every creation is checked; failures throw std::runtime_error naming the entity, and a
/// bad profile file throws config::ConfigError naming the file.
/// The destructor deletes everything (delete_contained_entities).
class Node {
 public:
  explicit Node(const DdsConfig& config);
  ~Node();
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;

  eprosima::fastdds::dds::DomainParticipant* participant() { return participant_; }
  eprosima::fastdds::dds::Publisher* publisher() { return publisher_; }
  eprosima::fastdds::dds::Subscriber* subscriber() { return subscriber_; }

  /// The topic `name` of `type` (registered on first use).
  eprosima::fastdds::dds::Topic* topic(const std::string& name,
                                       eprosima::fastdds::dds::TypeSupport type);
  /// The samples of topic `name` whose leading string member `field` equals `value`: a
  /// content-filtered topic (leading_string_filter.hpp); the others are dropped on arrival,
  /// before they are decoded. nullptr when the type's leading member is not `field`, `value`
  /// is empty or over 128 characters, or the middleware refuses the filter: the caller then
  /// reads the whole topic.
  eprosima::fastdds::dds::TopicDescription* filtered_topic(const std::string& name,
                                                           eprosima::fastdds::dds::TypeSupport type,
                                                           const std::string& field,
                                                           const std::string& value);
  bool loopback_only() const { return loopback_only_; }
  /// The partition of every endpoint ("" when none: no discovery server).
  const std::string& partition() const { return partition_; }
  /// One line on the network in use, for the services' start-up log.
  const std::string& network() const { return network_; }
  /// True when DDS-Security is on; identity() is then the certificate's CN.
  bool secured() const { return !identity_.empty(); }
  const std::string& identity() const { return identity_; }
  /// True while the remote participant of this GUID prefix (24 hex digits) is discovered
  /// (under security: authenticated).
  bool participant_present(const std::string& prefix) const;
  /// The authenticated CN of that participant's certificate ("" unknown or unsecured).
  std::string participant_identity(const std::string& prefix) const;
  /// Remote participants and writers discovered so far (grows while discovery goes on).
  std::uint64_t discoveries() const;

 private:
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics_;
  std::map<std::string, eprosima::fastdds::dds::TopicDescription*> filtered_topics_;
  /// Registered on the participant, which the destructor deletes before this goes.
  std::unique_ptr<LeadingStringFilterFactory> filter_factory_;
  std::unique_ptr<ParticipantDirectory> directory_;  ///< the participant's listener
  std::string identity_;
  std::mutex mutex_;
  bool loopback_only_ = true;
  std::string partition_;
  std::string network_;
};

}  // namespace imp::dds
