#pragma once
// DDS-Security for a participant: which credentials, which protection level, and the
// Fast DDS properties that load the builtin plugins (PKI-DH authentication,
// Access-Permissions, AES-GCM-GMAC). The credentials are those that
// deploy/security/make-credentials.sh writes, one folder per process:
//   identity_ca.pem cert.pem key.pem permissions_ca.pem permissions.p7s governance-<level>.p7s
// Every level refuses participants that do not authenticate and enforces each process's
// permissions (which topics it may write and read, in which robot partitions); the
// levels differ in what protects the traffic itself (governance-<level>.p7s):
//   auth     nothing more: samples travel in clear and unsigned
//   sign     every submessage and the endpoint discovery carry a MAC (integrity)
//   encrypt  every submessage and the endpoint discovery are encrypted (AES-GCM)
// Participant discovery (SPDP) stays in clear at every level: DDS-Security does not
// protect it.
#include <cstdlib>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace ddmr::dds {

inline constexpr const char* kSecurityEnv = "DDMR_SECURITY";              // credentials folder
inline constexpr const char* kSecurityLevelEnv = "DDMR_SECURITY_LEVEL";  // auth | sign | encrypt

enum class ProtectionLevel { kAuth, kSign, kEncrypt };
const char* to_string(ProtectionLevel level);
// "auth" | "sign" | "encrypt"; throws core::ConfigError naming `source` otherwise.
ProtectionLevel parse_protection_level(const std::string& text, const char* source);

struct SecurityOptions {
  std::string dir;  // the process's credentials folder; empty: plain DDS, no security
  // The strongest level, the default: on one 2-core host it holds the plain run's bounds,
  // at about twice the CPU and hop latency (bench/security_cost.sh); across containers
  // less surely (docs/security.md, "In containers").
  ProtectionLevel level = ProtectionLevel::kEncrypt;
  bool enabled() const { return !dir.empty(); }

  // The files of `dir` for `level`, as absolute paths.
  std::string identity_ca() const;
  std::string identity_certificate() const;
  std::string private_key() const;
  std::string permissions_ca() const;
  std::string governance() const;
  std::string permissions() const;
};

// The options from the command line, else the environment (DDMR_SECURITY,
// DDMR_SECURITY_LEVEL); an empty flag counts as unset. A level without a folder is a
// mistake (throws core::ConfigError): it would silently run without security.
SecurityOptions resolve_security(const std::string& dir_flag, const std::string& level_flag,
                                 const char* dir_env = std::getenv(kSecurityEnv),
                                 const char* level_env = std::getenv(kSecurityLevelEnv));

// Before any DDS entity is made: every credential file is readable and consistent
// (certificates within their validity and issued by the CA, key matching certificate,
// documents signed by the permissions CA, a grant for this identity in force now).
// Throws core::ConfigError("--security", "<file>: <reason>") for the first problem.
void check_credentials(const SecurityOptions& security);

// The participant properties that load the builtin plugins with these credentials.
std::vector<std::pair<std::string, std::string>> security_properties(const SecurityOptions& security);

}  // namespace ddmr::dds
