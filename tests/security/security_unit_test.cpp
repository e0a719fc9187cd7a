// The DDS-free parts of the security option: finding an identity in a keystore, reading a CN,
// and the learner's rule of who may speak for a worker id (worker_senders.hpp).
#include "imp/common/json_config.hpp"
#include "imp/dds/security.hpp"
#include "worker_senders.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace {

namespace fs = std::filesystem;
using imp::dds::resolve_security;
using imp::learn::WorkerSenders;

// A keystore layout with placeholder files (their content is Fast DDS's business).
class Keystore : public ::testing::Test {
 protected:
  void SetUp() override {
    ::unsetenv("IMP_DDS_SECURITY");
    ::unsetenv("IMP_DDS_IDENTITY");
    root_ = fs::temp_directory_path() / ("imp-keystore-test-" + std::to_string(::getpid()));
    fs::create_directories(root_ / "public");
    touch(root_ / "public" / "ca.cert.pem");
    touch(root_ / "public" / "governance.p7s");
    for (const char* id : {"physics-a-1", "imp-ps"}) add_identity(id);
  }
  void TearDown() override { fs::remove_all(root_); }
  static void touch(const fs::path& p) { std::ofstream(p) << "x\n"; }
  void add_identity(const std::string& id) {
    fs::create_directories(root_ / "identities" / id);
    for (const char* f : {"cert.pem", "key.pem", "permissions.p7s"}) touch(root_ / "identities" / id / f);
  }
  std::string error_of(const std::string& dir, const std::string& identity, const std::string& name) {
    try {
      resolve_security(dir, identity, name);
    } catch (const imp::config::ConfigError& e) {
      return e.what();
    }
    return "";
  }
  fs::path root_;
};

TEST(CommonName, ReadsBothSubjectForms) {
  EXPECT_EQ(imp::dds::common_name("/O=imp/CN=physics-1"), "physics-1");
  EXPECT_EQ(imp::dds::common_name("CN=physics-1,O=imp"), "physics-1");
  EXPECT_EQ(imp::dds::common_name("O=imp, CN=w2"), "w2");
  EXPECT_EQ(imp::dds::common_name("/O=imp"), "");
  EXPECT_EQ(imp::dds::common_name(""), "");
}

TEST_F(Keystore, OffWithoutDirectoryOrVariable) {
  EXPECT_TRUE(resolve_security("", "", "physics-a-1").dir.empty());
}

TEST_F(Keystore, TheVariableTurnsItOn) {
  ::setenv("IMP_DDS_SECURITY", root_.c_str(), 1);
  const auto f = resolve_security("", "", "physics-a-1");
  ::unsetenv("IMP_DDS_SECURITY");
  EXPECT_EQ(f.identity, "physics-a-1");
  EXPECT_EQ(f.key, (root_ / "identities" / "physics-a-1" / "key.pem").string());
  EXPECT_EQ(f.governance, (root_ / "public" / "governance.p7s").string());
}

TEST_F(Keystore, AToolsPidSuffixIsDroppedAndAnExplicitIdentityWins) {
  EXPECT_EQ(resolve_security(root_.string(), "", "imp-ps-4242").identity, "imp-ps");
  EXPECT_EQ(resolve_security(root_.string(), "imp-ps", "physics-a-1").identity, "imp-ps");
  ::setenv("IMP_DDS_IDENTITY", "imp-ps", 1);
  EXPECT_EQ(resolve_security(root_.string(), "", "anything").identity, "imp-ps");
  ::unsetenv("IMP_DDS_IDENTITY");
}

TEST_F(Keystore, MissingPiecesAreNamed) {
  EXPECT_NE(error_of((root_ / "nowhere").string(), "", "x").find("not a directory"), std::string::npos);
  const std::string none = error_of(root_.string(), "", "physics-b-7");
  EXPECT_NE(none.find("no identity for 'physics-b-7'"), std::string::npos) << none;
  EXPECT_NE(none.find("physics-a-1"), std::string::npos) << none;  // lists what exists
  EXPECT_NE(error_of(root_.string(), "ghost", "x").find("no identity 'ghost'"), std::string::npos);
  fs::remove(root_ / "identities" / "physics-a-1" / "key.pem");
  const std::string key = error_of(root_.string(), "", "physics-a-1");
  EXPECT_NE(key.find("key.pem"), std::string::npos) << key;
  EXPECT_NE(key.find("does not exist"), std::string::npos) << key;
}

TEST_F(Keystore, AFifoIsNotAKeyFile) {
  const fs::path key = root_ / "identities" / "physics-a-1" / "key.pem";
  fs::remove(key);
  ASSERT_EQ(::mkfifo(key.c_str(), 0600), 0);
  const std::string e = error_of(root_.string(), "", "physics-a-1");  // must not block
  EXPECT_NE(e.find("not a regular file"), std::string::npos) << e;
}

// The value of QoS property `name`, or "<unset>".
std::string property(const eprosima::fastdds::dds::DomainParticipantQos& qos, const std::string& name) {
  for (const auto& p : qos.properties().properties()) {
    if (p.name() == name) return p.value();
  }
  return "<unset>";
}

const std::string kCrlProperty = "dds.sec.auth.builtin.PKI-DH.identity_crl";

TEST_F(Keystore, TheRevocationListIsUsedWhenTheKeystoreHasOne) {
  // Without public/crl.pem (a keystore made before --revoke existed): no identity_crl, since
  // Fast DDS would refuse to create the participant with a missing one.
  auto f = resolve_security(root_.string(), "", "physics-a-1");
  EXPECT_TRUE(f.crl.empty());
  eprosima::fastdds::dds::DomainParticipantQos without;
  imp::dds::apply_security(without, f);
  EXPECT_EQ(property(without, kCrlProperty), "<unset>");
  EXPECT_NE(property(without, "dds.sec.auth.builtin.PKI-DH.identity_ca"), "<unset>");  // the rest is set

  touch(root_ / "public" / "crl.pem");
  f = resolve_security(root_.string(), "", "physics-a-1");
  EXPECT_EQ(f.crl, (root_ / "public" / "crl.pem").string());
  eprosima::fastdds::dds::DomainParticipantQos with;
  imp::dds::apply_security(with, f);
  EXPECT_EQ(property(with, kCrlProperty), "file://" + (root_ / "public" / "crl.pem").string());
}

TEST_F(Keystore, ARevocationListThatIsThereMustBeAReadableFile) {
  const fs::path crl = root_ / "public" / "crl.pem";
  fs::create_directory(crl);  // not a file: revocation must not be silently off
  std::string e = error_of(root_.string(), "", "physics-a-1");
  EXPECT_NE(e.find("crl.pem"), std::string::npos) << e;
  EXPECT_NE(e.find("not a regular file"), std::string::npos) << e;
  fs::remove(crl);
  fs::create_symlink(root_ / "public" / "gone.pem", crl);  // dangling
  e = error_of(root_.string(), "", "physics-a-1");
  EXPECT_NE(e.find("revocation list"), std::string::npos) << e;
  EXPECT_NE(e.find("does not exist"), std::string::npos) << e;
}

const auto always = [](const std::string&) { return true; };
const auto never = [](const std::string&) { return false; };

TEST(WorkerSenders, SecuredTheIdMustBeTheCertificatesName) {
  WorkerSenders s(true);
  EXPECT_EQ(s.on_status("w1", "p3", "w3", always), WorkerSenders::Status::wrong_identity);
  EXPECT_EQ(s.on_status("w1", "p1", "w1", always), WorkerSenders::Status::accepted);
  EXPECT_TRUE(s.result_from("w1", "p1"));
  EXPECT_FALSE(s.result_from("w1", "p3"));  // w3 answering as w1
  EXPECT_FALSE(s.result_from("w9", "p1"));  // an id nobody announced
  // A restarted w1 (new participant, same certificate) takes the id over.
  EXPECT_EQ(s.on_status("w1", "p1b", "w1", always), WorkerSenders::Status::accepted);
  EXPECT_TRUE(s.result_from("w1", "p1b"));
  EXPECT_FALSE(s.result_from("w1", "p1"));
  EXPECT_EQ(s.refused_statuses(), 1u);
  EXPECT_EQ(s.refused_results(), 3u);
}

TEST(WorkerSenders, UnsecuredTheFirstAnnouncerKeepsTheIdWhileItIsThere) {
  WorkerSenders s(false);
  EXPECT_EQ(s.on_status("w1", "p1", "", always), WorkerSenders::Status::accepted);
  EXPECT_EQ(s.on_status("w1", "p2", "", always), WorkerSenders::Status::id_taken);
  EXPECT_FALSE(s.result_from("w1", "p2"));
  EXPECT_TRUE(s.result_from("w1", "p1"));
  EXPECT_EQ(s.on_status("w1", "p2", "", never), WorkerSenders::Status::accepted);  // p1 left
  EXPECT_TRUE(s.result_from("w1", "p2"));
}

}  // namespace
