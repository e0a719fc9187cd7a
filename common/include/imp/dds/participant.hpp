#pragma once
// The project's DDS participant: loopback-only unless the user picks a profile
// (../shared/docs/NETWORK-RULES.md). In code, not by relying on an XML file being found:
// builtin transports off; UDPv4 restricted to 127.0.0.1 with maxInitialPeersRange 32 (so a
// whole stack on one host finds itself); shared memory for same-host speed; unicast
// discovery to 127.0.0.1 only (no multicast locators).
//
// Opt-in network modes: `--dds-profile FILE` or the environment variable IMP_DDS_PROFILE
// name a Fast DDS XML file; its participant profile named "imp" is used instead (a file
// without one is an error, never a silent fall-back to Fast DDS's multicast defaults).
// Profiles ship in deploy/profiles/.

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <map>
#include <mutex>
#include <string>

namespace imp::dds {

struct DdsConfig {
  int domain = 0;
  std::string profile_file;  ///< empty: loopback-only (or IMP_DDS_PROFILE when set)
  std::string name = "imp";  ///< participant name, shown by DDS tools
};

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
  bool loopback_only() const { return loopback_only_; }

 private:
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics_;
  std::mutex mutex_;
  bool loopback_only_ = true;
};

}  // namespace imp::dds
