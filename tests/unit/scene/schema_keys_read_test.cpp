// Every schema key is read somewhere in src/: a key nobody reads is documented but does nothing.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "sphflood/scene/scene.hpp"

namespace {

namespace fs = std::filesystem;

// Every .cpp and .hpp under src/ and include/ except the schema itself, as one text.
std::string source_text() {
  std::string all;
  for (const char* dir : {"src", "include"})
    for (const auto& e : fs::recursive_directory_iterator(fs::path(SPHFLOOD_SOURCE_DIR) / dir)) {
      const auto ext = e.path().extension();
      if (!e.is_regular_file() || (ext != ".cpp" && ext != ".hpp") || e.path().filename() == "schema.cpp") continue;
      std::ifstream in(e.path());
      std::ostringstream text;
      text << in.rdbuf();
      all += text.str();
    }
  return all;
}

// A read is a Scene accessor called with the key as a literal: `.number("time.cfl")`.
bool read_in(const std::string& text, const std::string& key) {
  const std::string literal = "(\"" + key + "\"";
  for (auto at = text.find(literal); at != std::string::npos; at = text.find(literal, at + 1))
    for (const std::string accessor : {".number", ".integer", ".boolean", ".string", ".is_number", "->number",
                                       "->integer", "->boolean", "->string", "->is_number"})
      if (at >= accessor.size() && text.compare(at - accessor.size(), accessor.size(), accessor) == 0) return true;
  return false;
}

// Keys the reader composes from a prefix and a loop index, as the schema writes them: the prefix
// must appear in a read there (e.g. `sc.number(h + names[0])` with h = "hazard.h" + k).
struct ComposedKeys {
  std::string prefix;
  std::string reader;  // the file under src/ that reads them
};
const ComposedKeys kComposed[] = {{"hazard.h", "run/forecast_inputs.cpp"}};

// A static scan rather than recording reads at run time: a key is often read only on one
// branch (a model, a subcommand such as info or ensemble), which no single set-up exercises.
TEST(SchemaKeys, EveryKeyIsRead) {
  const std::string text = source_text();
  ASSERT_GT(text.size(), 100000u) << "the sources were not found under " << SPHFLOOD_SOURCE_DIR;
  EXPECT_FALSE(read_in(text, "swe.never_read"));  // the scan can fail
  std::vector<std::string> unread;
  for (const auto& spec : sphflood::scene::schema()) {
    if (read_in(text, spec.key)) continue;
    bool composed = false;
    for (const auto& c : kComposed)
      if (spec.key.rfind(c.prefix, 0) == 0) {
        std::ifstream in(fs::path(SPHFLOOD_SOURCE_DIR) / "src" / c.reader);
        std::ostringstream reader;
        reader << in.rdbuf();
        composed = reader.str().find('"' + c.prefix) != std::string::npos;
      }
    if (!composed) unread.push_back(spec.key);
  }
  std::string list;
  for (const auto& k : unread) list += " " + k;
  EXPECT_TRUE(unread.empty()) << "schema keys that no code reads (read them, or remove them from src/scene/schema.cpp "
                                 "with a refusal like swe.kappa's in scene.cpp):"
                              << list;
}

}  // namespace
