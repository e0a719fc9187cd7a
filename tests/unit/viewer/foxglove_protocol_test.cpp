#include "imp/viewer/foxglove_protocol.hpp"
#include "imp/viewer/static_files.hpp"
#include "imp/viewer/view_messages.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>

namespace fg = imp::viewer::foxglove;
using nlohmann::json;

namespace {

std::vector<fg::Channel> channels() {
  return {{1, "a", "json", "A", "{}", "jsonschema"}, {2, "b", "cdr", "B", "struct B {};", "omgidl"}};
}

TEST(FoxgloveProtocol, ServerInfoAndAdvertiseCarryTheSpecsFields) {
  const json info = json::parse(fg::server_info("imp-viewer", "42"));
  EXPECT_EQ(info["op"], "serverInfo");
  EXPECT_EQ(info["name"], "imp-viewer");
  EXPECT_TRUE(info["capabilities"].is_array());
  const json adv = json::parse(fg::advertise(channels()));
  ASSERT_EQ(adv["op"], "advertise");
  ASSERT_EQ(adv["channels"].size(), 2u);
  EXPECT_EQ(adv["channels"][1]["id"], 2);
  EXPECT_EQ(adv["channels"][1]["topic"], "b");
  EXPECT_EQ(adv["channels"][1]["encoding"], "cdr");
  EXPECT_EQ(adv["channels"][1]["schemaName"], "B");
  EXPECT_EQ(adv["channels"][1]["schemaEncoding"], "omgidl");
}

TEST(FoxgloveProtocol, MessageDataIsOpcodeSubscriptionTimeLittleEndianThenPayload) {
  const std::string f = fg::message_data(0x01020304u, 0x1122334455667788ull, "xyz");
  ASSERT_EQ(f.size(), 1u + 4 + 8 + 3);
  const unsigned char expected[] = {0x01, 0x04, 0x03, 0x02, 0x01, 0x88, 0x77, 0x66, 0x55,
                                    0x44, 0x33, 0x22, 0x11, 'x',  'y',  'z'};
  for (std::size_t i = 0; i < f.size(); ++i) {
    EXPECT_EQ(static_cast<unsigned char>(f[i]), expected[i]) << "byte " << i;
  }
}

TEST(FoxgloveProtocol, SubscribeAndUnsubscribe) {
  fg::Subscriptions s;
  EXPECT_TRUE(s.apply(R"({"op":"subscribe","subscriptions":[{"id":7,"channelId":1},{"id":8,"channelId":2}]})",
                      channels()).empty());
  EXPECT_EQ(s.on_channel(1), std::vector<std::uint32_t>{7});
  EXPECT_EQ(s.on_channel(2), std::vector<std::uint32_t>{8});
  EXPECT_TRUE(s.apply(R"({"op":"unsubscribe","subscriptionIds":[7]})", channels()).empty());
  EXPECT_TRUE(s.on_channel(1).empty());
  EXPECT_EQ(s.size(), 1u);
}

TEST(FoxgloveProtocol, BadClientFramesChangeNothingAndSayWhy) {
  fg::Subscriptions s;
  const auto ch = channels();
  EXPECT_EQ(s.apply("not json", ch).size(), 1u);
  EXPECT_EQ(s.apply("[1,2]", ch).size(), 1u);
  EXPECT_EQ(s.apply(R"({"op":"subscribe"})", ch).size(), 1u);
  EXPECT_EQ(s.apply(R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":99}]})", ch).size(), 1u);
  EXPECT_EQ(s.apply(R"({"op":"subscribe","subscriptions":[{"id":-1,"channelId":1}]})", ch).size(), 1u);
  EXPECT_EQ(s.apply(R"({"op":"subscribe","subscriptions":[{"id":4294967296,"channelId":1}]})", ch).size(), 1u);
  EXPECT_EQ(s.apply(R"({"op":"subscribe","subscriptions":[{"id":1.5,"channelId":1}]})", ch).size(), 1u);
  EXPECT_EQ(s.apply(R"({"op":"unsubscribe","subscriptionIds":[3]})", ch).size(), 1u);
  EXPECT_EQ(s.apply(std::string(fg::max_client_frame + 1, ' '), ch).size(), 1u);
  EXPECT_EQ(s.size(), 0u);
  // A subscription id in use is refused; the first stays.
  EXPECT_TRUE(s.apply(R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":1}]})", ch).empty());
  EXPECT_EQ(s.apply(R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":2}]})", ch).size(), 1u);
  EXPECT_EQ(s.on_channel(1), std::vector<std::uint32_t>{1});
  // Ops the server does not implement are ignored, as the spec allows.
  EXPECT_TRUE(s.apply(R"({"op":"getParameters","parameterNames":[]})", ch).empty());
}

TEST(FoxgloveProtocol, SubscriptionsPerClientAreBounded) {
  fg::Subscriptions s;
  json many = {{"op", "subscribe"}, {"subscriptions", json::array()}};
  for (std::uint32_t i = 0; i < fg::max_subscriptions + 5; ++i) many["subscriptions"].push_back({{"id", i}, {"channelId", 1}});
  EXPECT_EQ(s.apply(many.dump(), channels()).size(), 5u);
  EXPECT_EQ(s.size(), fg::max_subscriptions);
}

TEST(ViewerStaticFiles, OnlyFilesUnderTheRootsWithPlainNames) {
  const std::string dir = ::testing::TempDir() + "imp_viewer_static";
  std::string cmd = "mkdir -p " + dir + "/web " + dir + "/three/build";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  std::ofstream(dir + "/web/index.html") << "<html>";
  std::ofstream(dir + "/web/.hidden") << "x";
  std::ofstream(dir + "/three/build/three.module.js") << "//";
  std::ofstream(dir + "/secret.txt") << "no";
  const std::map<std::string, std::string> roots{{"/", dir + "/web"}, {"/vendor/three/", dir + "/three"}};
  EXPECT_EQ(imp::viewer::resolve_static(roots, "/"), dir + "/web/index.html");
  EXPECT_EQ(imp::viewer::resolve_static(roots, "/index.html?x=1"), dir + "/web/index.html");
  EXPECT_EQ(imp::viewer::resolve_static(roots, "/vendor/three/build/three.module.js"),
            dir + "/three/build/three.module.js");
  for (const char* bad : {"/../secret.txt", "/vendor/three/../../secret.txt", "/.hidden", "/missing.js",
                          "/web%2f..", "//etc/passwd", "relative", "/vendor/three/build", "/a b"}) {
    EXPECT_FALSE(imp::viewer::resolve_static(roots, bad)) << bad;
  }
  EXPECT_EQ(imp::viewer::content_type("x.js"), "text/javascript; charset=utf-8");
  EXPECT_EQ(imp::viewer::content_type("x.bin"), "application/octet-stream");
}

TEST(ViewerMessages, ArmMessageCarriesTheStateBitForBitAndItsDrawing) {
  const imp::physics::Scene scene = imp::physics::default_scene();
  imp::viewer::ArmStateView s;
  s.arm_id = "arm";
  s.sequence_number = 12;
  s.q = {0.1, -0.2000000000000001, 1.0 / 3.0};
  s.qd = {0.0, 0.5, -0.25};
  const json m = json::parse(imp::viewer::arm_message(scene, s));
  EXPECT_EQ(m["sequence_number"], 12);
  EXPECT_EQ(m["q"].get<std::vector<double>>(), s.q);  // exact: round-trip precision
  ASSERT_EQ(m["points"].size(), 5u);
  EXPECT_TRUE(m["energy"].is_number());
  EXPECT_EQ(m["error"], "");
  s.q = {0.1};
  const json bad = json::parse(imp::viewer::arm_message(scene, s));
  EXPECT_TRUE(bad["points"].empty());
  EXPECT_TRUE(bad["energy"].is_null());
  EXPECT_NE(bad["error"].get<std::string>().find("1 values"), std::string::npos);
}

TEST(ViewerMessages, SceneMessageHasTheArmAndThePath) {
  const imp::physics::Scene scene = imp::physics::default_scene();
  const json m = json::parse(imp::viewer::scene_message(scene, {{0, 0, 18}, {0.1, 0, 18}}));
  EXPECT_EQ(m["arms"].size(), 1u);
  EXPECT_EQ(m["arms"][0]["links"].size(), 3u);
  EXPECT_EQ(m["arms"][0]["base"]["height"], 3.0);
  EXPECT_EQ(m["path"].size(), 2u);
  EXPECT_FALSE(json::parse(imp::viewer::scene_schema, nullptr, false).is_discarded());
  EXPECT_FALSE(json::parse(imp::viewer::arm_schema, nullptr, false).is_discarded());
  EXPECT_FALSE(json::parse(imp::viewer::partner_schema, nullptr, false).is_discarded());
}

TEST(ViewerMessages, PartnerMessageCarriesTheSampleBitForBitAndRefusesWhatCannotBeDrawn) {
  imp::viewer::PartnerStateView s;
  s.arm_id = "omx";
  s.sequence_number = 7;
  s.kind = 2;
  s.position = {0.22, 1.0 / 3.0, 0.2200000000000001};
  s.velocity = {0, 0, 0};
  s.path = {0.3, 0, 0.22};
  s.anchor = {0.1, 0, 0.3};
  s.force = {2.4, 0, -1.6};
  s.spring_energy = 0.208;
  const json m = json::parse(imp::viewer::partner_message(s));
  EXPECT_EQ(m["sequence_number"], 7);
  EXPECT_EQ(m["kind"], 2);
  EXPECT_EQ(m["position"].get<std::vector<double>>(), s.position);  // exact: round-trip precision
  EXPECT_EQ(m["anchor"].get<std::vector<double>>(), s.anchor);
  EXPECT_EQ(m["error"], "");
  s.anchor = {0.1, 0};
  const json short_anchor = json::parse(imp::viewer::partner_message(s));
  EXPECT_NE(short_anchor["error"].get<std::string>().find("anchor: expected 3 finite values, got 2"),
            std::string::npos);
  s.anchor = {0.1, 0, 0.3};
  s.force = {std::nan(""), 0, 0};
  const json nan_force = json::parse(imp::viewer::partner_message(s));
  EXPECT_NE(nan_force["error"].get<std::string>().find("force"), std::string::npos);
}

}  // namespace
