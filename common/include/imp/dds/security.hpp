#pragma once
// DDS-Security for every participant by one setting (docs/security.md):
//   --dds-security DIR / IMP_DDS_SECURITY=DIR    a keystore made by deploy/security/make-keystore.sh
//   --dds-identity NAME / IMP_DDS_IDENTITY=NAME  which identity of it (default: the participant's
//                                                name, i.e. the service id, then that name
//                                                without a trailing "-<pid>": imp-ps-4242 uses
//                                                the identity imp-ps)
// The participant then authenticates with PKI-DH (DIR/identities/NAME/cert.pem, key.pem),
// is access-controlled by the signed governance (DIR/public/governance.p7s) and its signed
// permissions (DIR/identities/NAME/permissions.p7s), and encrypts with AES-GCM-GMAC.
// When DIR/public/crl.pem exists (make-keystore.sh always writes one), PKI-DH also refuses
// every certificate that CRL lists (make-keystore.sh --revoke): read once, at startup.
// Missing or unreadable files are a configuration error naming the file (exit 2).

#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>

#include <atomic>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>

namespace imp::dds {

struct SecurityFiles {
  std::string dir;          ///< the keystore
  std::string identity;     ///< the identity's name (its certificate's CN)
  std::string ca;           ///< identity and permissions CA certificate
  std::string governance;   ///< signed governance
  std::string certificate;  ///< this identity's certificate
  std::string key;          ///< its private key
  std::string permissions;  ///< its signed permissions
  std::string crl;          ///< the CA's revocation list; "" when the keystore has none
};

/// The keystore files for `participant_name`, or an empty `dir` when security is off (`dir`
/// and $IMP_DDS_SECURITY empty). `dir` / `identity` are the flags (empty: the variables).
/// Throws config::ConfigError naming the keystore, the identity or the file that is missing or
/// unreadable, and listing the identities the keystore has.
SecurityFiles resolve_security(const std::string& dir, const std::string& identity,
                               const std::string& participant_name);

/// Sets the dds.sec.* properties of the three builtin plugins (PKI-DH, Access-Permissions,
/// AES-GCM-GMAC) for `files` on `qos`, and PKI-DH's identity_crl when `files.crl` is set.
void apply_security(eprosima::fastdds::dds::DomainParticipantQos& qos, const SecurityFiles& files);

/// The CN of a subject name as Fast DDS's identity token carries it ("/O=imp/CN=physics-1") or
/// in RFC 2253 form ("CN=physics-1,O=imp"); "" when there is none.
std::string common_name(const std::string& subject);

/// The remote participants this node has discovered (authenticated ones only, under
/// security) with their authenticated identity: Fast DDS's PKI-DH checks that the identity
/// token's subject is that of the certificate the participant proved it holds, and derives the
/// participant's GUID prefix from it. Forwards every discovery callback to `next`.
class ParticipantDirectory final : public eprosima::fastdds::dds::DomainParticipantListener {
 public:
  explicit ParticipantDirectory(eprosima::fastdds::dds::DomainParticipantListener* next)
      : next_(next) {}

  /// True while the participant of this GUID prefix (24 hex digits) is discovered.
  bool present(const std::string& prefix) const;
  /// The CN of its certificate ("" when unknown or unsecured).
  std::string identity_of(const std::string& prefix) const;
  /// How many remote participants and remote writers have been discovered so far: while it
  /// grows, discovery is still going on.
  std::uint64_t discoveries() const { return discoveries_.load(); }

  void on_participant_discovery(eprosima::fastdds::dds::DomainParticipant* p,
                                eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override;
#if HAVE_SECURITY
  void onParticipantAuthentication(
      eprosima::fastdds::dds::DomainParticipant* p,
      eprosima::fastrtps::rtps::ParticipantAuthenticationInfo&& info) override;
#endif
  void on_subscriber_discovery(eprosima::fastdds::dds::DomainParticipant* p,
                               eprosima::fastrtps::rtps::ReaderDiscoveryInfo&& info) override;
  void on_publisher_discovery(eprosima::fastdds::dds::DomainParticipant* p,
                              eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override;

 private:
  eprosima::fastdds::dds::DomainParticipantListener* next_;
  mutable std::mutex mutex_;
  std::map<std::string, std::string> identities_;  ///< prefix -> CN ("" unsecured)
  std::atomic<std::uint64_t> discoveries_{0};
};

/// A GUID prefix as 24 hex digits (the first 24 of handle_hex()).
std::string prefix_hex(const eprosima::fastrtps::rtps::GuidPrefix_t& prefix);

}  // namespace imp::dds
