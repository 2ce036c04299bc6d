#pragma once
// Where a node's DDS settings come from. Each rule lives in one function:
//   domain id:      --domain, else $DDMR_DOMAIN_ID, else the scenario's run.domain_id, else 0
//   profiles file:  --dds-profiles, else $DDMR_DDS_PROFILES, else deploy/dds/profiles.xml
#include <cstdint>
#include <cstdlib>
#include <optional>
#include <stdexcept>
#include <string>

namespace ddmr::dds {

inline constexpr const char* kDomainIdEnv = "DDMR_DOMAIN_ID";
inline constexpr const char* kProfilesEnv = "DDMR_DDS_PROFILES";
inline constexpr long long kMaxDomainId = 232;  // largest id whose RTPS ports fit in 16 bits

// Any failure to set up or use the DDS layer; the message names the step and the cause.
class DdsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Whether an environment value is given: set and not empty (an empty one counts as unset).
inline bool is_set(const char* env_value) { return env_value != nullptr && *env_value != '\0'; }

// The domain id to use. `env_value` is the content of $DDMR_DOMAIN_ID (nullptr or empty:
// unset). Throws core::ConfigError naming the source ("--domain", "DDMR_DOMAIN_ID",
// "run.domain_id") unless the chosen value is an integer in [0, 232].
std::uint32_t resolve_domain_id(std::optional<long long> flag, std::optional<long long> scenario,
                                const char* env_value = std::getenv(kDomainIdEnv));

// The XML profiles file to load. An empty `flag` or `env_value` counts as unset. The file
// is not opened here: Participant checks that it exists and holds every profile.
std::string resolve_profiles_path(const std::string& flag, const char* env_value = std::getenv(kProfilesEnv));

// The built-in default (set at configure time, DDMR_DDS_PROFILES_DEFAULT).
std::string default_profiles_path();

}  // namespace ddmr::dds
