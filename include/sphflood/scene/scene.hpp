// Scene: every run setting with its unit and default; TOML file < command-line flags < --set.
#pragma once

#include <cstdint>
#include <filesystem>
#include <limits>
#include <map>
#include <string>
#include <variant>
#include <vector>

namespace sphflood::scene {

enum class KeyType {
  kNumber,        // floating point, with a unit
  kInteger,
  kBoolean,
  kWord,          // one of `choices`
  kPath,          // a file or folder; relative paths in a scene file are relative to that file
  kNumberOrPath,  // a constant or a raster (e.g. Manning n)
  kText,          // free text with its own syntax (e.g. "x,y" coordinates), checked by its user
};

using Value = std::variant<double, std::int64_t, bool, std::string>;

struct KeySpec {
  std::string key;          // dotted, e.g. "bed.kappa"
  KeyType type;
  std::string unit;         // SI unit, "-" for dimensionless, "" for words and paths
  Value default_value;
  std::string description;  // one line for docs/scene_format.md
  std::vector<std::string> choices{};  // for kWord
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_exclusive = false;
};

// All keys sphflood knows, in documentation order.
const std::vector<KeySpec>& schema();
const KeySpec* find_key(const std::string& key);

// The schema as a Markdown table (the body of docs/scene_format.md).
std::string schema_markdown();

class Scene {
 public:
  Scene();  // every key at its default

  // Reads a TOML scene; unknown keys, wrong types and out-of-range values are InputErrors that
  // name the file, the line and the nearest valid key.
  void load_file(const std::filesystem::path& path);

  // Sets a key from text as a user typed it: a TOML value (1.5, true, "a b") or a bare word.
  // `origin` says where it came from ("--set", "--dem", ...), for messages and the record.
  void set(const std::string& key, const std::string& text, const std::string& origin);

  // Parses a `--set key=value` argument.
  void apply_assignment(const std::string& assignment);

  double number(const std::string& key) const;
  std::int64_t integer(const std::string& key) const;
  bool boolean(const std::string& key) const;
  std::string string(const std::string& key) const;  // words and paths (any value as text)
  // For kNumberOrPath keys: true if the value is a number.
  bool is_number(const std::string& key) const;
  const std::string& origin(const std::string& key) const;

  // The resolved scene as TOML, one `key = value  # unit, origin` line per key.
  std::string to_toml(const std::string& header) const;
  // Writes to_toml() to `path` through a temporary file and a rename.
  void write_resolved(const std::filesystem::path& path, const std::string& header) const;

 private:
  void assign(const KeySpec& spec, Value value, const std::string& origin,
              const std::string& where);

  std::map<std::string, Value> values_;
  std::map<std::string, std::string> origins_;
};

}  // namespace sphflood::scene
