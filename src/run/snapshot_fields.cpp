// The snapshot fields' table.
#include "snapshot_fields.hpp"

namespace sphflood::run::detail {

std::vector<SnapshotField> snapshot_fields(const std::vector<transport::Species>& species,
                                           const std::string& first_label) {
  const std::string per_water = " concentration (mass per volume of water)";
  std::vector<SnapshotField> f = {
      {"depth", {"water depth", "m"}, "water depth", "", io::ColourRamp::kDepth, true, -1,
       [](const io::GridSampler& g, std::size_t k) { return g.depth(k); }},
      {"speed", {"flow speed", "m s-1"}, "flow speed", "", io::ColourRamp::kDepth, true, -1,
       [](const io::GridSampler& g, std::size_t k) { return g.speed(k); }},
      {"u", {"flow velocity along x (grid east)", "m s-1"}, "flow velocity along x (grid east)", "",
       io::ColourRamp::kDepth, false, -1, [](const io::GridSampler& g, std::size_t k) { return g.u(k); }},
      {"v", {"flow velocity along y (grid north)", "m s-1"}, "flow velocity along y (grid north)", "",
       io::ColourRamp::kDepth, false, -1, [](const io::GridSampler& g, std::size_t k) { return g.v(k); }},
      {"concentration", {first_label + " concentration", "kg m-3"}, "pollutant" + per_water, "concentration",
       io::ColourRamp::kConcentration, true, 0, nullptr}};
  for (std::size_t q = 1; q < species.size(); ++q) {
    const std::string& name = species[q].name;
    f.push_back({"concentration_" + name, {name + " concentration", "kg m-3"}, name + per_water,
                 name + " concentration", io::ColourRamp::kConcentration, true, static_cast<int>(q), nullptr});
  }
  return f;
}

double snapshot_value(const SnapshotField& f, const io::GridSampler& g, std::size_t k) {
  if (f.species < 0) return f.flow(g, k);
  return f.species == 0 ? g.conc(k) : g.species_conc(static_cast<std::size_t>(f.species) - 1, k);
}

std::vector<io::StackVariable> netcdf_variables(const std::vector<SnapshotField>& fields) {
  std::vector<io::StackVariable> v;
  for (const auto& f : fields) v.push_back({f.name, f.long_name, f.band.units, ""});
  return v;
}

}  // namespace sphflood::run::detail
