#include "imp/dds/participant.hpp"

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include "imp/common/json_config.hpp"

#include <cstdlib>
#include <memory>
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

}  // namespace

std::string effective_profile(const DdsConfig& config) {
  if (!config.profile_file.empty()) return config.profile_file;
  const char* env = std::getenv("IMP_DDS_PROFILE");
  return env ? env : "";
}

Node::Node(const DdsConfig& config) {
  auto* factory = DomainParticipantFactory::get_instance();
  const std::string profile = effective_profile(config);
  DomainParticipantQos qos;
  if (profile.empty()) {
    qos = loopback_qos(config.name);
  } else {
    loopback_only_ = false;
    if (factory->load_XML_profiles_file(profile) != ReturnCode_t::RETCODE_OK) {
      throw config::ConfigError(profile + ": cannot load as a Fast DDS XML profile file");
    }
    // No silent fallback: the library's defaults would multicast on every interface.
    if (factory->get_participant_qos_from_profile("imp", qos) != ReturnCode_t::RETCODE_OK) {
      throw config::ConfigError(profile +
                                ": expected a participant profile named \"imp\", found none");
    }
    qos.name(config.name);
  }
  participant_ = factory->create_participant(config.domain, qos);
  if (!participant_) {
    throw std::runtime_error("cannot create the DDS participant '" + config.name + "' on domain " +
                             std::to_string(config.domain));
  }
  publisher_ = participant_->create_publisher(PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(SUBSCRIBER_QOS_DEFAULT);
  if (!publisher_ || !subscriber_) {
    factory->delete_participant(participant_);
    throw std::runtime_error("cannot create the DDS publisher/subscriber of '" + config.name + "'");
  }
}

Node::~Node() {
  participant_->delete_contained_entities();
  DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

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

}  // namespace imp::dds
