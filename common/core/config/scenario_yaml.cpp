// Reading a scenario (a file, a text or one --set override) and writing it back: the YAML
// documents around the schema (scenario_schema.cpp), which does the key-by-key work.
#include "core/config/scenario_yaml.hpp"

#include <yaml-cpp/depthguard.h>  // YAML::DeepRecursion
#include <yaml-cpp/yaml.h>

#include <charconv>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <system_error>
#include <vector>

#include "core/base/config_error.hpp"
#include "core/config/field_text.hpp"
#include "core/config/scenario_schema.hpp"
#include "core/config/yaml_fields.hpp"

namespace ddmr::core {

using field_text::indexed;
using field_text::join;
using yaml_fields::got;
using yaml_fields::read_mapping;
using yaml_fields::write_mapping;

namespace {

std::string yaml_error(const YAML::Exception& e) {
  if (e.mark.is_null()) return e.msg;
  return "line " + std::to_string(e.mark.line + 1) + ", column " + std::to_string(e.mark.column + 1) + ": " +
         e.msg;
}

// The root node -> a validated Scenario. `default_name` applies when "name" is absent.
// The scenario a YAML tree describes, every value type-checked; validate() is the caller's.
Scenario read_root(const YAML::Node& root, const std::string& source, const std::string& default_name) {
  if (root.IsNull()) {
    throw ConfigError("scenario", source + " is empty; it must be a mapping with at least the keys " +
                                      "design, reference_model, links, commands and duration");
  }
  if (!root.IsMap()) throw ConfigError("scenario", "the top level of " + source + " must be a mapping" + got(root));
  Scenario s;
  s.name = default_name;
  try {
    read_mapping(root, "", scenario_table(), s);
  } catch (const YAML::Exception& e) {  // defensive: the readers check types before use
    throw ConfigError("scenario", source + ": " + yaml_error(e));
  }
  if (!root["output"]) s.output = "out/" + s.name;
  return s;
}

Scenario from_root(const YAML::Node& root, const std::string& source, const std::string& default_name) {
  Scenario s = read_root(root, source, default_name);
  s.validate();
  return s;
}

// A value as one line of an error message: control characters shown as escapes.
std::string one_line(const std::string& text) {
  std::string out;
  for (const char c : text) {
    if (c == '\n') {
      out += "\\n";
    } else if (c == '\t') {
      out += "\\t";
    } else if (static_cast<unsigned char>(c) < 0x20) {
      out += '?';
    } else {
      out += c;
    }
  }
  return out;
}

// One YAML document; syntax errors become ConfigError(`field`) with line and column.
YAML::Node load_document(const std::string& text, const std::string& field, const std::string& what) {
  if (text.size() > kMaxScenarioBytes) {
    throw ConfigError(field, what + " is " + std::to_string(text.size()) + " bytes; at most " +
                                 std::to_string(kMaxScenarioBytes) + " (1 MiB) are accepted");
  }
  std::vector<YAML::Node> docs;
  try {
    docs = YAML::LoadAll(text);
  } catch (const YAML::DeepRecursion& e) {  // its own message is "bad file"
    throw ConfigError(field, what + " is not valid YAML: line " + std::to_string(e.mark.line + 1) + ", column " +
                                 std::to_string(e.mark.column + 1) +
                                 ": lists or mappings nested too deeply for the YAML reader (a scenario nests at "
                                 "most 5 levels)");
  } catch (const YAML::Exception& e) {
    throw ConfigError(field, what + " is not valid YAML: " + yaml_error(e));
  }
  if (docs.size() > 1) {
    throw ConfigError(field, what + " holds " + std::to_string(docs.size()) + " YAML documents; expected one");
  }
  return docs.empty() ? YAML::Node() : docs.front();
}

Scenario parse_named(const std::string& yaml_text, const std::string& source, const std::string& default_name) {
  return from_root(load_document(yaml_text, "scenario", source), source, default_name);
}

// "commands.heading[1].at" -> {commands, -}, {heading, 1}, {at, -}.
struct KeyPart {
  std::string name;
  bool has_index = false;
  std::size_t index = 0;
};

std::vector<KeyPart> split_key(const std::string& key) {
  const std::string field = key.empty() ? "override" : key;
  const std::string rule = "is not a valid key: use dotted names such as links.tau_up or commands.heading[0].at";
  std::vector<KeyPart> parts;
  std::size_t begin = 0;
  while (true) {
    const std::size_t dot = key.find('.', begin);
    const std::string segment = key.substr(begin, dot == std::string::npos ? std::string::npos : dot - begin);
    KeyPart part;
    const std::size_t bracket = segment.find('[');
    part.name = segment.substr(0, bracket);
    if (part.name.empty()) throw ConfigError(field, rule);
    if (bracket != std::string::npos) {
      const std::string digits = segment.substr(bracket + 1, segment.size() - bracket - 2);
      const char* end = digits.data() + digits.size();
      const auto [ptr, ec] = std::from_chars(digits.data(), end, part.index);
      if (segment.back() != ']' || digits.empty() || ec != std::errc() || ptr != end) {
        throw ConfigError(field, rule);
      }
      part.has_index = true;
    }
    parts.push_back(part);
    if (dot == std::string::npos) break;
    begin = dot + 1;
  }
  return parts;
}

// Puts `value` at `parts` under `root`, creating missing mappings: an unknown name is
// then reported by the re-parse, with its suggestion, exactly as in a file.
void set_at(YAML::Node root, const std::vector<KeyPart>& parts, const YAML::Node& value) {
  YAML::Node cur = root;
  std::string path;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const KeyPart& part = parts[i];
    const bool last = i + 1 == parts.size();
    if (!cur.IsMap()) throw ConfigError(path, "is not a section; it has no key '" + part.name + "'");
    path = join(path, part.name);
    if (last && !part.has_index) {
      cur[part.name] = value;
      return;
    }
    if (!cur[part.name]) cur[part.name] = YAML::Node(YAML::NodeType::Map);
    // Node assignment would overwrite the referenced node; reset() rebinds the handle.
    YAML::Node next = cur[part.name];
    cur.reset(next);
    if (part.has_index) {
      if (!cur.IsSequence() || part.index >= cur.size()) {
        throw ConfigError(path, "has no item [" + std::to_string(part.index) + "] to override");
      }
      path = indexed(path, part.index);
      if (last) {
        cur[part.index] = value;
        return;
      }
      YAML::Node item = cur[part.index];
      cur.reset(item);
    }
  }
}

}  // namespace

// ---------------------------------------------------------------------------

Scenario parse_scenario(const std::string& yaml_text, const std::string& source) {
  return parse_named(yaml_text, source, "scenario");
}

Scenario load_scenario(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw ConfigError("scenario", "cannot read '" + path + "': a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError("scenario", "cannot read '" + path + "'");
  // At most one byte past the limit is read (a pipe or /dev/zero has no size to ask for).
  std::string text(kMaxScenarioBytes + 1, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  if (in.bad()) throw ConfigError("scenario", "cannot read '" + path + "'");
  text.resize(static_cast<std::size_t>(in.gcount()));
  if (text.size() > kMaxScenarioBytes) {
    throw ConfigError("scenario", "'" + path + "' is larger than " + std::to_string(kMaxScenarioBytes) +
                                      " bytes (1 MiB), the most a scenario file may have");
  }
  std::string stem = std::filesystem::path(path).stem().string();
  return parse_named(text, path, stem.empty() ? "scenario" : stem);
}

void apply_overrides(Scenario& scenario, const std::vector<std::pair<std::string, std::string>>& overrides) {
  YAML::Node root = YAML::Load(to_yaml(scenario));
  for (const auto& [key, value] : overrides) {
    const std::vector<KeyPart> parts = split_key(key);
    // The value is YAML too, so "0.45", "[0.04, 0.05, 0.06]" and "{tau_up: 0.1, tau_down: 0}"
    // all work and meet the same type checks as in a file.
    const std::string shown = value.size() > 60 ? value.substr(0, 60) + "..." : value;  // one short line
    const YAML::Node parsed = load_document(value, key, "the value '" + one_line(shown) + "'");
    set_at(root, parts, parsed);
    read_root(root, "the override of " + key, scenario.name);  // its type, as it is set
  }
  // The rules between fields once all are set: --set a=.. --set b=.. in either order.
  Scenario result = from_root(root, "the overrides", scenario.name);
  scenario = std::move(result);  // only on success: a rejected override leaves the scenario as it was
}

void apply_override(Scenario& scenario, const std::string& key, const std::string& value) {
  apply_overrides(scenario, {{key, value}});
}

std::string to_yaml(const Scenario& scenario) {
  YAML::Emitter e;
  e.SetIndent(2);
  write_mapping(e, scenario_table(), scenario);
  if (!e.good()) throw std::logic_error("to_yaml: " + e.GetLastError());
  return std::string(e.c_str()) + "\n";
}

}  // namespace ddmr::core
