// `sphflood verify` as a user runs it: one cheap case at the quick level, its JSON and CSV,
// the exit codes for a passed run and for bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "support/cli_runner.hpp"
#include "support/temp_dirs.hpp"

namespace {

namespace fs = std::filesystem;

struct VerifyRun {
  int code = -1;
  std::string output;  // stdout, then stderr
};

VerifyRun run_verify(const std::string& args) {
  const sphflood::testing::CliStreams s = sphflood::testing::run_cli_streams("verify " + args);
  return {s.code, s.out + s.err};
}

std::vector<std::vector<std::string>> read_csv(const fs::path& path) {
  // The fields compared here hold no quotes or commas (case names and numbers).
  std::vector<std::vector<std::string>> rows;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> row;
    std::string field;
    bool quoted = false;
    for (char c : line) {
      if (c == '"') quoted = !quoted;
      else if (c == ',' && !quoted) row.push_back(field), field.clear();
      else field += c;
    }
    row.push_back(field);
    rows.push_back(row);
  }
  return rows;
}

TEST(Verify, QuickStokerWritesJsonAndCsv) {
  const fs::path out = sphflood::testing::fresh_dir("verify_quick") / "out";
  const VerifyRun r = run_verify("--quick --case stoker-1d --no-plot --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("stoker-1d"), std::string::npos);
  EXPECT_NE(r.output.find("2 of 2 records passed"), std::string::npos) << r.output;

  std::ifstream in(out / "verification.json");
  ASSERT_TRUE(in) << "no verification.json";
  const nlohmann::json doc = nlohmann::json::parse(in);
  EXPECT_EQ(doc.at("level"), "quick");
  EXPECT_TRUE(doc.at("passed").get<bool>());
  const auto& records = doc.at("records");
  ASSERT_EQ(records.size(), 2u);  // the coarsest two spacings: 20 and 10 m
  for (const char* key : {"case", "dimension", "field", "spacing_m", "particles", "steps", "wall_s", "e1", "e2",
                          "einf", "mass_error", "min_c", "max_c", "passed", "tolerance", "order", "metrics"})
    for (const auto& rec : records) EXPECT_TRUE(rec.contains(key)) << key;
  EXPECT_EQ(records[0].at("spacing_m").get<double>(), 20.0);
  EXPECT_EQ(records[1].at("spacing_m").get<double>(), 10.0);
  EXPECT_TRUE(records[0].at("order").is_null());  // no coarser record to compare with
  for (const auto& rec : records) {
    EXPECT_EQ(rec.at("case"), "stoker-1d");
    EXPECT_EQ(rec.at("dimension"), 1);
    EXPECT_TRUE(rec.at("passed").get<bool>());
    EXPECT_GT(rec.at("e1").get<double>(), 0.0);
    EXPECT_EQ(rec.at("mass_error").get<double>(), 0.0);
    EXPECT_EQ(rec.at("min_c").get<double>(), 0.5);  // the tracer keeps its two values
    EXPECT_EQ(rec.at("max_c").get<double>(), 0.7);
    EXPECT_TRUE(rec.at("metrics").contains("bore_m"));
  }
  // Finer is better here: E1(h) 0.0093 at 20 m, 0.0050 at 10 m (measured), order about 0.9.
  EXPECT_LT(records[1].at("e1").get<double>(), records[0].at("e1").get<double>());
  EXPECT_GT(records[1].at("order").get<double>(), 0.5);

  const auto rows = read_csv(out / "verification.csv");
  ASSERT_EQ(rows.size(), 3u);  // header and the two records
  const auto& header = rows[0];
  const auto column = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    EXPECT_NE(it, header.end()) << name;
    return static_cast<std::size_t>(it - header.begin());
  };
  for (std::size_t k = 0; k < 2; ++k) {
    const auto& row = rows[k + 1];
    ASSERT_EQ(row.size(), header.size());
    EXPECT_EQ(row[column("case")], "stoker-1d");
    EXPECT_EQ(std::stod(row[column("spacing_m")]), records[k].at("spacing_m").get<double>());
    EXPECT_EQ(std::stol(row[column("particles")]), records[k].at("particles").get<long>());
    EXPECT_EQ(std::stol(row[column("steps")]), records[k].at("steps").get<long>());
    // The CSV holds ten significant digits.
    EXPECT_NEAR(std::stod(row[column("e1")]), records[k].at("e1").get<double>(),
                1e-9 * records[k].at("e1").get<double>());
    EXPECT_EQ(row[column("passed")], "true");
  }
  EXPECT_FALSE(fs::exists(out / "verification.json.tmp"));
}

TEST(Verify, UnknownCaseIsBadInputAndListsTheCases) {
  const fs::path out = sphflood::testing::fresh_dir("verify_unknown") / "out";
  const VerifyRun r = run_verify("--quick --case stoker-1d --case no-such-case --out " + out.string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("no-such-case"), std::string::npos);
  EXPECT_NE(r.output.find("ritter-1d"), std::string::npos) << "the known names are listed";
  EXPECT_FALSE(fs::exists(out)) << "nothing is written for bad input";
}

TEST(Verify, LabCaseIsListedAndABadSetIsBadInput) {
  const fs::path out = sphflood::testing::fresh_dir("verify_set") / "out";
  // The scene-based case joins the list of known names.
  const VerifyRun listed = run_verify("--quick --case no-such-case --out " + out.string());
  EXPECT_NE(listed.output.find("lab-isolated-obstacle"), std::string::npos) << listed.output;
  // A --set that names no scene key, or an unknown word, stops before any case runs.
  for (const std::string set : {"swe.no_such_key=1", "swe.pressure=sideways"}) {
    const VerifyRun r = run_verify("--quick --case stoker-1d --set " + set + " --out " + out.string());
    EXPECT_EQ(r.code, 2) << set << ": " << r.output;
    EXPECT_FALSE(fs::exists(out)) << "nothing is written for bad input";
  }
}

TEST(Verify, QuickAndFullTogetherIsBadInput) {
  const fs::path out = sphflood::testing::fresh_dir("verify_levels") / "out";
  const VerifyRun r = run_verify("--quick --full --case stoker-1d --out " + out.string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_FALSE(fs::exists(out));
}

TEST(Verify, MissingPlotScriptIsReportedNotFatal) {
  const fs::path dir = sphflood::testing::fresh_dir("verify_noplot");
  const VerifyRun r = run_verify("--quick --case ritter-1d --plot-script " + (dir / "missing.py").string() + " --out " +
                           (dir / "out").string());
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("plot skipped"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(dir / "out" / "verification.json"));
  EXPECT_FALSE(fs::exists(dir / "out" / "error_vs_runtime.png"));
}

}  // namespace
