// Minimal reader for the numeric reference CSVs: one header row, then one number per column per row.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace sphflood::verify {

// A table of named numeric columns, as in tests/data/reference/*.csv. Cells are separated by
// commas; spaces around cells, blank lines and CRLF line ends are accepted; quoting is not.
class CsvTable {
 public:
  // Reads and parses a file. Throws sphflood::InputError (a std::runtime_error) naming the file
  // and, for malformed content, the line and column: missing file, empty or duplicate header
  // names, a row with the wrong number of cells, a cell that is not a number.
  static CsvTable read(const std::filesystem::path& path);
  // The same from text in memory; `source` names it in error messages.
  static CsvTable parse(std::string_view text, const std::string& source);

  const std::vector<std::string>& names() const { return names_; }
  std::size_t rows() const { return rows_; }
  bool has(std::string_view name) const;
  // The column called `name`; throws InputError listing the columns (and the nearest name).
  const std::vector<double>& column(std::string_view name) const;
  const std::string& source() const { return source_; }

 private:
  std::string source_;
  std::vector<std::string> names_;
  std::vector<std::vector<double>> columns_;
  std::size_t rows_ = 0;
};

}  // namespace sphflood::verify
