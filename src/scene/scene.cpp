// Scene loading (toml++), command-line overrides, validation and the resolved-scene record.
#include "sphflood/scene/scene.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <toml++/toml.h>

#include "sphflood/core/error.hpp"
#include "sphflood/core/text.hpp"

namespace sphflood::scene {
namespace fs = std::filesystem;

namespace {

std::vector<std::string> all_keys() {
  std::vector<std::string> keys;
  for (const auto& spec : schema()) keys.push_back(spec.key);
  return keys;
}

std::string unknown_key_message(const std::string& key, const std::string& where) {
  // Keys that earlier versions listed, with what takes their place.
  if (key == "swe.kappa")
    return where + "scene key 'swe.kappa' was never read and is gone (earlier versions used 1.2 whatever it said); the "
                   "smoothing-length factor is 'fluid.kappa'";
  std::string message = where + "unknown scene key '" + key + "'";
  const std::string suggestion = text::nearest(key, all_keys());
  if (!suggestion.empty()) message += "; did you mean '" + suggestion + "'?";
  message += " (every key is listed in docs/scene_format.md)";
  return message;
}

// Converts a toml++ node to a Value; returns false for tables and arrays.
bool to_value(const toml::node& node, Value& out) {
  if (auto v = node.value<std::int64_t>(); v && node.is_integer()) {
    out = *v;
    return true;
  }
  if (auto v = node.value<double>(); v && node.is_floating_point()) {
    out = *v;
    return true;
  }
  if (auto v = node.value<bool>()) {
    out = *v;
    return true;
  }
  if (auto v = node.value<std::string>()) {
    out = *v;
    return true;
  }
  return false;
}

std::string describe(const Value& v) {
  if (std::holds_alternative<double>(v)) return "the number " + text::format_number(std::get<double>(v));
  if (std::holds_alternative<std::int64_t>(v)) return "the integer " + std::to_string(std::get<std::int64_t>(v));
  if (std::holds_alternative<bool>(v)) return std::get<bool>(v) ? "true" : "false";
  return "the text \"" + std::get<std::string>(v) + "\"";
}

std::string toml_literal(const Value& v) {
  if (const auto* d = std::get_if<double>(&v)) {
    // Shortest text that reads back to the same double.
    char buffer[64];
    const auto result = std::to_chars(buffer, buffer + sizeof buffer, *d);
    std::string s(buffer, result.ptr);
    if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
    return s;
  }
  if (const auto* i = std::get_if<std::int64_t>(&v)) return std::to_string(*i);
  if (const auto* b = std::get_if<bool>(&v)) return *b ? "true" : "false";
  std::ostringstream out;
  out << toml::value<std::string>(std::get<std::string>(v));
  return out.str();
}

}  // namespace

Scene::Scene() {
  for (const auto& spec : schema()) {
    values_[spec.key] = spec.default_value;
    origins_[spec.key] = "default";
  }
}

void Scene::assign(const KeySpec& spec, Value value, const std::string& origin,
                   const std::string& where) {
  const std::string prefix = where + "'" + spec.key + "' ";
  const auto need = [&](const std::string& what) {
    throw InputError(prefix + "must be " + what + ", got " + describe(value) +
                     " (see docs/scene_format.md)");
  };
  const auto check_range = [&](double x) {
    // A key whose default is nan means "unset" by nan (e.g. water.level); nothing else may be.
    const auto* d = std::get_if<double>(&spec.default_value);
    if (std::isnan(x) && d && std::isnan(*d)) return;
    if (!std::isfinite(x)) need("a finite number");
    const bool low = spec.min_exclusive ? x <= spec.min : x < spec.min;
    if (low || x > spec.max) {
      std::string range = std::string(spec.min_exclusive ? "(" : "[") +
                          text::format_number(spec.min) + ", " + text::format_number(spec.max) + "]";
      throw InputError(prefix + "= " + text::format_number(x) + " is outside " + range +
                       (spec.unit.empty() || spec.unit == "-" ? "" : " " + spec.unit));
    }
  };
  switch (spec.type) {
    case KeyType::kNumber:
      if (const auto* i = std::get_if<std::int64_t>(&value)) value = static_cast<double>(*i);
      // The unit only when there is one: "a number in m", but "a number" for "-".
      if (!std::holds_alternative<double>(value))
        need(spec.unit.empty() || spec.unit == "-" ? std::string("a number") : "a number in " + spec.unit);
      check_range(std::get<double>(value));
      break;
    case KeyType::kInteger:
      if (!std::holds_alternative<std::int64_t>(value)) need("an integer");
      check_range(static_cast<double>(std::get<std::int64_t>(value)));
      break;
    case KeyType::kBoolean:
      if (!std::holds_alternative<bool>(value)) need("true or false");
      break;
    case KeyType::kWord: {
      if (!std::holds_alternative<std::string>(value)) need("one of the words listed");
      const auto& word = std::get<std::string>(value);
      bool known = false;
      for (const auto& c : spec.choices) known = known || c == word;
      if (!known) {
        std::string list;
        for (const auto& c : spec.choices) list += (list.empty() ? "" : ", ") + c;
        const std::string near = text::nearest(word, spec.choices);
        throw InputError(prefix + "cannot be \"" + word + "\": use one of " + list +
                         (near.empty() ? "" : " (did you mean \"" + near + "\"?)"));
      }
      break;
    }
    case KeyType::kPath:
      if (!std::holds_alternative<std::string>(value)) need("a path in quotes");
      break;
    case KeyType::kText:
      if (!std::holds_alternative<std::string>(value)) need("text in quotes");
      break;
    case KeyType::kNumberOrPath:
      if (const auto* i = std::get_if<std::int64_t>(&value)) value = static_cast<double>(*i);
      if (std::holds_alternative<double>(value)) {
        check_range(std::get<double>(value));
      } else if (!std::holds_alternative<std::string>(value) ||
                 std::get<std::string>(value).empty()) {
        need("a number or a raster path");
      } else {
        // A number typed as text ("0.035") is still a number.
        const auto& s = std::get<std::string>(value);
        char* end = nullptr;
        const double x = std::strtod(s.c_str(), &end);
        if (end && *end == '\0') {
          value = x;
          check_range(x);
        }
      }
      break;
  }
  values_[spec.key] = std::move(value);
  origins_[spec.key] = origin;
}

void Scene::load_file(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec))
    throw InputError("scene file '" + path.string() + "' does not exist");
  toml::table table;
  try {
    table = toml::parse_file(path.string());
  } catch (const toml::parse_error& e) {
    std::ostringstream message;
    message << "scene '" << path.string() << "' line " << e.source().begin.line << ": "
            << e.description();
    throw InputError(message.str());
  }
  const fs::path base = path.parent_path();
  const std::string file = path.string();

  // Walk the tables depth-first, joining keys with dots.
  const auto walk = [&](auto&& self, const toml::table& t, const std::string& prefix) -> void {
    for (const auto& [k, node] : t) {
      // [[source]], [[open_boundary]], [[refine_zone]], [[receptor]] and [[pollutant]] tables are
      // read by scene::load_sources, load_open_boundaries, load_refine_zones, load_receptors and
      // load_pollutants (src/scene/sources.cpp, open_boundaries.cpp, refine_zones.cpp,
      // receptors.cpp, pollutants.cpp).
      if (prefix.empty() && (k.str() == "source" || k.str() == "open_boundary" || k.str() == "refine_zone" ||
                             k.str() == "receptor" || k.str() == "pollutant"))
        continue;
      const std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
      const std::string where =
          "scene '" + file + "' line " + std::to_string(node.source().begin.line) + ": ";
      if (const auto* sub = node.as_table(); sub && !find_key(key)) {
        // A table is only a namespace if some key lives under it.
        bool is_prefix = false;
        for (const auto& spec : schema()) is_prefix = is_prefix || spec.key.rfind(key + ".", 0) == 0;
        if (!is_prefix) throw InputError(unknown_key_message(key, where));
        self(self, *sub, key);
        continue;
      }
      const KeySpec* spec = find_key(key);
      // Resolved scenes of earlier versions list swe.kappa at the value that was in effect.
      if (!spec && key == "swe.kappa" && node.template value<double>() == 1.2) continue;
      if (!spec) throw InputError(unknown_key_message(key, where));
      Value value;
      if (!to_value(node, value))
        throw InputError(where + "'" + key + "' must be a single value, not a table or array");
      // Relative paths in a scene are relative to the scene file's folder.
      if ((spec->type == KeyType::kPath || spec->type == KeyType::kNumberOrPath) &&
          std::holds_alternative<std::string>(value)) {
        const std::string& s = std::get<std::string>(value);
        char* end = nullptr;
        std::strtod(s.c_str(), &end);
        const bool numeric = !s.empty() && end && *end == '\0';
        if (!numeric && !s.empty() && fs::path(s).is_relative())
          value = (base / s).lexically_normal().string();
      }
      assign(*spec, value, file, where);
    }
  };
  walk(walk, table, "");
}

void Scene::set(const std::string& key, const std::string& text_value, const std::string& origin) {
  const KeySpec* spec = find_key(key);
  if (!spec) throw InputError(unknown_key_message(key, origin + ": "));
  Value value;
  bool parsed = false;
  if (spec->type != KeyType::kPath && spec->type != KeyType::kText) {
    try {
      const toml::table t = toml::parse("v = " + text_value);
      if (const toml::node* node = t.get("v")) parsed = to_value(*node, value);
    } catch (const toml::parse_error&) {
      parsed = false;
    }
  }
  if (!parsed) {
    // Bare words and paths need no quotes on a command line.
    std::string s = text_value;
    if (s.size() >= 2 && s.front() == '"' && s.back() == '"') s = s.substr(1, s.size() - 2);
    value = s;
  }
  assign(*spec, value, origin, origin + ": ");
}

void Scene::apply_assignment(const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == assignment.size()) {
    throw InputError("malformed --set '" + assignment +
                     "': expected key=value, e.g. --set bed.kappa=1.5");
  }
  std::string key = assignment.substr(0, eq);
  while (!key.empty() && key.back() == ' ') key.pop_back();
  set(key, assignment.substr(eq + 1), "--set " + key);
}

double Scene::number(const std::string& key) const {
  const Value& v = values_.at(key);
  if (const auto* d = std::get_if<double>(&v)) return *d;
  throw InputError("scene key '" + key + "' is not a number");
}

std::int64_t Scene::integer(const std::string& key) const { return std::get<std::int64_t>(values_.at(key)); }
bool Scene::boolean(const std::string& key) const { return std::get<bool>(values_.at(key)); }

std::string Scene::string(const std::string& key) const {
  const Value& v = values_.at(key);
  if (const auto* s = std::get_if<std::string>(&v)) return *s;
  if (const auto* d = std::get_if<double>(&v)) return text::format_number(*d, 17);
  if (const auto* i = std::get_if<std::int64_t>(&v)) return std::to_string(*i);
  return std::get<bool>(v) ? "true" : "false";
}

bool Scene::is_number(const std::string& key) const {
  return std::holds_alternative<double>(values_.at(key));
}

const std::string& Scene::origin(const std::string& key) const { return origins_.at(key); }

std::string Scene::to_toml(const std::string& header) const {
  std::ostringstream out;
  std::istringstream lines(header);
  for (std::string line; std::getline(lines, line);) out << "# " << line << '\n';
  // Top-level keys first (TOML puts everything after a [table] header into that table), then
  // one [table] per group, so that the file reads like a hand-written scene.
  std::vector<std::string> tables{""};
  for (const auto& spec : schema()) {
    const auto dot = spec.key.rfind('.');
    const std::string table = dot == std::string::npos ? "" : spec.key.substr(0, dot);
    if (std::find(tables.begin(), tables.end(), table) == tables.end()) tables.push_back(table);
  }
  for (const auto& table : tables) {
    if (!table.empty()) out << "\n[" << table << "]\n";
    for (const auto& spec : schema()) {
      const auto dot = spec.key.rfind('.');
      if ((dot == std::string::npos ? "" : spec.key.substr(0, dot)) != table) continue;
      const std::string leaf = dot == std::string::npos ? spec.key : spec.key.substr(dot + 1);
      Value value = values_.at(spec.key);
      // Record paths absolute, so the record reruns the same way from any folder.
      if ((spec.type == KeyType::kPath || spec.type == KeyType::kNumberOrPath) &&
          std::holds_alternative<std::string>(value) && !std::get<std::string>(value).empty())
        value = fs::absolute(std::get<std::string>(value)).lexically_normal().string();
      out << leaf << " = " << toml_literal(value) << "  # "
          << (spec.unit.empty() || spec.unit == "-" ? "" : spec.unit + ", ") << "from "
          << origins_.at(spec.key) << '\n';
    }
  }
  return out.str();
}

void Scene::write_resolved(const fs::path& path, const std::string& header) const {
  const fs::path temporary = path.parent_path() / ("." + path.filename().string() + ".partial");
  {
    std::ofstream out(temporary);
    out << to_toml(header);
    if (!out) throw InputError("cannot write the resolved scene to '" + path.string() + "'");
  }
  std::error_code ec;
  fs::rename(temporary, path, ec);
  if (ec) throw InputError("cannot write the resolved scene to '" + path.string() + "': " + ec.message());
}

}  // namespace sphflood::scene
