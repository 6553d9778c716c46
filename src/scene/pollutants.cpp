// [[pollutant]] tables: parsing, validation, species resolution and the record.
#include "sphflood/scene/pollutants.hpp"

#include <cctype>
#include <cmath>
#include <numbers>
#include <set>
#include <sstream>
#include <toml++/toml.h>

#include "sphflood/core/error.hpp"
#include "sphflood/core/text.hpp"
#include "table_reader.hpp"

namespace sphflood::scene {
namespace fs = std::filesystem;

namespace {

const std::vector<std::string> kPollutantKeys{"name", "unit", "decay_rate_s", "half_life_s", "theta", "daughter", "yield"};
const char* const kPollutantHelp =
    "a [[pollutant]] takes name, unit, decay_rate_s | half_life_s, theta, daughter, yield";

bool valid_name(const std::string& name) {
  if (name.empty()) return false;
  for (const char ch : name)
    if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-')) return false;
  return true;
}

PollutantSpec read_pollutant(const toml::table& table, const std::string& where) {
  const detail::TableReader r(table, where);
  r.reject_unknown(kPollutantKeys, kPollutantHelp);
  PollutantSpec s;
  s.origin = where;
  if (!r.has("name")) r.fail("has no name; add name = \"ammonia\" (it names the species' files and bands)");
  s.name = r.string("name", "\"ammonia\"");
  if (!valid_name(s.name))
    r.fail_at("name", "= \"" + s.name + "\" may hold only letters, digits, '_' and '-' (it names files and bands)");
  if (r.has("unit")) s.unit = r.string("unit", "\"kg/m3\"");
  if (r.has("decay_rate_s") && r.has("half_life_s"))
    r.fail("has both decay_rate_s and half_life_s; give the decay as one of them");
  if (r.has("decay_rate_s")) {
    s.decay_rate = r.number("decay_rate_s", "1/s");
    if (!(s.decay_rate >= 0.0))
      r.fail_at("decay_rate_s", "= " + text::format_number(s.decay_rate) + " 1/s must be >= 0 (0: conservative)");
  }
  if (r.has("half_life_s")) {
    s.half_life = r.number("half_life_s", "s");
    if (!(s.half_life > 0.0))
      r.fail_at("half_life_s", "= " + text::format_number(s.half_life) +
                                   " s must be > 0; leave both rates out for a conservative pollutant");
    s.decay_rate = std::numbers::ln2 / s.half_life;
  }
  if (r.has("theta")) {
    s.theta = r.number("theta", "-");
    if (!(s.theta > 0.0))
      r.fail_at("theta", "= " + text::format_number(s.theta) + " must be > 0 (1.0: no temperature correction; "
                                                                "1.047 is common for BOD)");
  }
  if (r.has("daughter")) s.daughter = r.string("daughter", "\"nitrate\"");
  if (r.has("yield")) {
    if (s.daughter.empty()) r.fail_at("yield", "needs a daughter = \"name\" for the species the decay forms");
    s.yield = r.number("yield", "kg/kg");
    if (!(s.yield >= 0.0)) r.fail_at("yield", "= " + text::format_number(s.yield) + " kg/kg must be >= 0");
  }
  return s;
}

}  // namespace

std::vector<PollutantSpec> load_pollutants(const fs::path& scene_file) {
  return detail::read_array_of_tables<PollutantSpec>(
      scene_file, "pollutant", [](const detail::LocatedTable& t, int) { return read_pollutant(*t.table, t.where); });
}

std::vector<transport::Species> resolve_pollutants(const std::vector<PollutantSpec>& specs, double temperature_c) {
  std::vector<transport::Species> species;
  std::set<std::string> names;
  for (const auto& s : specs)
    if (!names.insert(s.name).second)
      throw InputError(s.origin + ": a second pollutant is named '" + s.name + "'; give each [[pollutant]] its own name");
  for (std::size_t k = 0; k < specs.size(); ++k) {
    const auto& s = specs[k];
    transport::Species sp;
    sp.name = s.name;
    sp.unit = s.unit;
    sp.decay_rate = transport::arrhenius_rate(s.decay_rate, s.theta, temperature_c);
    if (!s.daughter.empty()) {
      std::size_t d = k + 1;
      while (d < specs.size() && specs[d].name != s.daughter) ++d;
      if (d == specs.size())
        throw InputError(s.origin + ": daughter = \"" + s.daughter + "\" is not a [[pollutant]] written after '" +
                         s.name + "'; write the daughter's [[pollutant]] table after its parent's");
      sp.daughter = static_cast<int>(d);
      sp.yield = s.yield;
    }
    species.push_back(sp);
  }
  return species;
}

std::size_t species_index(const std::vector<PollutantSpec>& specs, const std::string& pollutant, const std::string& who) {
  if (pollutant.empty()) return 0;
  std::string known;
  for (std::size_t k = 0; k < specs.size(); ++k) {
    if (specs[k].name == pollutant) return k;
    known += (k ? ", " : "") + specs[k].name;
  }
  throw InputError(who + ": pollutant = \"" + pollutant + "\" is no [[pollutant]] of the scene" +
                   (known.empty() ? std::string("; add a [[pollutant]] table with that name")
                                  : " (they are: " + known + ")"));
}

std::string pollutants_to_toml(const std::vector<PollutantSpec>& specs) {
  std::ostringstream out;
  for (const auto& s : specs) {
    out << "\n[[pollutant]]\n";
    out << "name = " << detail::string_literal(s.name) << "\n";
    out << "unit = " << detail::string_literal(s.unit) << "\n";
    if (s.half_life > 0.0)
      out << "half_life_s = " << detail::number_literal(s.half_life) << "  # s\n";
    else
      out << "decay_rate_s = " << detail::number_literal(s.decay_rate) << "  # 1/s at 20 degC\n";
    out << "theta = " << detail::number_literal(s.theta) << "\n";
    if (!s.daughter.empty()) {
      out << "daughter = " << detail::string_literal(s.daughter) << "\n";
      out << "yield = " << detail::number_literal(s.yield) << "  # kg/kg\n";
    }
  }
  return out.str();
}

}  // namespace sphflood::scene
