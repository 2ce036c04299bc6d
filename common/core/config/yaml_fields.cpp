#include "core/config/yaml_fields.hpp"

#include <cctype>
#include <cmath>

#include "core/config/scenario.hpp"  // kMaxListItems

namespace ddmr::core::yaml_fields {

using field_text::format_double;
using field_text::indexed;

namespace {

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

}  // namespace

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

bool is_plain_scalar(const YAML::Node& n) {
  return n.IsScalar() && n.Tag() != "!" && n.Tag() != "tag:yaml.org,2002:str";
}

// Close enough: at most 2 edits (a quarter of the name for long names) and fewer edits
// than letters, else a candidate that starts with the name (or the other way round).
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

// --- scalar readers -----------------------------------------------------------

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

std::string read_text(const YAML::Node& n, const std::string& path) {
  if (!n.IsScalar()) throw ConfigError(path, "must be a string" + got(n));
  return n.Scalar();
}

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

// --- emitters -----------------------------------------------------------------

void emit_number(YAML::Emitter& e, double v) { e << format_double(v); }

void emit_numbers(YAML::Emitter& e, const std::vector<double>& values) {
  e << YAML::Flow << YAML::BeginSeq;
  for (double v : values) emit_number(e, v);
  e << YAML::EndSeq;
}

}  // namespace ddmr::core::yaml_fields
