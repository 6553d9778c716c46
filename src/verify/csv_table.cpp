// Parsing of the numeric reference CSVs with errors that name the file, line and column.
#include "sphflood/verify/csv_table.hpp"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>
#include <system_error>

#include "sphflood/core/error.hpp"
#include "sphflood/core/text.hpp"

namespace sphflood::verify {

namespace {

std::string_view trim(std::string_view cell) {
  const auto first = cell.find_first_not_of(" \t\r");
  if (first == std::string_view::npos) return {};
  const auto last = cell.find_last_not_of(" \t\r");
  return cell.substr(first, last - first + 1);
}

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> cells;
  std::size_t start = 0;
  while (true) {
    const auto comma = line.find(',', start);
    cells.push_back(trim(line.substr(start, comma == std::string_view::npos ? comma : comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return cells;
}

[[noreturn]] void fail(const std::string& source, std::size_t line, const std::string& what) {
  throw InputError(source + ":" + std::to_string(line) + ": " + what);
}

}  // namespace

CsvTable CsvTable::read(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("cannot open CSV file " + path.string());
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError("error while reading CSV file " + path.string());
  return parse(text.str(), path.string());
}

CsvTable CsvTable::parse(std::string_view text, const std::string& source) {
  CsvTable table;
  table.source_ = source;
  std::size_t line_number = 0;
  std::size_t position = 0;
  bool have_header = false;
  while (position < text.size()) {
    const auto end = text.find('\n', position);
    const std::string_view line =
        text.substr(position, end == std::string_view::npos ? end : end - position);
    position = end == std::string_view::npos ? text.size() : end + 1;
    ++line_number;
    if (trim(line).empty()) continue;
    const auto cells = split(line);

    if (!have_header) {
      for (const auto cell : cells) {
        if (cell.empty()) fail(source, line_number, "empty column name in the header");
        for (const auto& name : table.names_) {
          if (name == cell) fail(source, line_number, "duplicate column name '" + name + "'");
        }
        table.names_.emplace_back(cell);
      }
      table.columns_.resize(table.names_.size());
      have_header = true;
      continue;
    }

    if (cells.size() != table.names_.size()) {
      fail(source, line_number, "expected " + std::to_string(table.names_.size()) +
                                    " cells, found " + std::to_string(cells.size()));
    }
    for (std::size_t c = 0; c < cells.size(); ++c) {
      std::string_view cell = cells[c];
      // from_chars does not take a leading '+', which some writers emit.
      if (cell.size() > 1 && cell.front() == '+') cell.remove_prefix(1);
      double value = 0.0;
      auto [rest, error] = std::from_chars(cell.data(), cell.data() + cell.size(), value);
      if (error == std::errc::result_out_of_range) {
        // Underflow (1e-320) is a number that rounds to a subnormal or zero: keep it. Overflow
        // (1e400) is not representable and stays an error.
        const std::string copy(cell);
        value = std::strtod(copy.c_str(), nullptr);
        if (std::abs(value) < std::numeric_limits<double>::min()) error = std::errc{};
      }
      if (cell.empty() || error != std::errc{} || rest != cell.data() + cell.size()) {
        fail(source, line_number, "column '" + table.names_[c] + "': '" + std::string(cells[c]) +
                                      "' is not a number");
      }
      table.columns_[c].push_back(value);
    }
    ++table.rows_;
  }
  if (!have_header) throw InputError(source + ": empty CSV file (no header row)");
  return table;
}

bool CsvTable::has(std::string_view name) const {
  for (const auto& candidate : names_) {
    if (candidate == name) return true;
  }
  return false;
}

const std::vector<double>& CsvTable::column(std::string_view name) const {
  for (std::size_t c = 0; c < names_.size(); ++c) {
    if (names_[c] == name) return columns_[c];
  }
  std::string message = source_ + ": no column '" + std::string(name) + "' (columns:";
  for (const auto& candidate : names_) message += " " + candidate;
  message += ")";
  const std::string suggestion = text::nearest(name, names_);
  if (!suggestion.empty()) message += "; did you mean '" + suggestion + "'?";
  throw InputError(message);
}

}  // namespace sphflood::verify
