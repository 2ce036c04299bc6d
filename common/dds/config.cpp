#include "dds/config.hpp"

#include <cctype>
#include <cerrno>
#include <string>

#include "core/base/config_error.hpp"

#ifndef DDMR_DDS_PROFILES_DEFAULT
#error "DDMR_DDS_PROFILES_DEFAULT must be defined by the build (path of deploy/dds/profiles.xml)"
#endif

namespace ddmr::dds {

namespace {

std::uint32_t checked_domain_id(long long id, const char* source) {
  core::require(id >= 0 && id <= kMaxDomainId, source, "must be a DDS domain id in [0, 232]", id);
  return static_cast<std::uint32_t>(id);
}

}  // namespace

std::uint32_t resolve_domain_id(std::optional<long long> flag, std::optional<long long> scenario,
                                const char* env_value) {
  if (flag) return checked_domain_id(*flag, "--domain");
  if (is_set(env_value)) {
    // The whole string must be a decimal integer: "12x" or " 12" is a mistake, not 12.
    char* end = nullptr;
    errno = 0;
    const long long id = std::strtoll(env_value, &end, 10);
    const bool whole = !std::isspace(static_cast<unsigned char>(*env_value)) && *end == '\0' && errno == 0;
    core::require(whole, kDomainIdEnv, "must be an integer DDS domain id in [0, 232]",
                  std::string("\"") + env_value + "\"");
    return checked_domain_id(id, kDomainIdEnv);
  }
  if (scenario) return checked_domain_id(*scenario, "run.domain_id");
  return 0;
}

std::string resolve_profiles_path(const std::string& flag, const char* env_value) {
  if (!flag.empty()) return flag;
  if (is_set(env_value)) return env_value;
  return default_profiles_path();
}

std::string default_profiles_path() { return DDMR_DDS_PROFILES_DEFAULT; }

}  // namespace ddmr::dds
