#include "dds/security.hpp"

#include <chrono>
#include <filesystem>

#include "core/base/config_error.hpp"
#include "dds/config.hpp"
#include "security/credentials.hpp"

namespace ddmr::dds {

namespace {
std::string in_dir(const SecurityOptions& s, const std::string& file) {
  return (std::filesystem::absolute(s.dir) / file).lexically_normal().string();
}
}  // namespace

const char* to_string(ProtectionLevel level) {
  switch (level) {
    case ProtectionLevel::kAuth:
      return "auth";
    case ProtectionLevel::kSign:
      return "sign";
    case ProtectionLevel::kEncrypt:
      return "encrypt";
  }
  return "?";
}

ProtectionLevel parse_protection_level(const std::string& text, const char* source) {
  for (ProtectionLevel l : {ProtectionLevel::kAuth, ProtectionLevel::kSign, ProtectionLevel::kEncrypt}) {
    if (text == to_string(l)) return l;
  }
  throw core::ConfigError(source, "must be auth, sign or encrypt (got '" + text + "')");
}

std::string SecurityOptions::identity_ca() const { return in_dir(*this, "identity_ca.pem"); }
std::string SecurityOptions::identity_certificate() const { return in_dir(*this, "cert.pem"); }
std::string SecurityOptions::private_key() const { return in_dir(*this, "key.pem"); }
std::string SecurityOptions::permissions_ca() const { return in_dir(*this, "permissions_ca.pem"); }
std::string SecurityOptions::governance() const {
  return in_dir(*this, std::string("governance-") + to_string(level) + ".p7s");
}
std::string SecurityOptions::permissions() const { return in_dir(*this, "permissions.p7s"); }

SecurityOptions resolve_security(const std::string& dir_flag, const std::string& level_flag, const char* dir_env,
                                 const char* level_env) {
  SecurityOptions s;
  s.dir = !dir_flag.empty() ? dir_flag : is_set(dir_env) ? std::string(dir_env) : std::string();
  const bool level_from_flag = !level_flag.empty();
  const std::string level = level_from_flag ? level_flag : is_set(level_env) ? std::string(level_env) : std::string();
  const char* level_source = level_from_flag ? "--security-level" : kSecurityLevelEnv;
  if (!level.empty()) {
    s.level = parse_protection_level(level, level_source);
    if (!s.enabled()) {
      throw core::ConfigError(level_source, "a protection level needs credentials: give --security DIR (or " +
                                                std::string(kSecurityEnv) + ")");
    }
  }
  if (s.enabled()) {
    std::error_code ec;
    if (!std::filesystem::is_directory(s.dir, ec))
      throw core::ConfigError(dir_flag.empty() ? kSecurityEnv : "--security", "'" + s.dir + "' is not a folder");
  }
  return s;
}

void check_credentials(const SecurityOptions& s) {
  security::CredentialFiles files;
  files.identity_ca = s.identity_ca();
  files.identity_cert = s.identity_certificate();
  files.private_key = s.private_key();
  files.permissions_ca = s.permissions_ca();
  files.governance = s.governance();
  files.permissions = s.permissions();
  try {
    security::check_credentials(files, std::chrono::system_clock::now());
  } catch (const security::CredentialError& e) {
    throw core::ConfigError("--security", e.what());
  }
}

std::vector<std::pair<std::string, std::string>> security_properties(const SecurityOptions& s) {
  const std::string auth = "dds.sec.auth.builtin.PKI-DH.";
  const std::string access = "dds.sec.access.builtin.Access-Permissions.";
  return {
      {"dds.sec.auth.plugin", "builtin.PKI-DH"},
      {auth + "identity_ca", "file://" + s.identity_ca()},
      {auth + "identity_certificate", "file://" + s.identity_certificate()},
      {auth + "private_key", "file://" + s.private_key()},
      {"dds.sec.access.plugin", "builtin.Access-Permissions"},
      {access + "permissions_ca", "file://" + s.permissions_ca()},
      {access + "governance", "file://" + s.governance()},
      {access + "permissions", "file://" + s.permissions()},
      {"dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC"},
  };
}

}  // namespace ddmr::dds
