// The scene schema: every key, its unit, default and meaning (source of docs/scene_format.md).
#include <limits>
#include <sstream>

#include "sphflood/core/text.hpp"
#include "sphflood/scene/scene.hpp"

namespace sphflood::scene {

namespace {

// hazard.h<k>_dv_m2_s, _depth_m, _speed_m_s for H1 ... H5: the upper limits of each class of the
// hazard envelope, defaults the combined hazard curves of Australian Rainfall and Runoff 2019
// (Book 6, Chapter 7, Table 6.7.4; AIDR Guideline 7-3, 2017, Table 2).
void append_hazard_keys(std::vector<KeySpec>& keys) {
  struct Limits {
    double dv, depth, speed;
    const char* meaning;
  };
  const Limits arr[] = {{0.3, 0.3, 2.0, "generally safe for people, vehicles and buildings"},
                        {0.6, 0.5, 2.0, "unsafe for small vehicles"},
                        {0.6, 1.2, 2.0, "unsafe for vehicles, children and the elderly"},
                        {1.0, 2.0, 2.0, "unsafe for vehicles and people"},
                        {4.0, 4.0, 4.0, "unsafe for vehicles and people; buildings vulnerable to structural damage"}};
  for (int k = 0; k < 5; ++k) {
    const std::string h = "hazard.h" + std::to_string(k + 1);
    const std::string of = "hazard class H" + std::to_string(k + 1) + " (" + arr[k].meaning + ")";
    const std::string rule = k == 0 ? "; a state within all three limits is H1" : "";
    const std::string last = k == 4 ? "; a state beyond any H5 limit is H6" : "";
    keys.push_back({h + "_dv_m2_s", KeyType::kNumber, "m^2/s", arr[k].dv,
                    "Largest depth x speed of " + of + rule + last + " (default ARR 2019).", {}, 0.0, 1e6});
    keys.push_back({h + "_depth_m", KeyType::kNumber, "m", arr[k].depth, "Largest depth of " + of + ".", {}, 0.0, 1e6});
    keys.push_back({h + "_speed_m_s", KeyType::kNumber, "m/s", arr[k].speed, "Largest speed of " + of + ".", {}, 0.0,
                    1e6});
  }
}

std::vector<KeySpec> all_keys() {
  std::vector<KeySpec> keys{
      {"dem.file", KeyType::kPath, "", std::string{},
       "Digital elevation model: any single-band GDAL raster (GeoTIFF first), elevations in m. "
       "Nodata, NaN and inf cells are masked."},
      {"dem.geographic", KeyType::kWord, "", std::string{"reproject"},
       "What to do with a DEM in degrees: `reproject` warps it to its WGS 84 / UTM zone with "
       "GDAL (bilinear), `refuse` stops with the gdalwarp command to run.",
       {"reproject", "refuse"}},
      {"roughness", KeyType::kNumberOrPath, "s m^-1/3", 0.03,
       "Manning n: one value, or a raster resampled onto the DEM grid with GDAL (average). "
       "Values must lie in (0, 1].",
       {}, 0.0, 1.0, true},
      {"bed.kappa", KeyType::kNumber, "-", 1.2,
       "Bed smoothing-length factor kappa_b: h_b = kappa_b * bed spacing. Larger values smooth "
       "noisy DEMs and blur banks.",
       {}, 0.5, 10.0},
      {"bed.spacing_m", KeyType::kNumber, "m", 0.0,
       "Bed particle spacing; 0 uses the DEM resolution, a larger value averages the DEM with "
       "GDAL onto a coarser aligned grid.",
       {}, 0.0},
      {"bed.operator", KeyType::kWord, "", std::string{"mls"},
       "Bed reconstruction: `mls` (kernel-weighted quadratic least squares: exact for planes "
       "and quadratics, also beside nodata and the raster edge) or `sph` (formulation §3 as in "
       "SWE-SPHysics: Shepard elevation, corrected gradient, Espanol-Revenga curvature).",
       {"mls", "sph"}},
      {"swe.stabilisation", KeyType::kWord, "", std::string{"lax_friedrichs"},
       "Stabilisation term Pi_ij [formulation §2.3]: `lax_friedrichs` (SWE-SPHysics default), "
       "`monaghan` artificial viscosity, or `none` (tests only).",
       {"lax_friedrichs", "monaghan", "none"}},
      {"swe.muscl", KeyType::kBoolean, "", true,
       "MUSCL reconstruction with the minmod limiter inside Pi_ij [formulation §2.4]."},
      {"swe.monaghan_alpha", KeyType::kNumber, "-", 2.0,
       "Coefficient alpha of the Monaghan viscosity.", {}, 0.0, 10.0},
      {"swe.pressure", KeyType::kWord, "", std::string{"blended"},
       "Depth-gradient force: `variational` (momentum-conserving), `balanced` (g grad eta by a "
       "corrected gradient: a still surface stays still on any bed), `blended` (balanced in "
       "still and slow water, variational in fast water, mixed by the local Froude number), "
       "`auto` (variational on a flat bed, balanced otherwise).",
       {"auto", "blended", "variational", "balanced"}},
      {"swe.blend_froude", KeyType::kNumber, "-", 1.0,
       "Froude number |v| / sqrt(g d) from which the `blended` form is wholly variational; below "
       "a quarter of it the form is wholly balanced, with a smoothstep between.",
       {}, 1e-3, 10.0},
      {"swe.bed_model", KeyType::kWord, "", std::string{"classical"},
       "Bed terms: `classical` depth-averaged equations, or `bed_following` (formulation §2.2, "
       "particles constrained to the bed surface, with curvature terms).",
       {"classical", "bed_following"}},
      {"swe.nr_tolerance", KeyType::kNumber, "-", 1e-3,
       "Newton-Raphson stop when |rho - sum m W| / rho is below this [formulation §1.4].",
       {}, 1e-12, 0.1},
      {"swe.nr_max_iterations", KeyType::kInteger, "-", std::int64_t{50},
       "Newton-Raphson iteration cap per particle.", {}, 1.0, 1000.0},
      {"swe.nr_every", KeyType::kInteger, "steps", std::int64_t{1},
       "Full Newton-Raphson solve every this many steps; the density predictor in between.",
       {}, 1.0, 100.0},
      {"swe.friction_depth_min_m", KeyType::kNumber, "m", 0.001,
       "Depth floor in Manning friction [formulation §2.2].", {}, 1e-6, 1.0},
      {"walls.slip", KeyType::kWord, "", std::string{"free_slip"},
       "Wall condition for the tangential velocity: `free_slip` (SWE-SPHysics) or `no_slip`.",
       {"free_slip", "no_slip"}},
      {"time.cfl", KeyType::kNumber, "-", 0.2,
       "Courant number of the time step dt = CFL min(h, h_b) / (|v| + c) [formulation §5].",
       {}, 0.0, 10.0, true},
      {"time.dt_max_s", KeyType::kNumber, "s", 10.0, "Largest time step.", {}, 0.0, 1e6, true},
      {"refine.enabled", KeyType::kBoolean, "", false,
       "Particle splitting [formulation §6]: a particle whose equivalent smoothing length h_eq = "
       "1.2 sqrt(m / rho) exceeds the threshold splits (refine.pattern), conserving water, momentum "
       "and pollutant exactly, so thin spreading floods keep their resolution."},
      {"refine.pattern", KeyType::kWord, "", std::string{"hexagon7"},
       "Daughter pattern: `hexagon7` (formulation §6.1: a centre and 6 on a hexagon of radius 0.4 h, "
       "each with h 0.9 h), `auto` (`square4` where the parent is still, below 0.01 m/s, then the "
       "smoothing lengths around the split fitted so that the water surface stays as it was, which "
       "keeps a lake over relief at rest; `hexagon7` where it moves) or `square4` (4 daughters of "
       "m/4 and h/2 on the parent's lattice sub-cell, with the same fit in still water). See "
       "docs/decisions.md.",
       {"auto", "hexagon7", "square4"}},
      {"refine.criterion", KeyType::kWord, "", std::string{"spreading"},
       "Split threshold: `spreading` (h_eq > refine.factor x the initial h where the water is thin, "
       "depth < refine.shallowness x h_eq: a flood spreading over a plain, not the reservoir or the "
       "breach), `relative` (h_eq > refine.factor x the initial h everywhere), `absolute` (h_eq > "
       "refine.h_max_m) or `none` (only refine.zones).",
       {"spreading", "relative", "absolute", "none"}},
      {"refine.factor", KeyType::kNumber, "-", 1.5,
       "Relative and spreading criteria: multiple of the initial smoothing length (of the largest initial particle).",
       {}, 0.0, 1e3, true},
      {"refine.h_max_m", KeyType::kNumber, "m", 0.0, "Absolute criterion: the largest h_eq.", {}, 0.0},
      {"refine.shallowness", KeyType::kNumber, "-", 0.1,
       "Spreading criterion: only particles with depth < this x h_eq split (deep water is already "
       "resolved below its depth).",
       {}, 0.0, 1e3, true},
      {"refine.zones", KeyType::kText, "", std::string{},
       "Refinement boxes as \"X0,Y0,X1,Y1,H;...\" in DEM map units (H in m): inside, particles "
       "split where h_eq > H (the smaller of this and the criterion's threshold wins)."},
      {"refine.depth_min_m", KeyType::kNumber, "m", 0.01, "Only particles deeper than this split.", {}, 0.0},
      {"refine.merge", KeyType::kBoolean, "", false,
       "Merge pairs of mutual nearest particles that are finer than the threshold asks for "
       "(formulation §6.2), with the same exact conservation."},
      {"refine.merge_factor", KeyType::kNumber, "-", 0.5,
       "A merged particle's h_eq must stay below this times the split threshold (or the initial "
       "h where nothing asks for refinement); at most 0.5, so that merging never undoes a split.",
       {}, 0.0, 0.5, true},
      {"refine.max_particles", KeyType::kInteger, "-", std::int64_t{4000000},
       "Splitting stops, with a warning, at this many particles.", {}, 1.0, 1e9},
      {"transport.model", KeyType::kWord, "", std::string{"elder"},
       "Pollutant diffusion coefficient: `constant` (transport.diffusivity, d_long), `elder` "
       "(D_L = alpha_L u* d, D_T = alpha_T u* d, per particle) or `none` [formulation §8]. "
       "A zero D does no diffusion work at all.",
       {"constant", "elder", "none"}},
      {"transport.diffusivity", KeyType::kNumber, "m^2/s", 0.0,
       "Constant model: D, isotropic (across the flow when transport.d_long is set).", {}, 0.0},
      {"transport.d_long", KeyType::kNumber, "m^2/s", 0.0,
       "Constant model: D_L along the flow direction; 0 means isotropic (D_L = D).", {}, 0.0},
      {"transport.alpha_long", KeyType::kNumber, "-", 5.93,
       "Elder model: alpha_L of D_L = alpha_L u* d (Elder 1959).", {}, 0.0},
      {"transport.alpha_trans", KeyType::kNumber, "-", 0.6,
       "Elder model: alpha_T of D_T = alpha_T u* d (0.6 natural streams, 0.15 straight flumes; "
       "Fischer et al. 1979).",
       {}, 0.0},
      {"transport.background", KeyType::kNumber, "m^2/s", 0.0,
       "Elder model: isotropic background D_0 added to D_L and D_T.", {}, 0.0},
      {"transport.shear_velocity", KeyType::kWord, "", std::string{"manning"},
       "Elder model: u* from Manning friction, sqrt(g) n |v| / d^(1/6), or from the bed slope, "
       "sqrt(g d |grad b|).",
       {"manning", "slope"}},
      {"transport.velocity_epsilon", KeyType::kNumber, "m/s", 1e-6,
       "Below this speed the flow direction is undefined and D is taken isotropic (D_T).", {}, 0.0,
       1e3, true},
      {"transport.operator", KeyType::kWord, "", std::string{"auto"},
       "Diffusion operator: `isotropic` (Cleary-Monaghan, §7.2), `tensor` (flux-corrected, "
       "monotone for any D_L/D_T, §7.5) or `auto` (tensor only where D is anisotropic).",
       {"auto", "isotropic", "tensor"}},
      {"transport.pair_mean", KeyType::kWord, "", std::string{"arithmetic"},
       "Isotropic operator: pair coefficient, `arithmetic` or `harmonic` (for jumps in D).",
       {"arithmetic", "harmonic"}},
      {"transport.stepping", KeyType::kWord, "", std::string{"auto"},
       "Diffusion time stepping: `explicit` sub-steps under the positivity bound, `implicit` "
       "backward Euler (conjugate gradients), or `auto` (implicit beyond "
       "transport.implicit_above sub-steps per flow step).",
       {"auto", "explicit", "implicit"}},
      {"transport.implicit_above", KeyType::kInteger, "-", std::int64_t{50},
       "Auto stepping: explicit sub-steps per flow step beyond which backward Euler is used.", {},
       1.0, 1e9},
      {"transport.cg_tolerance", KeyType::kNumber, "-", 1e-12,
       "Implicit diffusion: relative residual of the conjugate-gradient solve.", {}, 0.0, 1e-3, true},
      {"transport.water_temperature_c", KeyType::kNumber, "degC", 20.0,
       "Water temperature of the [[pollutant]] decay rates: k = k20 theta^(T - 20).", {}, -5.0, 45.0},
      {"fluid.spacing_m", KeyType::kNumber, "m", 0.0,
       "Fluid particle spacing of the initial lattice; 0 uses the DEM resolution.", {}, 0.0},
      {"fluid.kappa", KeyType::kNumber, "-", 1.2,
       "Fluid smoothing-length factor: h0 = kappa * spacing [formulation §1].", {}, 0.5, 4.0},
      {"water.level", KeyType::kNumber, "m", std::numeric_limits<double>::quiet_NaN(),
       "Initial water surface elevation: the cells connected to water.seed whose bed is below it "
       "are filled (not across water.dam). Unset (nan): use water.depth_file; with neither, the "
       "depression around the first disc source is filled to its pour level (priority flood).",
       {}},
      {"water.seed", KeyType::kText, "", std::string{},
       "\"X,Y\" in DEM map units: where the level fill starts; empty: the first source's centre."},
      {"water.dam", KeyType::kText, "", std::string{},
       "\"X0,Y0,X1,Y1\" in DEM map units: a dam segment the fill does not cross; it vanishes at "
       "t = 0 (instantaneous full break). Empty: no dam."},
      {"water.depth_file", KeyType::kPath, "", std::string{},
       "Initial depth raster (m), resampled onto the DEM grid; used when water.level is unset."},
      {"water.min_depth_m", KeyType::kNumber, "m", 0.001,
       "Lattice points with less initial depth get no particle.", {}, 0.0},
      {"run.duration_s", KeyType::kNumber, "s", 600.0, "Simulated time.", {}, 0.0, 1e9, true},
      {"run.output_every_s", KeyType::kNumber, "s", 0.0,
       "Interval of the rasters, gauges and snapshots; 0: a tenth of run.duration_s.", {}, 0.0},
      {"run.interrupt_after_s", KeyType::kNumber, "s", 0.0,
       "Testing aid: behave as if interrupted (SIGINT) after the first step past this time; 0: "
       "never.",
       {}, 0.0},
      {"run.start_time", KeyType::kText, "", std::string{},
       "Calendar time of t = 0, ISO 8601 (\"2026-12-25T14:30:00Z\", or with an offset "
       "\"+01:00\"): the time axis of forecast.nc and forecast.qgz. Empty: the time the run "
       "starts (UTC, whole seconds), recorded in resolved_scene.toml."},
      {"run.threads", KeyType::kInteger, "-", std::int64_t{0},
       "OpenMP threads; 0: all cores (or OMP_NUM_THREADS).", {}, 0.0, 4096.0},
      {"output.arrival_threshold", KeyType::kNumber, "kg/m^3", 0.0,
       "Pollutant arrival: the first time C >= this; 0: 1 % of the largest source C0.", {}, 0.0},
      {"output.depth_threshold_m", KeyType::kNumber, "m", 0.05,
       "Flood arrival: the first time the depth reaches this.", {}, 0.0, 1e4, true},
      {"output.envelope_travel", KeyType::kNumber, "-", 0.25,
       "Envelopes (maxima; arrivals interpolated between samples), hazard and receptors are "
       "sampled once the fastest signal (|v| + sqrt(g d)) has travelled this fraction of a "
       "particle's seeding support h0 since the last sample, and at every output time; gauges "
       "after every step. 0: everything after every step.",
       {}, 0.0, 2.0},
      {"output.dry_depth_m", KeyType::kNumber, "m", 0.001,
       "Output pixels with less SPH depth are dry (nodata).", {}, 0.0, 1e3, true},
      {"output.gauges", KeyType::kText, "", std::string{},
       "Gauges as \"NAME,X,Y;NAME,X,Y\" in DEM map units (the --gauge flags)."},
      {"output.gauges_file", KeyType::kPath, "", std::string{},
       "CSV of gauges with columns name,x,y (header line optional)."},
      {"output.snapshots", KeyType::kBoolean, "", true,
       "Write the concentration, depth and speed rasters of every output time "
       "(concentration_tNNNNNN.tif, ...)."},
      {"output.particles", KeyType::kBoolean, "", true,
       "Write particles_tNNNNNN.h5 with an .xdmf (ParaView) at every output time."},
      {"output.quicklooks", KeyType::kBoolean, "", true,
       "Write a quick-look PNG (concentration over a hillshade) per output time and envelope."},
      {"output.netcdf", KeyType::kBoolean, "", true,
       "Write forecast.nc: depth, speed, u, v and concentration at every output time in one "
       "CF-1.8 NetCDF."},
      {"output.qgis_project", KeyType::kBoolean, "", true,
       "Write forecast.qgz, a QGIS project of the run (DEM hillshade from dem.tif, envelopes, "
       "snapshot series on the time slider, gauges), when the run completes."},
      {"output.dir", KeyType::kPath, "", std::string{"sphflood_out"},
       "Folder for every output; created if missing."},
      {"output.resolution_m", KeyType::kNumber, "m", 0.0,
       "Cell size of output rasters; 0 uses the DEM grid, otherwise a grid with the DEM's "
       "upper-left corner and CRS.",
       {}, 0.0},
      {"ensemble.members", KeyType::kInteger, "-", std::int64_t{20},
       "`sphflood ensemble`: number of members M (--members).", {}, 1.0, 1e7},
      {"ensemble.seed", KeyType::kInteger, "-", std::int64_t{1},
       "`sphflood ensemble`: seed of the member draws (std::mt19937_64, explicit transforms: the "
       "same seed gives the same members.csv on any machine) (--seed).",
       {}, 0.0, 9.2e18},
      {"ensemble.sampling", KeyType::kWord, "", std::string{"latin_hypercube"},
       "`sphflood ensemble`: `latin_hypercube` (each key's range cut into M equal-probability "
       "strata, one member in each) or `monte_carlo` (independent draws).",
       {"latin_hypercube", "monte_carlo"}},
      {"ensemble.vary", KeyType::kText, "", std::string{},
       "`sphflood ensemble`: the varied numeric scene keys, \"KEY=DIST(a,b); ...\" with DIST "
       "`uniform(lo,hi)`, `normal(mean,sd)`, `lognormal(median,sigma)` (ln X normal) or "
       "`choice(v1,v2,...)`, e.g. \"roughness=lognormal(0.035,0.3); transport.alpha_trans=uniform(0.3,0.9)\"."},
      {"ensemble.source_disc", KeyType::kText, "", std::string{},
       "`sphflood ensemble`: \"X,Y,R\" in DEM map units: each member moves the first source "
       "(its centre; a polygon's vertex mean) to a point drawn uniformly from this disc. Empty: "
       "the source stays."},
      {"ensemble.source_polygon", KeyType::kText, "", std::string{},
       "`sphflood ensemble`: \"X1,Y1; X2,Y2; X3,Y3; ...\" in DEM map units, a simple polygon: as "
       "ensemble.source_disc, the point drawn uniformly from its area (not with source_disc)."},
      {"ensemble.depth_thresholds_m", KeyType::kText, "m", std::string{"0.1"},
       "`sphflood ensemble`: depths d* of the maps p_depth_gt_<d*>.tif (share of members whose "
       "max depth exceeds d*), comma-separated."},
      {"ensemble.concentration_thresholds", KeyType::kText, "kg/m^3", std::string{"0.01"},
       "`sphflood ensemble`: concentrations C* of the maps p_concentration_gt_<C*>.tif, "
       "comma-separated."},
      {"ensemble.member_snapshots", KeyType::kBoolean, "", false,
       "`sphflood ensemble`: members also write their per-output-time rasters, forecast.nc, "
       "particle snapshots, quick looks and forecast.qgz (off: only envelopes, gauges, summary)."},
  };
  append_hazard_keys(keys);
  return keys;
}

}  // namespace

const std::vector<KeySpec>& schema() {
  static const std::vector<KeySpec> keys = all_keys();
  return keys;
}

const KeySpec* find_key(const std::string& key) {
  for (const auto& spec : schema())
    if (spec.key == key) return &spec;
  return nullptr;
}

namespace {

std::string type_name(KeyType type) {
  switch (type) {
    case KeyType::kNumber: return "number";
    case KeyType::kInteger: return "integer";
    case KeyType::kBoolean: return "true/false";
    case KeyType::kWord: return "word";
    case KeyType::kPath: return "path";
    case KeyType::kNumberOrPath: return "number or path";
    case KeyType::kText: return "text";
  }
  return "";
}

std::string value_text(const Value& v) {
  if (const auto* d = std::get_if<double>(&v)) return text::format_number(*d);
  if (const auto* i = std::get_if<std::int64_t>(&v)) return std::to_string(*i);
  if (const auto* b = std::get_if<bool>(&v)) return *b ? "true" : "false";
  const auto& s = std::get<std::string>(v);
  return s.empty() ? "(none)" : "\"" + s + "\"";
}

}  // namespace

std::string schema_markdown() {
  std::ostringstream md;
  md << "| key | type | unit | default | meaning |\n|---|---|---|---|---|\n";
  for (const auto& spec : schema()) {
    std::string type = type_name(spec.type);
    if (!spec.choices.empty()) {
      type += ": ";
      for (std::size_t k = 0; k < spec.choices.size(); ++k)
        type += (k ? " \\| " : "") + std::string("`") + spec.choices[k] + "`";
    }
    md << "| `" << spec.key << "` | " << type << " | " << (spec.unit.empty() ? "" : spec.unit)
       << " | " << value_text(spec.default_value) << " | " << spec.description << " |\n";
  }
  return md.str();
}

}  // namespace sphflood::scene
