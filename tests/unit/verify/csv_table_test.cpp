// Tests of the reference-CSV reader: well-formed input, and errors that name file and line.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "sphflood/core/error.hpp"
#include "sphflood/verify/csv_table.hpp"

namespace {

using sphflood::verify::CsvTable;

std::string reference(const std::string& name) {
  return std::string(SPHFLOOD_TEST_DATA) + "/reference/" + name;
}

// The message of the InputError that parsing `text` throws ("" if it does not throw).
std::string parse_error(const std::string& text) {
  try {
    CsvTable::parse(text, "bad.csv");
  } catch (const std::runtime_error& error) {
    return error.what();
  }
  return "";
}

TEST(CsvTable, ParsesNamedNumericColumns) {
  const auto table = CsvTable::parse("x, h ,u\r\n0.0,10,0\n\n1.5, 9.5e-1 ,+2\n-3,1e-320,nan\n", "mem");
  EXPECT_EQ(table.names(), (std::vector<std::string>{"x", "h", "u"}));
  ASSERT_EQ(table.rows(), 3u);
  EXPECT_EQ(table.column("x"), (std::vector<double>{0.0, 1.5, -3.0}));
  EXPECT_DOUBLE_EQ(table.column("h")[1], 0.95);
  EXPECT_DOUBLE_EQ(table.column("u")[1], 2.0);
  EXPECT_GT(table.column("h")[2], 0.0);  // subnormal kept, not rejected
  EXPECT_TRUE(std::isnan(table.column("u")[2]));
  EXPECT_TRUE(table.has("h"));
  EXPECT_FALSE(table.has("z"));
}

TEST(CsvTable, MalformedInputNamesFileAndLine) {
  EXPECT_NE(parse_error("x,C\n1,2\n3\n").find("bad.csv:3:"), std::string::npos);
  EXPECT_NE(parse_error("x,C\n1,2\n3,abc\n").find("bad.csv:3: column 'C': 'abc'"), std::string::npos);
  EXPECT_NE(parse_error("x,C\n1,2x\n").find("bad.csv:2:"), std::string::npos);
  EXPECT_NE(parse_error("x,C\n1,\n").find("bad.csv:2:"), std::string::npos);
  EXPECT_NE(parse_error("x,C\n1,1e400\n").find("bad.csv:2:"), std::string::npos);
  EXPECT_NE(parse_error("x,x\n").find("duplicate"), std::string::npos);
  EXPECT_NE(parse_error("x,,C\n").find("bad.csv:1: empty column name"), std::string::npos);
  EXPECT_NE(parse_error("\n\n").find("bad.csv"), std::string::npos);
  // All of these are InputError, the project's bad-input error (exit code 2).
  EXPECT_THROW(CsvTable::parse("x\nfoo\n", "bad.csv"), sphflood::InputError);
}

TEST(CsvTable, UnknownColumnAndMissingFile) {
  const auto table = CsvTable::parse("x,h\n1,2\n", "mem.csv");
  try {
    table.column("hh");
    FAIL() << "no throw";
  } catch (const sphflood::InputError& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("mem.csv"), std::string::npos);
    EXPECT_NE(message.find("did you mean 'h'"), std::string::npos);
  }
  EXPECT_THROW(CsvTable::read(reference("no_such_file.csv")), sphflood::InputError);
}

TEST(CsvTable, ReadsAReferenceFile) {
  const auto table = CsvTable::read(reference("stoker_wet_t50.csv"));
  EXPECT_EQ(table.names(), (std::vector<std::string>{"x", "h", "u"}));
  ASSERT_EQ(table.rows(), 2001u);
  EXPECT_EQ(table.column("x").front(), 0.0);
  EXPECT_EQ(table.column("x").back(), 2000.0);
}

}  // namespace
