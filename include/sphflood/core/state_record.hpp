// StateRecord: a generic, file-format-free container of named arrays and values for checkpoints.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace sphflood {

// Everything a restart needs, as plain named data: the modules that own the state (particles,
// simulation clock, envelopes, pollutant ledger) fill and read it, and io::write_state /
// io::read_state store it. Keeping the record generic means core and the physics modules never
// see HDF5, and adding a quantity to a checkpoint needs no change to the file code.
//
// Keys are paths: '/' separates groups, e.g. "simulation/x", "envelopes/max_depth",
// "transport/ledger/injected". A key must not be empty, start or end with '/', contain "//",
// or be both a value and a group ("a" and "a/b"); the four maps share one key space, so the
// same key may appear in only one of them. std::map keeps the keys sorted, so a record
// iterates (and is written) in the same order every time.
struct StateRecord {
  std::map<std::string, std::vector<double>> arrays;          // per-particle or per-cell values
  std::map<std::string, std::vector<std::int64_t>> integers;  // counts, indices, step numbers
  std::map<std::string, double> scalars;                      // time, time step, totals (SI)
  std::map<std::string, std::string> texts;                   // version, scene, CRS WKT
  // Where the record was read from ("FILE (format version N)"), for the messages of the reads
  // below; not part of its contents (equality ignores it).
  std::string source;

  bool empty() const {
    return arrays.empty() && integers.empty() && scalars.empty() && texts.empty();
  }

  // Reads for a restore: the entry under `key`, with `length` values when one is given. A
  // missing key or another length (a checkpoint of another run or of another version) throws
  // InputError naming the source and the key, never a bare std::out_of_range.
  static constexpr std::size_t kAnyLength = static_cast<std::size_t>(-1);
  const std::vector<double>& array(const std::string& key, std::size_t length = kAnyLength) const;
  const std::vector<std::int64_t>& integer_list(const std::string& key, std::size_t length = kAnyLength) const;
  std::int64_t integer(const std::string& key) const { return integer_list(key, 1).front(); }
  double scalar(const std::string& key) const;

  friend bool operator==(const StateRecord& a, const StateRecord& b) {
    return a.arrays == b.arrays && a.integers == b.integers && a.scalars == b.scalars && a.texts == b.texts;
  }
};

}  // namespace sphflood
