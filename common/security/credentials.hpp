#pragma once
// Checks a participant's DDS-Security credential files before any DDS entity is made:
// Fast DDS 2.9.1's builtin plugins (PKI-DH, Access-Permissions) refuse bad files at
// participant creation with an empty or a generic error ("Cannot create participant due
// to initialization error"), and a signed permissions document that is just <dds/>
// crashes them. This check reads the same files the same way (same OpenSSL calls and
// flags, same subject-name and date rules) at an injected `now`, and names file and rule.
#include <chrono>
#include <stdexcept>
#include <string>

namespace ddmr::security {

// The files of one participant's DDS-Security identity and permissions (plain paths).
struct CredentialFiles {
  std::string identity_ca;     // PEM certificate of the identity CA
  std::string identity_cert;   // PEM certificate of this participant, issued by identity_ca
  std::string private_key;     // PEM private key (unencrypted) of identity_cert
  std::string permissions_ca;  // PEM certificate of the permissions CA
  std::string governance;      // governance XML, S/MIME-signed by permissions_ca
  std::string permissions;     // permissions XML, S/MIME-signed by permissions_ca
};

// Thrown with one line "<path>: <reason>", e.g.
// "/x/robot-1/cert.pem: expired on 2026-01-02 10:00:00 UTC".
class CredentialError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Checks everything the builtin plugins will check, and a little more, at `now`;
// throws CredentialError for the first problem. Order: identity CA, identity
// certificate, private key, permissions CA, governance, permissions.
// The <validity> dates of a permissions grant are read as Fast DDS reads them: in the
// machine's local time zone (mktime), format YYYY-MM-DDThh:mm:ss, anything after ignored.
void check_credentials(const CredentialFiles& files, std::chrono::system_clock::time_point now);

}  // namespace ddmr::security
