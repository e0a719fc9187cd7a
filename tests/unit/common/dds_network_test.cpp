// The DDS layer's network settings (common/include/imp/dds/participant.hpp) without a network:
// interface specs resolved against a given list of interfaces, address lists, and the
// configuration errors (exit 2 in the services) that name what was given and what exists.
// The last tests build real participants on loopback only.
#include "imp/common/json_config.hpp"
#include "imp/dds/participant.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

using namespace imp::dds;
using imp::config::ConfigError;

namespace {

const std::vector<HostInterface> kHost = {
    {"lo", "127.0.0.1", 8}, {"eth0", "172.16.5.9", 20}, {"imp0", "10.77.0.3", 24}};

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

// Sets an environment variable for the scope.
struct ScopedEnv {
  ScopedEnv(const char* name, const char* value) : name_(name) { ::setenv(name, value, 1); }
  ~ScopedEnv() { ::unsetenv(name_); }
  const char* name_;
};

}  // namespace

TEST(DdsNetwork, AnInterfaceIsNamedByNameAddressOrSubnet) {
  EXPECT_EQ(resolve_interface("imp0", kHost, "x"), "10.77.0.3");
  EXPECT_EQ(resolve_interface("10.77.0.3", kHost, "x"), "10.77.0.3");
  EXPECT_EQ(resolve_interface("10.77.0.0/24", kHost, "x"), "10.77.0.3");
  EXPECT_EQ(resolve_interface("172.16.0.0/16", kHost, "x"), "172.16.5.9");
  EXPECT_EQ(resolve_interface("lo", kHost, "x"), "127.0.0.1");
}

TEST(DdsNetwork, DatagramsOnANetworkInterfaceFitItsMtu) {
  EXPECT_EQ(udp_message_limit(1500), 1472u);  // Ethernet
  EXPECT_EQ(udp_message_limit(1420), 1392u);  // WireGuard's default
  EXPECT_EQ(udp_message_limit(9000), 8972u);  // jumbo frames
  EXPECT_EQ(udp_message_limit(0), 1472u);     // unknown: as Ethernet
  EXPECT_EQ(udp_message_limit(100), 548u);    // never below IPv4's guaranteed 576
  EXPECT_EQ(udp_message_limit(65536), 65500u);  // never above Fast DDS's own limit
}

TEST(DdsNetwork, TheHostsInterfacesCarryTheirMtu) {
  std::ifstream in("/sys/class/net/lo/mtu");
  int want = 0;
  if (!(in >> want)) GTEST_SKIP() << "no /sys/class/net/lo/mtu on this host";
  bool seen = false;
  for (const auto& i : host_interfaces()) {
    if (i.name != "lo") continue;
    EXPECT_EQ(i.mtu, want);
    seen = true;
  }
  EXPECT_TRUE(seen) << describe(host_interfaces());
}

TEST(DdsNetwork, AnInterfaceThatIsNotHereNamesItAndListsWhatIs) {
  const std::string e =
      error_of([] { resolve_interface("10.99.0.0/24", kHost, "IMP_DDS_INTERFACE='10.99.0.0/24'"); });
  EXPECT_NE(e.find("IMP_DDS_INTERFACE='10.99.0.0/24'"), std::string::npos) << e;
  EXPECT_NE(e.find("matches no interface of this host"), std::string::npos) << e;
  EXPECT_NE(e.find("imp0 10.77.0.3/24"), std::string::npos) << e;
  EXPECT_NE(e.find("lo 127.0.0.1/8"), std::string::npos) << e;
  EXPECT_NE(error_of([] { resolve_interface("wlan0", kHost, "f"); }), "");
  EXPECT_NE(error_of([] { resolve_interface("10.77.0.0/33", kHost, "f"); }).find("not a subnet"),
            std::string::npos);
  EXPECT_NE(error_of([] { resolve_interface("10.77.0.0/x", kHost, "f"); }).find("not a subnet"),
            std::string::npos);
}

TEST(DdsNetwork, PeersAndServersPickTheInterfaceOnTheirSubnet) {
  EXPECT_EQ(interface_towards("10.77.0.1", kHost), "10.77.0.3");
  EXPECT_EQ(interface_towards("127.0.0.1", kHost), "127.0.0.1");
  EXPECT_EQ(interface_towards("192.168.1.1", kHost), "");
  EXPECT_EQ(interface_towards("not-an-address", kHost), "");
}

TEST(DdsNetwork, AddressListsWithOptionalPorts) {
  const auto a = parse_addresses(" 10.77.0.1:11811, 10.77.0.2 ;127.0.0.1:7400", "f");
  ASSERT_EQ(a.size(), 3u);
  EXPECT_EQ(a[0].host, "10.77.0.1");
  EXPECT_EQ(a[0].port, 11811);
  EXPECT_EQ(a[1].host, "10.77.0.2");
  EXPECT_EQ(a[1].port, 0);
  EXPECT_EQ(a[2].port, 7400);
  EXPECT_EQ(parse_addresses("localhost:5", "f").at(0).host, "127.0.0.1");
  EXPECT_NE(error_of([] { parse_addresses("10.0.0.1:0", "IMP_DDS_PEERS"); }).find("1..65535"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_addresses("10.0.0.1:99999", "f"); }), "");
  EXPECT_NE(error_of([] { parse_addresses("10.0.0.1:abc", "f"); }), "");
  EXPECT_NE(error_of([] { parse_addresses(" , ", "f"); }).find("got nothing"), std::string::npos);
  EXPECT_NE(error_of([] { parse_addresses("no.such.host.invalid", "f"); }), "");
}

TEST(DdsNetwork, DomainsGetPartitionsOfTheirOwn) {
  EXPECT_EQ(domain_partition(5), "imp.domain.5");
  EXPECT_NE(domain_partition(5), domain_partition(6));
}

TEST(DdsNetwork, ANodeOnAnInterfaceThatIsNotHereIsAConfigError) {
  ScopedEnv env("IMP_DDS_INTERFACE", "10.254.254.0/24");
  const std::string e = error_of([] { Node node(DdsConfig{0, "", "t"}); });
  EXPECT_NE(e.find("IMP_DDS_INTERFACE='10.254.254.0/24'"), std::string::npos) << e;
  EXPECT_NE(e.find("lo 127.0.0.1"), std::string::npos) << e;
  // The flag wins over the variable, and is named as the flag.
  DdsConfig c{0, "", "t"};
  c.interface = "nope0";
  const std::string f = error_of([&] { Node node(c); });
  EXPECT_NE(f.find("--dds-interface 'nope0'"), std::string::npos) << f;
}

TEST(DdsNetwork, AProfileWhitelistingAnAddressThatIsNotHereIsAConfigError) {
  const auto file = std::filesystem::temp_directory_path() / "imp-dds-network-test.xml";
  std::ofstream(file) << R"(<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles"><profiles>
  <transport_descriptors><transport_descriptor>
    <transport_id>udp_elsewhere</transport_id><type>UDPv4</type>
    <interfaceWhiteList><address>10.254.254.7</address></interfaceWhiteList>
  </transport_descriptor></transport_descriptors>
  <participant profile_name="imp"><rtps>
    <userTransports><transport_id>udp_elsewhere</transport_id></userTransports>
    <useBuiltinTransports>false</useBuiltinTransports>
  </rtps></participant>
</profiles></dds>)";
  const std::string e = error_of([&] { Node node(DdsConfig{0, file.string(), "t"}); });
  std::filesystem::remove(file);
  EXPECT_NE(e.find("10.254.254.7"), std::string::npos) << e;
  EXPECT_NE(e.find("matches no interface of this host"), std::string::npos) << e;
}

TEST(DdsNetwork, LoopbackPeersGiveALoopbackNodeWithoutPartition) {
  DdsConfig c{0, "", "t"};
  c.peers = "127.0.0.1";
  Node node(c);
  EXPECT_FALSE(node.loopback_only());
  EXPECT_EQ(node.partition(), "");
  EXPECT_NE(node.network().find("interface 127.0.0.1"), std::string::npos) << node.network();
  EXPECT_NE(node.network().find("peers 127.0.0.1"), std::string::npos) << node.network();
}

TEST(DdsNetwork, ADiscoveryServerPutsTheNodeInItsDomainsPartition) {
  DdsConfig c{7, "", "t"};
  c.discovery_server = "127.0.0.1:14999";  // no server needs to run to build the node
  Node node(c);
  EXPECT_EQ(node.partition(), "imp.domain.7");
  eprosima::fastdds::dds::PublisherQos pq;
  node.publisher()->get_qos(pq);
  EXPECT_EQ(pq.partition().names(), std::vector<std::string>{"imp.domain.7"});
  eprosima::fastdds::dds::SubscriberQos sq;
  node.subscriber()->get_qos(sq);
  EXPECT_EQ(sq.partition().names(), std::vector<std::string>{"imp.domain.7"});
}

// Fast DDS 2.9 has no secure discovery server: measured, secured clients never matched through
// one and both sides aborted on an assertion inside Fast DDS. The combination is refused
// before any participant exists, naming both settings.
TEST(DdsNetwork, SecurityWithADiscoveryServerIsRefusedAsAConfigurationError) {
  namespace fs = std::filesystem;
  const fs::path ks = fs::temp_directory_path() / ("imp-ks-ds-" + std::to_string(::getpid()));
  fs::create_directories(ks / "public");
  fs::create_directories(ks / "identities" / "t");
  for (const fs::path& f : {ks / "public" / "ca.cert.pem", ks / "public" / "governance.p7s",
                           ks / "identities" / "t" / "cert.pem", ks / "identities" / "t" / "key.pem",
                           ks / "identities" / "t" / "permissions.p7s"}) {
    std::ofstream(f) << "x";  // only looked for: the refusal comes before they are read
  }
  DdsConfig c{7, "", "t"};
  c.discovery_server = "127.0.0.1:14999";
  c.security = ks.string();
  const std::string why = error_of([&] { Node node(c); });
  fs::remove_all(ks);
  EXPECT_NE(why.find("DDS-Security"), std::string::npos) << why;
  EXPECT_NE(why.find("discovery server 127.0.0.1:14999"), std::string::npos) << why;
  EXPECT_NE(why.find("2.10"), std::string::npos) << why;
}
