#include "core/config/scenario_yaml.hpp"

#include <yaml-cpp/depthguard.h>  // YAML::DeepRecursion
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <system_error>
#include <type_traits>

#include "core/base/config_error.hpp"
#include "core/config/field_text.hpp"

namespace ddmr::core {

using namespace field_text;

// ---------------------------------------------------------------------------
// The YAML schema: one table of fields per section. Each field knows its key, whether
// it is required, how to read its node into the struct and how to write it back, so
// unknown-key detection, suggestions and to_yaml all follow from the tables. A new
// section is a new table plus one `section(...)` line in the Scenario table.

namespace {

// How a node is shown in "(got ...)": short, and never the whole of a garbage input.
std::string describe(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Null:
      return "nothing";
    case YAML::NodeType::Sequence:
      return "a list";
    case YAML::NodeType::Map:
      return "a mapping";
    case YAML::NodeType::Scalar: {
      std::string text = n.Scalar();
      if (text.size() > 40) text = text.substr(0, 40) + "...";
      return (n.Tag() == "!" ? "the quoted string \"" + text + "\"" : "'" + text + "'");
    }
    default:
      return "an undefined value";
  }
}

std::string got(const YAML::Node& n) { return " (got " + describe(n) + ")"; }

// A quoted or !!str-tagged scalar is a string even when it looks like a number: the
// file says "text" and a number field should not silently accept it.
bool is_plain_scalar(const YAML::Node& n) {
  return n.IsScalar() && n.Tag() != "!" && n.Tag() != "tag:yaml.org,2002:str";
}

// Optimal string alignment distance (Levenshtein plus adjacent transpositions, so
// "tua_up" is one edit from "tau_up"), case-insensitive.
std::size_t edit_distance(const std::string& a, const std::string& b) {
  auto lower = [](char c) { return static_cast<char>(std::tolower(static_cast<unsigned char>(c))); };
  const std::size_t n = a.size(), m = b.size();
  std::vector<std::vector<std::size_t>> d(n + 1, std::vector<std::size_t>(m + 1));
  for (std::size_t i = 0; i <= n; ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= m; ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= n; ++i) {
    for (std::size_t j = 1; j <= m; ++j) {
      const std::size_t cost = lower(a[i - 1]) == lower(b[j - 1]) ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && lower(a[i - 1]) == lower(b[j - 2]) && lower(a[i - 2]) == lower(b[j - 1])) {
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
      }
    }
  }
  return d[n][m];
}

// The closest candidate, or "" when none is close enough to be a plausible typo: at
// most 2 edits (a quarter of the name for long names) and fewer edits than letters,
// else a candidate that starts with the name (or the other way round).
std::string nearest(const std::string& name, const std::vector<std::string>& candidates) {
  if (name.size() > 64) return "";  // garbage keys: no suggestion, and no quadratic cost
  std::string best;
  std::size_t best_distance = std::numeric_limits<std::size_t>::max();
  for (const std::string& c : candidates) {
    const std::size_t dist = edit_distance(name, c);
    const std::size_t limit = std::max<std::size_t>(2, c.size() / 4);
    if (dist <= limit && dist < c.size() && dist < best_distance) {
      best = c;
      best_distance = dist;
    }
  }
  // A shortened or lengthened name ("inner" for "inner_loop", "operating" for
  // "operating_point") is far in edits but plainly meant.
  if (best.empty() && name.size() >= 4) {
    for (const std::string& c : candidates) {
      const std::string& shorter = name.size() < c.size() ? name : c;
      const std::string& longer = name.size() < c.size() ? c : name;
      if (shorter.size() >= 4 && longer.compare(0, shorter.size(), shorter) == 0) return c;
    }
  }
  return best;
}

std::string comma_list(const std::vector<std::string>& words) {
  std::string out;
  for (const std::string& w : words) out += (out.empty() ? "" : ", ") + w;
  return out;
}

// --- scalar readers: each throws ConfigError(path, rule (got ...)) ---------------

double read_number(const YAML::Node& n, const std::string& path) {
  if (!is_plain_scalar(n)) throw ConfigError(path, "must be a number" + got(n));
  std::string text = n.Scalar();
  static const char* const kNonFinite[] = {".inf", ".Inf", ".INF", "+.inf", "+.Inf", "+.INF", "-.inf",
                                           "-.Inf", "-.INF", ".nan", ".NaN", ".NAN"};
  for (const char* word : kNonFinite) {
    if (text == word) throw ConfigError(path, "must be a finite number" + got(n));
  }
  if (!text.empty() && text.front() == '+') text.erase(0, 1);  // YAML allows "+1.5"; from_chars does not
  double v = 0.0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, v, std::chars_format::general);
  if (ec == std::errc::result_out_of_range) throw ConfigError(path, "must be a finite number" + got(n));
  if (ec != std::errc() || ptr != end) throw ConfigError(path, "must be a number" + got(n));
  // from_chars also reads "inf" and "nan", which YAML itself would call strings.
  if (!std::isfinite(v)) throw ConfigError(path, "must be a finite number" + got(n));
  return v;
}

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

std::string read_text(const YAML::Node& n, const std::string& path) {
  if (!n.IsScalar()) throw ConfigError(path, "must be a string" + got(n));
  return n.Scalar();
}

// Before a list is read item by item (a million torque pulses took minutes and GBs).
void require_list_length(const YAML::Node& n, const std::string& path) {
  if (n.size() > kMaxListItems) {
    throw ConfigError(path, "has " + std::to_string(n.size()) + " items; a list may have at most " +
                                std::to_string(kMaxListItems));
  }
}

std::vector<double> read_numbers(const YAML::Node& n, const std::string& path) {
  if (!n.IsSequence()) throw ConfigError(path, "must be a list of numbers" + got(n));
  require_list_length(n, path);
  std::vector<double> out;
  std::size_t i = 0;
  for (const YAML::Node& item : n) out.push_back(read_number(item, indexed(path, i++)));
  return out;
}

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

void emit_number(YAML::Emitter& e, double v) { e << format_double(v); }

void emit_numbers(YAML::Emitter& e, const std::vector<double>& values) {
  e << YAML::Flow << YAML::BeginSeq;
  for (double v : values) emit_number(e, v);
  e << YAML::EndSeq;
}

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
      const std::string field = join(path, key);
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
    const std::string field = join(path, f.key);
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
    read_mapping(node, indexed(path, i++), table, item);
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

// --- field builders: one line per key in the tables below -------------------------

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

// --- the tables -----------------------------------------------------------------

const Table<RobotParams>& robot_table() {
  using R = RobotParams;
  static const Table<R> t = {
      number("wheel_radius", &R::wheel_radius),
      number("half_track", &R::half_track),
      number("chassis_mass", &R::chassis_mass),
      number("wheel_mass", &R::wheel_mass),
      number("com_offset", &R::com_offset),
      number("chassis_inertia", &R::chassis_inertia),
      number("wheel_axle_inertia", &R::wheel_axle_inertia),
      number("wheel_diameter_inertia", &R::wheel_diameter_inertia),
      number("armature_resistance", &R::armature_resistance),
      number("armature_inductance", &R::armature_inductance),
      number("torque_constant", &R::torque_constant),
      number("back_emf_constant", &R::back_emf_constant),
      number("viscous_friction", &R::viscous_friction),
  };
  return t;
}

const Table<InnerTuning>& inner_table() {
  static const Table<InnerTuning> t = {
      number("lambda01", &InnerTuning::lambda01),
      number("lambda11", &InnerTuning::lambda11),
  };
  return t;
}

const Table<DesignParams>& design_table() {
  using D = DesignParams;
  static const Table<D> t = {
      number("chi1", &D::chi1, Need::kRequired),
      number("chi2", &D::chi2, Need::kRequired),
      number("chi3", &D::chi3, Need::kRequired),
      number("k2", &D::k2, Need::kRequired),
  };
  return t;
}

// Which form to_yaml writes: exactly the keys the user would have written (a mixed
// struct writes both, so the round trip reproduces its validation error).
bool by_time_constants(const ReferenceModelParams& p) {
  return !p.time_constants.empty() || (p.numerator.empty() && p.denominator.empty());
}
bool by_coefficients(const ReferenceModelParams& p) { return !p.numerator.empty() || !p.denominator.empty(); }

const Table<ReferenceModelParams>& reference_model_table() {
  using M = ReferenceModelParams;
  static const Table<M> t = {
      emitted_if(numbers("time_constants", &M::time_constants), by_time_constants),
      emitted_if(number("gain", &M::gain), by_time_constants),
      emitted_if(numbers("numerator", &M::numerator), by_coefficients),
      emitted_if(numbers("denominator", &M::denominator), by_coefficients),
  };
  return t;
}

const Table<LinkEpisode>& episode_table() {
  using E = LinkEpisode;
  static const Table<E> t = {
      word("kind", &E::kind, {{"outage", E::Kind::kOutage}, {"delay", E::Kind::kDelay}}, Need::kRequired),
      number("start", &E::start, Need::kRequired),
      number("duration", &E::duration, Need::kRequired),
      number("extra_delay", &E::extra_delay),
  };
  return t;
}

const Table<ImpairmentParams>& impairment_table() {
  using I = ImpairmentParams;
  static const Table<I> t = {
      number("delay", &I::delay),
      number("jitter", &I::jitter),
      number("delay_correlation", &I::delay_correlation),
      word("distribution", &I::distribution,
           {{"uniform", DelayDistribution::kUniform},
            {"normal", DelayDistribution::kNormal},
            {"pareto", DelayDistribution::kPareto},
            {"paretonormal", DelayDistribution::kParetoNormal}}),
      word("loss_model", &I::loss_model,
           {{"none", LossModel::kNone},
            {"bernoulli", LossModel::kBernoulli},
            {"gilbert_elliott", LossModel::kGilbertElliott},
            {"four_state", LossModel::kFourState}}),
      number("loss", &I::loss),
      number("loss_correlation", &I::loss_correlation),
      number("ge_p", &I::ge_p),
      number("ge_r", &I::ge_r),
      number("ge_h", &I::ge_h),
      number("ge_k", &I::ge_k),
      number("p13", &I::p13),
      number("p31", &I::p31),
      number("p32", &I::p32),
      number("p23", &I::p23),
      number("p14", &I::p14),
      number("duplicate", &I::duplicate),
      number("duplicate_correlation", &I::duplicate_correlation),
      number("reorder", &I::reorder),
      number("reorder_correlation", &I::reorder_correlation),
      number("reorder_delay", &I::reorder_delay),
      items("episodes", &I::episodes, episode_table()),
  };
  return t;
}

const Table<LinkDelays>& links_table() {
  static const Table<LinkDelays> t = {
      number("tau_up", &LinkDelays::tau_up, Need::kRequired),
      number("tau_down", &LinkDelays::tau_down, Need::kRequired),
      section("uplink", &LinkDelays::uplink, impairment_table()),
      section("loopback", &LinkDelays::loopback, impairment_table()),
      section("downlink", &LinkDelays::downlink, impairment_table()),
      integer("seed", &LinkDelays::seed),
  };
  return t;
}

const Table<Rates>& rates_table() {
  static const Table<Rates> t = {
      number("inner", &Rates::inner),
      number("sensor", &Rates::sensor),
      number("operator", &Rates::outer),
      number("record", &Rates::record),
      integer("plant_substeps", &Rates::plant_substeps),
  };
  return t;
}

const std::vector<Word<HoldOrder>>& hold_words() {
  static const std::vector<Word<HoldOrder>> w = {
      {"zero_order", HoldOrder::kZero}, {"first_order", HoldOrder::kFirst}, {"second_order", HoldOrder::kSecond}};
  return w;
}

const Table<Schemes>& schemes_table() {
  static const Table<Schemes> t = {
      word("inner_loop", &Schemes::inner_loop,
           {{"sample_instant", InnerLoopScheme::kSampleInstant},
            {"midpoint_prediction", InnerLoopScheme::kMidpointPrediction}}),
      word("command_hold", &Schemes::command_hold, hold_words()),
      word("heading_hold", &Schemes::heading_hold, hold_words()),
  };
  return t;
}

const Table<OperatingPoint>& operating_point_table() {
  static const Table<OperatingPoint> t = {
      number("linear_velocity", &OperatingPoint::linear_velocity),
      number("heading", &OperatingPoint::heading),
  };
  return t;
}

const Table<StepSchedule::Step>& step_table() {
  using St = StepSchedule::Step;
  static const Table<St> t = {
      number("at", &St::at, Need::kRequired),
      number("value", &St::value, Need::kRequired),
  };
  return t;
}

// A schedule is written as its list of steps ("heading: [{at, value}, ...]").
Field<Commands> schedule(const char* key, StepSchedule Commands::*m) {
  return {key, Need::kRequired,
          [m](const YAML::Node& n, const std::string& path, Commands& c) {
            read_items(n, path, step_table(), (c.*m).steps);
          },
          [m](YAML::Emitter& e, const Commands& c) { write_items(e, step_table(), (c.*m).steps); }, {}};
}

const Table<Commands>& commands_table() {
  static const Table<Commands> t = {
      schedule("linear_velocity", &Commands::linear_velocity),
      schedule("heading", &Commands::heading),
  };
  return t;
}

const Table<TorquePulse>& pulse_table() {
  static const Table<TorquePulse> t = {
      number("start", &TorquePulse::start, Need::kRequired),
      number("duration", &TorquePulse::duration, Need::kRequired),
      number("left", &TorquePulse::left),
      number("right", &TorquePulse::right),
  };
  return t;
}

const Table<Disturbances>& disturbance_table() {
  static const Table<Disturbances> t = {
      number("heading_history_offset", &Disturbances::heading_history_offset),
      items("torque_pulses", &Disturbances::torque_pulses, pulse_table()),
  };
  return t;
}

const Table<Noise>& noise_table() {
  static const Table<Noise> t = {
      number("heading_std", &Noise::heading_std),
      number("heading_rate_std", &Noise::heading_rate_std),
      integer("seed", &Noise::seed),
  };
  return t;
}

const Table<RunParams>& run_table() {
  using R = RunParams;
  static const Table<R> t = {
      word("clock", &R::clock, {{"realtime", ClockMode::kRealTime}, {"lockstep", ClockMode::kLockstep}}),
      integer("robot_id", &R::robot_id),
      integer("domain_id", &R::domain_id),
      number("release_lead", &R::release_lead),
      number("discovery_timeout", &R::discovery_timeout),
      number("start_delay", &R::start_delay),
  };
  return t;
}

const Table<ScreenParams>& screen_table() {
  using P = ScreenParams;
  static const Table<P> t = {
      number("max_abs_heading", &P::max_abs_heading),
      number("max_abs_heading_rate", &P::max_abs_heading_rate),
      number("max_abs_speed_command", &P::max_abs_speed_command),
      number("max_abs_heading_command", &P::max_abs_heading_command),
      number("max_abs_command_rate", &P::max_abs_command_rate),
      number("future_tolerance", &P::future_tolerance),
      number("stale_after", &P::stale_after),
  };
  return t;
}

const Table<WatchdogParams>& watchdog_table() {
  static const Table<WatchdogParams> t = {
      number("overdue_after", &WatchdogParams::overdue_after),
      number("grace", &WatchdogParams::grace),
      number("recover_after", &WatchdogParams::recover_after),
  };
  return t;
}

const Table<SafetyParams>& safety_table() {
  static const Table<SafetyParams> t = {
      number("voltage_limit", &SafetyParams::voltage_limit),
      section("screen", &SafetyParams::screen, screen_table()),
      section("watchdog", &SafetyParams::watchdog, watchdog_table()),
      number("stop_deceleration", &SafetyParams::stop_deceleration),
      number("reengage_time", &SafetyParams::reengage_time),
      number("heading_hold_rate", &SafetyParams::heading_hold_rate),
  };
  return t;
}

const Table<Scenario>& scenario_table() {
  using Sc = Scenario;
  static const Table<Sc> t = [] {
    Table<Sc> fields = {
        text("name", &Sc::name),
        section("robot", &Sc::robot, robot_table()),
        section("inner_loop", &Sc::inner, inner_table()),
        section("design", &Sc::design, design_table(), Need::kRequired),
        section("reference_model", &Sc::reference_model, reference_model_table(), Need::kRequired),
        section("links", &Sc::links, links_table(), Need::kRequired),
        section("rates", &Sc::rates, rates_table()),
        section("schemes", &Sc::schemes, schemes_table()),
        section("operating_point", &Sc::operating_point, operating_point_table()),
        section("commands", &Sc::commands, commands_table(), Need::kRequired),
        section("disturbance", &Sc::disturbance, disturbance_table()),
        section("noise", &Sc::noise, noise_table()),
        section("run", &Sc::run, run_table()),
        section("safety", &Sc::safety, safety_table()),
        number("duration", &Sc::duration, Need::kRequired),
        text("output", &Sc::output),
    };
    // The struct cannot tell "gain: 1" from no gain, so mixing gain into the
    // numerator/denominator form is caught here, where the keys are still visible.
    for (Field<Sc>& f : fields) {
      if (f.key != "reference_model") continue;
      f.read = [read = f.read](const YAML::Node& n, const std::string& path, Sc& s) {
        read(n, path, s);
        if (n.IsMap() && n["gain"] && !n["time_constants"]) {
          throw ConfigError(join(path, "gain"),
                            "is only used with time_constants (numerator and denominator carry their own gain)");
        }
      };
    }
    return fields;
  }();
  return t;
}

std::string yaml_error(const YAML::Exception& e) {
  if (e.mark.is_null()) return e.msg;
  return "line " + std::to_string(e.mark.line + 1) + ", column " + std::to_string(e.mark.column + 1) + ": " +
         e.msg;
}

// The root node -> a validated Scenario. `default_name` applies when "name" is absent.
Scenario from_root(const YAML::Node& root, const std::string& source, const std::string& default_name) {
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

void apply_override(Scenario& scenario, const std::string& key, const std::string& value) {
  const std::vector<KeyPart> parts = split_key(key);
  // The value is YAML too, so "0.45", "[0.04, 0.05, 0.06]" and "{tau_up: 0.1, tau_down: 0}"
  // all work and meet the same type checks as in a file.
  const std::string shown = value.size() > 60 ? value.substr(0, 60) + "..." : value;  // one short line
  const YAML::Node parsed = load_document(value, key, "the value '" + one_line(shown) + "'");
  YAML::Node root = YAML::Load(to_yaml(scenario));
  set_at(root, parts, parsed);
  // Assign only on success: a rejected override leaves the scenario as it was.
  scenario = from_root(root, "the override of " + key, scenario.name);
}

std::string to_yaml(const Scenario& scenario) {
  YAML::Emitter e;
  e.SetIndent(2);
  write_mapping(e, scenario_table(), scenario);
  if (!e.good()) throw std::logic_error("to_yaml: " + e.GetLastError());
  return std::string(e.c_str()) + "\n";
}

}  // namespace ddmr::core
