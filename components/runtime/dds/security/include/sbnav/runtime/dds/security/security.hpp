#pragma once
/// @file
/// sbnav's optional DDS-Security profile: which identity a participant uses, the Fast DDS
/// properties that enable the builtin plugins (PKI-DH, Access-Permissions, AES-GCM-GMAC), and
/// a diagnosis of the identity files when Fast DDS refuses to create the participant (it only
/// says "cannot create participant"). The files are made by scripts/make-security.

#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace eprosima::fastdds::dds {
class DomainParticipantQos;
}

namespace sbnav::runtime::dds::security {

class SecurityError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The files of one identity, absolute paths.
struct Identity {
  std::string name;            ///< the component, e.g. "estimator"
  std::string identity_ca;     ///< PEM certificate of the CA of every identity
  std::string certificate;     ///< PEM certificate of this identity
  std::string private_key;     ///< PEM private key of this identity (not encrypted)
  std::string permissions_ca;  ///< PEM certificate of the CA that signs the two documents
  std::string governance;      ///< S/MIME-signed governance document
  std::string permissions;     ///< S/MIME-signed permissions document
};

/// The identity `name` in a directory laid out by scripts/make-security. Only builds paths.
Identity identity_in(const std::string& dir, const std::string& name);

/// The names of the identities in `dir` (identities/<name>/cert.pem), sorted.
std::vector<std::string> identities_in(const std::string& dir);

/// The identity of a participant in `dir`: `forced` when not empty, else the longest run of
/// "_"-separated words of `participant_name` that names an identity there, the first of equal
/// length ("estimator_ekf_auv1" uses "estimator", "sbnav_recorder" and "recorder_health"
/// "recorder", "modem_vehicle_2" "modem_vehicle"). Throws SecurityError when `dir` is not a
/// directory or no identity fits.
Identity select_identity(const std::string& dir, const std::string& forced,
                         const std::string& participant_name);

/// select_identity() from $SBNAV_SECURITY_DIR and $SBNAV_SECURITY_IDENTITY; none when
/// $SBNAV_SECURITY_DIR is unset or empty (plain DDS). Never falls back to plain DDS silently.
std::optional<Identity> identity_from_env(const std::string& participant_name);

/// Adds the properties of the builtin plugins for `id` (paths as file:// URIs).
void add_properties(const Identity& id, eprosima::fastdds::dds::DomainParticipantQos& qos);

/// Checks the files of `id` as Fast DDS will on `domain`: readable, PEM, certificates in their
/// validity, the certificate issued by the identity CA, the key matching it, both documents
/// signed by the permissions CA, a governance rule for the domain, and a permissions grant
/// whose subject_name equals the certificate subject (RFC 2253 order) and is valid now. One
/// finding per entry; empty when every check passes. Never throws.
std::vector<std::string> diagnose(const Identity& id, int domain);

/// Why Fast DDS refuses `id` a writer (`publish`) or reader on `topic`: a finding of
/// diagnose(), no governance rule for the topic, or the grant's topics; empty when the
/// documents allow it. Never throws.
std::string endpoint_refusal(const Identity& id, int domain, const std::string& topic,
                             bool publish);

/// The certificate subject as Fast DDS compares it with a grant's subject_name (RFC 2253:
/// "CN=estimator,O=sbnav,ST=Sea,C=XX"). Throws SecurityError if the file is not a certificate.
std::string certificate_subject(const std::string& certificate_file);

/// The message for a participant Fast DDS refused to create with `id`: the files and the
/// findings of diagnose(), or the remaining suspects when every check passes.
std::string creation_error(const std::string& participant_name, const Identity& id, int domain);

}  // namespace sbnav::runtime::dds::security
