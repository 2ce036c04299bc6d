#pragma once
// The YAML field engine behind the scenario schema: one table of fields per section.
// Each field knows its key, whether it is required, how to read its node into the struct
// and how to write it back, so unknown-key detection, suggestions and to_yaml all follow
// from the tables (scenario_schema.cpp). Every reader throws ConfigError(path, rule
// (got ...)).
//
// Internal to common/core/config (its .cpp files and scenario_schema.hpp): it exposes
// yaml-cpp, which is private to ddmr_config (tests/core_layering_check.cmake checks both).
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cstddef>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <system_error>
#include <type_traits>
#include <utility>
#include <vector>

#include "core/base/config_error.hpp"
#include "core/config/field_text.hpp"

namespace ddmr::core::yaml_fields {

// How a node is shown in "(got ...)": short, and never the whole of a garbage input.
std::string describe(const YAML::Node& n);
std::string got(const YAML::Node& n);  // " (got <describe(n)>)"

// A quoted or !!str-tagged scalar is a string even when it looks like a number: the
// file says "text" and a number field should not silently accept it.
bool is_plain_scalar(const YAML::Node& n);

// The closest candidate, or "" when none is close enough to be a plausible typo.
std::string nearest(const std::string& name, const std::vector<std::string>& candidates);

std::string comma_list(const std::vector<std::string>& words);

// --- scalar readers: each throws ConfigError(path, rule (got ...)) ---------------

double read_number(const YAML::Node& n, const std::string& path);

template <typename T>
T read_integer(const YAML::Node& n, const std::string& path) {
  const std::string rule = std::is_signed_v<T> ? "must be an integer" : "must be a non-negative integer";
  if (!is_plain_scalar(n)) throw ConfigError(path, rule + got(n));
  std::string text = n.Scalar();
  if (!text.empty() && text.front() == '+') text.erase(0, 1);
  T v{};
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, v);
  if (ec == std::errc::result_out_of_range) {
    throw ConfigError(path, rule + " of at most " + std::to_string(std::numeric_limits<T>::max()) + got(n));
  }
  if (ec != std::errc() || ptr != end) throw ConfigError(path, rule + got(n));
  return v;
}

std::string read_text(const YAML::Node& n, const std::string& path);

// Before a list is read item by item (a million torque pulses took minutes and GBs).
void require_list_length(const YAML::Node& n, const std::string& path);

std::vector<double> read_numbers(const YAML::Node& n, const std::string& path);

template <typename E>
struct Word {
  const char* word;
  E value;
};

template <typename E>
E read_word(const YAML::Node& n, const std::string& path, const std::vector<Word<E>>& words) {
  std::vector<std::string> valid;
  for (const Word<E>& w : words) {
    if (n.IsScalar() && n.Scalar() == w.word) return w.value;
    valid.emplace_back(w.word);
  }
  std::string rule = "must be one of: " + comma_list(valid) + got(n);
  if (n.IsScalar()) {
    const std::string close = nearest(n.Scalar(), valid);
    if (!close.empty()) rule += "; did you mean '" + close + "'?";
  }
  throw ConfigError(path, rule);
}

template <typename E>
const char* word_of(E value, const std::vector<Word<E>>& words) {
  for (const Word<E>& w : words) {
    if (w.value == value) return w.word;
  }
  throw std::logic_error("scenario: enum value without a YAML word");
}

// --- emitters -----------------------------------------------------------------

void emit_number(YAML::Emitter& e, double v);
void emit_numbers(YAML::Emitter& e, const std::vector<double>& values);

// --- the field table ------------------------------------------------------------

enum class Need { kOptional, kRequired };

template <typename S>
struct Field {
  std::string key;
  Need need;
  std::function<void(const YAML::Node&, const std::string& path, S&)> read;
  std::function<void(YAML::Emitter&, const S&)> write;  // the value only
  std::function<bool(const S&)> emitted;                // empty: always written by to_yaml
};

template <typename S>
using Table = std::vector<Field<S>>;

template <typename S>
std::vector<std::string> keys_of(const Table<S>& table) {
  std::vector<std::string> keys;
  for (const Field<S>& f : table) keys.push_back(f.key);
  return keys;
}

template <typename S>
void read_mapping(const YAML::Node& n, const std::string& path, const Table<S>& table, S& out) {
  // "robot:" with nothing after it is an empty section: every key takes its default.
  if (!n.IsNull() && !n.IsMap()) throw ConfigError(path, "must be a mapping of keys" + got(n));
  const std::vector<std::string> valid = keys_of(table);
  // Unknown and repeated keys first: a typo ("tau_upp") is reported as itself, not as
  // the required key ("tau_up") it leaves missing.
  std::vector<std::string> seen;
  if (n.IsMap()) {
    for (const auto& kv : n) {
      if (!kv.first.IsScalar()) {
        throw ConfigError(path.empty() ? "scenario" : path, "keys must be names" + got(kv.first));
      }
      const std::string& key = kv.first.Scalar();
      const std::string field = field_text::join(path, key);
      if (std::find(valid.begin(), valid.end(), key) == valid.end()) {
        const std::string close = nearest(key, valid);
        throw ConfigError(field, close.empty() ? "unknown key; valid keys here: " + comma_list(valid)
                                               : "unknown key; did you mean '" + close + "'?");
      }
      if (std::find(seen.begin(), seen.end(), key) != seen.end()) throw ConfigError(field, "is given twice");
      seen.push_back(key);
    }
  }
  for (const Field<S>& f : table) {
    const std::string field = field_text::join(path, f.key);
    // (A default YAML::Node is a defined null, so absence is tested on the map itself.)
    const YAML::Node value = n.IsMap() ? n[f.key] : YAML::Node();
    if (!n.IsMap() || !value.IsDefined()) {
      if (f.need == Need::kRequired) throw ConfigError(field, "is a required key but is missing");
      continue;  // keeps the struct's default
    }
    f.read(value, field, out);
  }
}

template <typename S>
void write_mapping(YAML::Emitter& e, const Table<S>& table, const S& s, bool flow = false) {
  if (flow) e << YAML::Flow;
  e << YAML::BeginMap;
  for (const Field<S>& f : table) {
    if (f.emitted && !f.emitted(s)) continue;
    e << YAML::Key << f.key << YAML::Value;
    f.write(e, s);
  }
  e << YAML::EndMap;
}

template <typename Item>
void read_items(const YAML::Node& n, const std::string& path, const Table<Item>& table, std::vector<Item>& out) {
  if (!n.IsSequence()) throw ConfigError(path, "must be a list" + got(n));
  require_list_length(n, path);
  std::vector<Item> items;
  std::size_t i = 0;
  for (const YAML::Node& node : n) {
    Item item{};
    read_mapping(node, field_text::indexed(path, i++), table, item);
    items.push_back(item);
  }
  out = std::move(items);
}

template <typename Item>
void write_items(YAML::Emitter& e, const Table<Item>& table, const std::vector<Item>& items) {
  if (items.empty()) e << YAML::Flow;  // "[]"
  e << YAML::BeginSeq;
  for (const Item& item : items) write_mapping(e, table, item, /*flow=*/true);
  e << YAML::EndSeq;
}

// --- field builders: one line per key in the schema tables -----------------------

template <typename S>
Field<S> number(const char* key, double S::*m, Need need = Need::kOptional) {
  return {key, need, [m](const YAML::Node& n, const std::string& path, S& s) { s.*m = read_number(n, path); },
          [m](YAML::Emitter& e, const S& s) { emit_number(e, s.*m); }, {}};
}

template <typename S, typename T>
Field<S> integer(const char* key, T S::*m, Need need = Need::kOptional) {
  return {key, need,
          [m](const YAML::Node& n, const std::string& path, S& s) { s.*m = read_integer<T>(n, path); },
          [m](YAML::Emitter& e, const S& s) { e << std::to_string(s.*m); }, {}};
}

template <typename S>
Field<S> text(const char* key, std::string S::*m, Need need = Need::kOptional) {
  return {key, need, [m](const YAML::Node& n, const std::string& path, S& s) { s.*m = read_text(n, path); },
          [m](YAML::Emitter& e, const S& s) { e << s.*m; }, {}};
}

template <typename S>
Field<S> numbers(const char* key, std::vector<double> S::*m, Need need = Need::kOptional) {
  return {key, need, [m](const YAML::Node& n, const std::string& path, S& s) { s.*m = read_numbers(n, path); },
          [m](YAML::Emitter& e, const S& s) { emit_numbers(e, s.*m); }, {}};
}

template <typename S, typename E>
Field<S> word(const char* key, E S::*m, std::vector<Word<E>> words, Need need = Need::kOptional) {
  return {key, need,
          [m, words](const YAML::Node& n, const std::string& path, S& s) { s.*m = read_word(n, path, words); },
          [m, words](YAML::Emitter& e, const S& s) { e << word_of(s.*m, words); }, {}};
}

// `table` must outlive the field: the tables are function-local statics.
template <typename S, typename Sub>
Field<S> section(const char* key, Sub S::*m, const Table<Sub>& table, Need need = Need::kOptional) {
  return {key, need,
          [m, &table](const YAML::Node& n, const std::string& path, S& s) { read_mapping(n, path, table, s.*m); },
          [m, &table](YAML::Emitter& e, const S& s) { write_mapping(e, table, s.*m); }, {}};
}

template <typename S, typename Item>
Field<S> items(const char* key, std::vector<Item> S::*m, const Table<Item>& table, Need need = Need::kOptional) {
  return {key, need,
          [m, &table](const YAML::Node& n, const std::string& path, S& s) { read_items(n, path, table, s.*m); },
          [m, &table](YAML::Emitter& e, const S& s) { write_items(e, table, s.*m); }, {}};
}

template <typename S, typename F>
Field<S> emitted_if(Field<S> f, F predicate) {
  f.emitted = predicate;
  return f;
}

}  // namespace ddmr::core::yaml_fields
