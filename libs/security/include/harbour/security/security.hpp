#pragma once
// DDS-Security for harbour (docs/security.md): a directory holding one certificate authority, an
// identity per role, the governance document and a permissions document per role, every
// document S/MIME-signed by the CA; and the Cyclone DDS configuration fragment that makes a
// participant join as one role. OMG DDS Security 1.1 through Cyclone's built-in plugins
// (PKI-DH authentication, signed access control, AES-GCM). The certificates and signatures are
// made by the `openssl` tool, run as a child process; no DDS in this library.
//
// Layout of DIR:
//   ca.pem, ca.key                       the CA (identities and permissions), EC P-256
//   governance.xml, governance.p7s       the domain rules, and the signed copy participants load
//   ROLE/cert.pem, ROLE/key.pem          the role's identity (CN=harbour-ROLE)
//   ROLE/permissions.xml, .p7s           what the role may publish and subscribe, with validity

#include <chrono>
#include <string>
#include <string_view>
#include <vector>

namespace harbour::security {

// What one role may publish and subscribe to (DDS topic names).
struct role_rights {
    std::string role;
    std::string what; // one line for docs and messages
    std::vector<std::string> publish;
    std::vector<std::string> subscribe;
};

// Every role harbour knows: plant, nav, wave, controller, pilot, logger, dashboard, trainer, and
// operator (the CLI's run client and `harbour status`).
const std::vector<role_rights>& roles();
// The rights of `role`; throws common::input_error naming the known roles when there is none.
const role_rights& rights_of(std::string_view role);

using sys_time = std::chrono::system_clock::time_point;

// "2027-12-16T03:52:50" (UTC), the form DDS Security's validity elements need.
std::string to_dds_time(sys_time t);
// The inverse; throws common::input_error naming `what` for another form.
sys_time parse_dds_time(std::string_view text, std::string_view what);

// The governance document for domains [domain_lo, domain_hi]: no unauthenticated participants,
// join access control, protected discovery and liveliness, every topic's reads and writes under
// access control and its payload encrypted.
std::string governance_xml(int domain_lo, int domain_hi);

// The permissions document of one role for the certificate subject `subject` (RFC 2253, as
// `openssl x509 -subject -nameopt RFC2253` prints it), valid [not_before, not_after].
std::string permissions_xml(const role_rights& r, const std::string& subject, sys_time not_before,
    sys_time not_after, int domain_lo, int domain_hi);

struct init_options {
    std::vector<std::string> vessels; // recorded in the README of DIR; rights are per role
    int days = 365; // validity of certificates and permissions
    int domain_lo = 0;
    // Cyclone's parser of the security documents takes domain ids up to 230 (harbour's go to 232).
    int domain_hi = 230;
};

// Makes DIR (which must not hold a CA yet) with the CA, every role's identity and permissions,
// and the governance document. Throws common::input_error (bad DIR) or std::runtime_error (an
// openssl step failed, with its message).
void init(const std::string& dir, const init_options& o);

// Issues every role's certificate and permissions again for [now, until] with the same keys and
// CA; the governance is signed again too. Throws as init.
void renew(const std::string& dir, sys_time until);

// The Cyclone DDS XML fragment (a <Security> element, file: URIs with absolute paths) that makes
// a participant join as `role` with DIR. Checks that the files are there and that the role's
// permissions are valid now: common::input_error otherwise, naming the file and, for expired
// permissions, when they expired and the renewal command.
std::string cyclone_fragment(const std::string& dir, std::string_view role);

// A whole Cyclone configuration document for `role` (loopback, multicast off, and the fragment):
// what `harbour security config DIR ROLE` prints for a third-party DDS program.
std::string cyclone_config(const std::string& dir, std::string_view role);

// The participant configuration a harbour process uses with --security DIR: `base` (the
// CYCLONEDDS_URI value, or the shipped loopback file's URI) followed by the fragment.
std::string participant_config(
    const std::string& base, const std::string& dir, std::string_view role);

} // namespace harbour::security
