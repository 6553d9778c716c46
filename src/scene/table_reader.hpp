// Internal to the scene module: reading arrays of tables ([[source]], [[open_boundary]]) with
// errors that name the file, line, table and key, and writing numbers that read back bit for bit.
#pragma once

#include <filesystem>
#include <string>
#include <toml++/toml.h>
#include <utility>
#include <vector>

#include "sphflood/core/types.hpp"

namespace sphflood::scene::detail {

// Shortest text that reads back to the same double, always with a decimal point or exponent
// (so TOML reads it as a float): 0.1 -> "0.1", 2 -> "2.0", inf -> "inf".
std::string number_literal(double d);
// A TOML basic string with the escapes it needs.
std::string string_literal(const std::string& s);

// One table of an array of tables, with its place for messages:
// "scene 'f.toml' line 12: [[source]] #2".
struct LocatedTable {
  const toml::table* table = nullptr;
  std::string where;
};

// Parses `scene_file` and returns every table of its top-level array `key` ([[key]]): none when
// the key is absent. InputError when the file is missing, is not TOML, or `key` is not an
// array of tables. The parsed document is kept in `root` (the tables point into it).
std::vector<LocatedTable> array_of_tables(const std::filesystem::path& scene_file, const std::string& key,
                                          toml::table& root);

// Every [[key]] table of `scene_file` as `read(table, k)` makes it, k = 1, 2, ... in file order.
template <class Spec, class Read>
std::vector<Spec> read_array_of_tables(const std::filesystem::path& scene_file, const std::string& key, Read read) {
  toml::table root;
  std::vector<Spec> specs;
  int k = 0;
  for (const LocatedTable& t : array_of_tables(scene_file, key, root)) specs.push_back(read(t, ++k));
  return specs;
}

// Reads one table's keys with messages "<where>, '<key>' (line L): <what>".
class TableReader {
 public:
  TableReader(const toml::table& table, std::string where) : table_(table), where_(std::move(where)) {}

  [[noreturn]] void fail(const std::string& what) const;
  [[noreturn]] void fail_at(const std::string& key, const std::string& what) const;
  // InputError for the first key not in `known` (with the nearest known key as a suggestion and
  // `help` listing what the table takes).
  void reject_unknown(const std::vector<std::string>& known, const std::string& help) const;

  bool has(const std::string& key) const { return table_.contains(key); }
  bool is_string(const std::string& key) const { return table_.get(key)->is_string(); }
  // A finite number (an integer is accepted); inf only with allow_inf.
  double number(const std::string& key, const std::string& unit, bool allow_inf = false) const;
  // A non-empty string; `example` is shown in the message, e.g. "\"outfall\"".
  std::string string(const std::string& key, const std::string& example) const;
  // An integer in [lo, hi].
  long integer(const std::string& key, long lo, long hi) const;
  // An array of [x, y] pairs of finite numbers, at least `min_points` of them; messages call
  // them `item` / `items` ("vertex" / "vertices").
  std::vector<Vec2> points(const std::string& key, std::size_t min_points, const std::string& example,
                           const std::string& item = "point", const std::string& items = "points") const;
  // One [x, y] pair.
  Vec2 point(const std::string& key, const std::string& example) const;

  const toml::table& table() const { return table_; }
  const std::string& where() const { return where_; }

 private:
  const toml::table& table_;
  std::string where_;
};

// Splits a flag value "a,b,c" into finite numbers; InputError "<usage> (...)" naming the item
// (`names[k]`) that is not a number, or the count when it is outside [min_count, names.size()].
std::vector<double> parse_number_list(const std::string& text, const std::string& usage,
                                      const std::vector<std::string>& names, std::size_t min_count);

}  // namespace sphflood::scene::detail
