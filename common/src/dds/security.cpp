#include "imp/dds/security.hpp"

#include "imp/common/json_config.hpp"

#include <fastdds/rtps/builtin/data/ParticipantProxyData.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

namespace imp::dds {
namespace {

namespace fs = std::filesystem;
using eprosima::fastrtps::rtps::ParticipantDiscoveryInfo;

std::string from_flag_or_env(const std::string& flag, const char* variable) {
  if (!flag.empty()) return flag;
  const char* env = std::getenv(variable);
  return env ? env : "";
}

// "imp-ps-4242" -> "imp-ps": tools name their participant after their pid.
std::string without_pid(const std::string& name) {
  const auto dash = name.rfind('-');
  if (dash == std::string::npos || dash + 1 == name.size()) return "";
  for (std::size_t i = dash + 1; i < name.size(); ++i) {
    if (name[i] < '0' || name[i] > '9') return "";
  }
  return name.substr(0, dash);
}

std::string identities_in(const fs::path& dir) {
  std::string out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (!e.is_directory()) continue;
    if (!out.empty()) out += ", ";
    out += e.path().filename().string();
  }
  return out.empty() ? "none" : out;
}

// A regular file this process can open: FIFOs and devices are refused (they could block).
void require_file(const fs::path& path, const std::string& what, const std::string& origin) {
  std::error_code ec;
  const auto status = fs::status(path, ec);
  if (ec || !fs::exists(status)) {
    throw config::ConfigError(origin + ": " + path.string() + " (" + what + ") does not exist");
  }
  if (!fs::is_regular_file(status)) {
    throw config::ConfigError(origin + ": " + path.string() + " (" + what + ") is not a regular file");
  }
  std::ifstream in(path);
  if (!in) throw config::ConfigError(origin + ": " + path.string() + " (" + what + ") cannot be read");
}

std::string file_uri(const std::string& path) {
  return "file://" + fs::absolute(path).lexically_normal().string();
}

}  // namespace

SecurityFiles resolve_security(const std::string& dir_flag, const std::string& identity_flag,
                               const std::string& participant_name) {
  SecurityFiles f;
  f.dir = from_flag_or_env(dir_flag, "IMP_DDS_SECURITY");
  if (f.dir.empty()) return f;
  const std::string origin = (dir_flag.empty() ? "IMP_DDS_SECURITY='" : "--dds-security '") +
                             f.dir + "'";
  const fs::path root(f.dir);
  const fs::path identities = root / "identities";
  std::error_code ec;
  if (!fs::is_directory(root, ec)) {
    throw config::ConfigError(origin + ": not a directory (make one with deploy/security/make-keystore.sh)");
  }
  const std::string wanted = from_flag_or_env(identity_flag, "IMP_DDS_IDENTITY");
  if (!wanted.empty()) {
    if (!fs::is_directory(identities / wanted, ec)) {
      throw config::ConfigError(origin + ": no identity '" + wanted + "' in " + identities.string() +
                                " (has: " + identities_in(identities) + ")");
    }
    f.identity = wanted;
  } else if (fs::is_directory(identities / participant_name, ec)) {
    f.identity = participant_name;
  } else if (const std::string base = without_pid(participant_name);
             !base.empty() && fs::is_directory(identities / base, ec)) {
    f.identity = base;
  } else {
    throw config::ConfigError(origin + ": no identity for '" + participant_name + "' in " +
                              identities.string() + " (has: " + identities_in(identities) +
                              "): give the service one of these ids (--id) or name one with "
                              "IMP_DDS_IDENTITY / --dds-identity");
  }
  const fs::path mine = identities / f.identity;
  f.ca = (root / "public" / "ca.cert.pem").string();
  f.governance = (root / "public" / "governance.p7s").string();
  f.certificate = (mine / "cert.pem").string();
  f.key = (mine / "key.pem").string();
  f.permissions = (mine / "permissions.p7s").string();
  require_file(f.ca, "the CA certificate", origin);
  require_file(f.governance, "the signed governance", origin);
  require_file(f.certificate, "identity " + f.identity + "'s certificate", origin);
  require_file(f.key, "identity " + f.identity + "'s private key", origin);
  require_file(f.permissions, "identity " + f.identity + "'s signed permissions", origin);
  // Optional, for keystores made before revocation existed; but one that is there must be
  // usable (symlink_status: a dangling link is an error too), else revocation would be off
  // without a word.
  const fs::path crl = root / "public" / "crl.pem";
  if (fs::exists(fs::symlink_status(crl, ec))) {
    f.crl = crl.string();
    require_file(f.crl, "the certificate revocation list", origin);
  }
  return f;
}

void apply_security(eprosima::fastdds::dds::DomainParticipantQos& qos, const SecurityFiles& f) {
  auto& p = qos.properties().properties();
  auto set = [&](const std::string& name, const std::string& value) {
    p.emplace_back(name, value);
  };
  const std::string pki = "dds.sec.auth.builtin.PKI-DH.";
  const std::string perm = "dds.sec.access.builtin.Access-Permissions.";
  set("dds.sec.auth.plugin", "builtin.PKI-DH");
  set(pki + "identity_ca", file_uri(f.ca));
  set(pki + "identity_certificate", file_uri(f.certificate));
  set(pki + "private_key", file_uri(f.key));
  if (!f.crl.empty()) set(pki + "identity_crl", file_uri(f.crl));
  set("dds.sec.access.plugin", "builtin.Access-Permissions");
  set(perm + "permissions_ca", file_uri(f.ca));
  set(perm + "governance", file_uri(f.governance));
  set(perm + "permissions", file_uri(f.permissions));
  set("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
}

std::string common_name(const std::string& subject) {
  // Oneline form: fields start with '/'; RFC 2253 form: fields separated by ','.
  const char separator = !subject.empty() && subject.front() == '/' ? '/' : ',';
  std::size_t start = separator == '/' ? 1 : 0;
  while (start <= subject.size()) {
    std::size_t end = subject.find(separator, start);
    if (end == std::string::npos) end = subject.size();
    std::string field = subject.substr(start, end - start);
    while (!field.empty() && field.front() == ' ') field.erase(0, 1);
    if (field.rfind("CN=", 0) == 0) return field.substr(3);
    start = end + 1;
  }
  return "";
}

std::string prefix_hex(const eprosima::fastrtps::rtps::GuidPrefix_t& prefix) {
  static const char* digits = "0123456789abcdef";
  std::string out;
  out.reserve(24);
  for (std::size_t i = 0; i < eprosima::fastrtps::rtps::GuidPrefix_t::size; ++i) {
    out += digits[(prefix.value[i] >> 4) & 0xF];
    out += digits[prefix.value[i] & 0xF];
  }
  return out;
}

bool ParticipantDirectory::present(const std::string& prefix) const {
  std::lock_guard<std::mutex> lock(mutex_);
  return identities_.count(prefix) != 0;
}

std::string ParticipantDirectory::identity_of(const std::string& prefix) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = identities_.find(prefix);
  return it == identities_.end() ? "" : it->second;
}

void ParticipantDirectory::on_participant_discovery(eprosima::fastdds::dds::DomainParticipant* p,
                                                    ParticipantDiscoveryInfo&& info) {
  try {
    const std::string prefix = prefix_hex(info.info.m_guid.guidPrefix);
    std::string cn;
#if HAVE_SECURITY
    for (const auto& property : info.info.identity_token_.properties()) {
      if (property.name() == "dds.cert.sn") cn = common_name(property.value());
    }
#endif
    std::lock_guard<std::mutex> lock(mutex_);
    switch (info.status) {
      case ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT:
        ++discoveries_;
        identities_[prefix] = cn;
        break;
      case ParticipantDiscoveryInfo::CHANGED_QOS_PARTICIPANT:
        identities_[prefix] = cn;
        break;
      case ParticipantDiscoveryInfo::REMOVED_PARTICIPANT:
      case ParticipantDiscoveryInfo::DROPPED_PARTICIPANT:
        identities_.erase(prefix);
        break;
    }
  } catch (...) {
    // Never into the middleware's thread.
  }
  if (next_) next_->on_participant_discovery(p, std::move(info));
}

#if HAVE_SECURITY
void ParticipantDirectory::onParticipantAuthentication(
    eprosima::fastdds::dds::DomainParticipant* p,
    eprosima::fastrtps::rtps::ParticipantAuthenticationInfo&& info) {
  if (next_) next_->onParticipantAuthentication(p, std::move(info));
}
#endif

void ParticipantDirectory::on_subscriber_discovery(eprosima::fastdds::dds::DomainParticipant* p,
                                                   eprosima::fastrtps::rtps::ReaderDiscoveryInfo&& info) {
  if (next_) next_->on_subscriber_discovery(p, std::move(info));
}

void ParticipantDirectory::on_publisher_discovery(eprosima::fastdds::dds::DomainParticipant* p,
                                                  eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) {
  if (info.status == eprosima::fastrtps::rtps::WriterDiscoveryInfo::DISCOVERED_WRITER) ++discoveries_;
  if (next_) next_->on_publisher_discovery(p, std::move(info));
}

}  // namespace imp::dds
