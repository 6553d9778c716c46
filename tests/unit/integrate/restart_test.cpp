// Checkpoint and restore: a run interrupted and resumed equals the uninterrupted run bit for bit.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "sphflood/core/error.hpp"
#include "sphflood/integrate/simulation.hpp"
#include "sphflood/terrain/bed.hpp"
#include "sphflood/terrain/dem.hpp"
#include "support/particle_sets.hpp"

namespace {

using namespace sphflood;

struct Case {
  terrain::Dem dem = terrain::Dem::from_function(30, 20, 1.0, [](double x, double y) { return 0.02 * x + 0.01 * std::sin(y); });
  terrain::BedParticles bed{dem, terrain::Roughness{0.03, {}, "constant"}};
  terrain::BedSampler sampler{bed};

  integrate::SimulationConfig config() const {
    integrate::SimulationConfig c;
    c.walls.x_min = c.walls.y_min = 0.0;
    c.walls.x_max = 30.0;
    c.walls.y_max = 20.0;
    c.reorder_every = 7;  // reorderings before and after the checkpoint
    c.diffusivity = transport::DiffusivityParameters::flow_aligned(0.5, 0.05);
    c.sources.push_back(transport::Source::continuous("inflow", transport::Disc{Vec2(5, 10), 3.0}, 0.2, 0.0, 100.0));
    c.sources.push_back(transport::Source::instantaneous("late", transport::Disc{Vec2(20, 10), 3.0}, 1.0, 2.5));
    return c;
  }
  particles::FluidParticles water() const {
    // A dam break on the slope: 1 m of water left of x = 12 m, 0.5 m right of it.
    return sphflood::testing::square_lattice(
        {.dx = 0.5, .x_hi = 30.0, .y_hi = 20.0, .depth = [](double x, double) { return x < 12.0 ? 1.0 : 0.5; }});
  }
};

TEST(Restart, ResumedRunEqualsUninterruptedRunBitForBit) {
  const Case c;
  integrate::Simulation whole(c.water(), c.config(), &c.sampler);
  whole.advance(3.0);

  integrate::Simulation first(c.water(), c.config(), &c.sampler);
  // Interrupted after the step that crosses 1.7 s (as on SIGINT: the step is finished, none
  // is shortened, so both runs take the same steps).
  while (first.time() < 1.7) first.advance_step(3.0);
  StateRecord state;
  first.save(state);
  integrate::Simulation resumed = integrate::Simulation::restore(state, c.config(), &c.sampler);
  EXPECT_EQ(resumed.time(), first.time());
  resumed.advance(3.0);

  ASSERT_EQ(resumed.steps(), whole.steps());
  ASSERT_EQ(resumed.fluid_count(), whole.fluid_count());
  const auto& a = whole.particles();
  const auto& b = resumed.particles();
  for (std::size_t i = 0; i < whole.fluid_count(); ++i) {
    ASSERT_EQ(a.x[i], b.x[i]) << i;
    ASSERT_EQ(a.y[i], b.y[i]) << i;
    ASSERT_EQ(a.u_full[i], b.u_full[i]) << i;
    ASSERT_EQ(a.depth[i], b.depth[i]) << i;
    ASSERT_EQ(a.conc[i], b.conc[i]) << i;
  }
  EXPECT_EQ(resumed.pollutant_balance().injected, whole.pollutant_balance().injected);
  EXPECT_EQ(resumed.source_ledger().per_source[1].released, true);
  EXPECT_GT(whole.transport_totals().calls, 0);
}

// A 2-D channel on the slope with an inflow (discharge, C = 1) on the left and a free outflow on
// the right: the buffer particles, their interior states and the boundary ledgers are part of
// the checkpoint, so the resumed run takes the same steps and exchanges the same particles.
integrate::SimulationConfig open_channel(const Case& c) {
  integrate::SimulationConfig config = c.config();
  config.sources.clear();
  config.walls.x_min = -1e9;  // the ends are open: buffers, not walls
  config.walls.x_max = 1e9;
  boundaries::OpenBoundary in;
  in.name = "inflow";
  in.start = Vec2(0.0, 20.0);  // domain on the left of start -> end: x > 0
  in.end = Vec2(0.0, 0.0);
  in.discharge = boundaries::TimeSeries::constant(10.0);
  in.concentration = boundaries::TimeSeries::constant(1.0);
  boundaries::OpenBoundary out;
  out.name = "outflow";
  out.kind = boundaries::OpenBoundaryKind::kOutflow;
  out.start = Vec2(30.0, 0.0);
  out.end = Vec2(30.0, 20.0);
  config.open_boundaries = {in, out};
  return config;
}

TEST(Restart, OpenBoundariesResumeBitForBit) {
  const Case c;
  integrate::Simulation whole(c.water(), open_channel(c), &c.sampler);
  whole.advance(3.0);
  integrate::Simulation first(c.water(), open_channel(c), &c.sampler);
  while (first.time() < 1.7) first.advance_step(3.0);
  StateRecord state;
  first.save(state);
  integrate::Simulation resumed = integrate::Simulation::restore(state, open_channel(c), &c.sampler);
  resumed.advance(3.0);

  ASSERT_EQ(resumed.steps(), whole.steps());
  ASSERT_EQ(resumed.fluid_count(), whole.fluid_count());
  for (std::size_t i = 0; i < whole.fluid_count(); ++i) {
    ASSERT_EQ(whole.particles().x[i], resumed.particles().x[i]) << i;
    ASSERT_EQ(whole.particles().depth[i], resumed.particles().depth[i]) << i;
    ASSERT_EQ(whole.particles().conc[i], resumed.particles().conc[i]) << i;
  }
  for (std::size_t k = 0; k < 2; ++k) {
    const auto& a = whole.open_boundaries()[k].ledger();
    const auto& b = resumed.open_boundaries()[k].ledger();
    EXPECT_EQ(a.volume_in, b.volume_in);
    EXPECT_EQ(a.volume_out, b.volume_out);
    EXPECT_EQ(a.particles_in, b.particles_in);
    EXPECT_EQ(a.line_volume, b.line_volume);
  }
  EXPECT_GT(whole.open_boundaries()[0].ledger().particles_in, 0);  // the exchange ran
  // A record without them is refused for a run with them, and the other way round.
  StateRecord closed;
  integrate::Simulation(c.water(), c.config(), &c.sampler).save(closed);
  EXPECT_THROW(integrate::Simulation::restore(closed, open_channel(c), &c.sampler), InputError);
  EXPECT_THROW(integrate::Simulation::restore(state, c.config(), &c.sampler), InputError);
}

TEST(Restart, RefusesARecordWithoutParticles) {
  const Case c;
  StateRecord empty;
  EXPECT_THROW(integrate::Simulation::restore(empty, c.config(), &c.sampler), InputError);
}

// A checkpoint of another version: a key missing, or a list of another length, is refused as
// bad input that names the key, not read past its end (which was "internal error: map::at").
TEST(Restart, RefusesAnotherVersionsRecordNamingTheKey) {
  const Case c;
  StateRecord good;
  integrate::Simulation(c.water(), c.config(), &c.sampler).save(good);
  const auto message = [&](const StateRecord& r) {
    try {
      integrate::Simulation::restore(r, c.config(), &c.sampler);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  StateRecord missing = good;
  missing.scalars.erase("simulation/dt_min_unused");  // no such key: still accepted
  EXPECT_EQ(message(missing), "(accepted)");
  missing.scalars.erase("simulation/dt_prev");
  EXPECT_NE(message(missing).find("\"simulation/dt_prev\" is missing"), std::string::npos) << message(missing);
  StateRecord unnamed = good;
  unnamed.scalars.erase("simulation/removal/mass");
  unnamed.source = "out/checkpoint.h5 (format version 2)";
  EXPECT_NE(message(unnamed).find("checkpoint out/checkpoint.h5 (format version 2): \"simulation/removal/mass\" is missing"),
            std::string::npos)
      << message(unnamed);
  StateRecord ragged = good;
  ragged.arrays["simulation/particles/mass"].pop_back();
  EXPECT_NE(message(ragged).find("simulation/particles/mass"), std::string::npos) << message(ragged);
}

// Every value of a checkpoint is read by its own name: counts and totals are single entries,
// lists only hold one value per particle (fluid or buffer).
TEST(Restart, EveryCheckpointValueHasItsOwnName) {
  const Case c;
  integrate::SimulationConfig config = open_channel(c);
  config.sources = c.config().sources;
  integrate::Simulation sim(c.water(), config, &c.sampler);
  sim.advance(0.5);
  StateRecord r;
  sim.save(r);
  std::vector<std::size_t> per_particle = {sim.fluid_count()};
  for (const auto& z : sim.open_boundaries()) per_particle.push_back(z.particles().size());
  const auto particle_list = [&](std::size_t size) {
    return std::find(per_particle.begin(), per_particle.end(), size) != per_particle.end();
  };
  for (const auto& [key, v] : r.integers) EXPECT_TRUE(v.size() == 1 || particle_list(v.size())) << key;
  for (const auto& [key, v] : r.arrays) EXPECT_TRUE(particle_list(v.size())) << key;
  EXPECT_TRUE(r.integers.contains("simulation/removal/outside_domain"));
  EXPECT_TRUE(r.integers.contains("simulation/transport/calls"));
  EXPECT_TRUE(r.scalars.contains("simulation/open_boundaries/0/ledger/volume_in"));
  EXPECT_TRUE(r.integers.contains("sources/1/released"));
}

TEST(StateRecord, TypedReadsCheckKeyAndLength) {
  StateRecord r;
  r.scalars["a/t"] = 2.5;
  r.integers["a/n"] = {7};
  r.arrays["a/x"] = {1.0, 2.0};
  EXPECT_EQ(r.scalar("a/t"), 2.5);
  EXPECT_EQ(r.integer("a/n"), 7);
  EXPECT_EQ(r.array("a/x", 2).size(), 2u);
  EXPECT_THROW(r.array("a/x", 3), InputError);
  EXPECT_THROW(r.scalar("a/x"), InputError);  // an array is no scalar
  r.integers["a/n"].push_back(8);
  EXPECT_THROW(r.integer("a/n"), InputError);
}

}  // namespace
