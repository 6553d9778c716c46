// Google Benchmark micro-benchmarks of the neighbour search and the interaction kernels, on the
// state of the `sphflood bench` dam break a few steps after release (walls, a dry front).
//
//   sphflood_micro_bench [--benchmark_filter=...]   (argument: fluid particles)
//
// Not a ctest test: timings on a shared machine are only comparable back to back.
#include <benchmark/benchmark.h>
#include <omp.h>

#include <cmath>
#include <memory>
#include <optional>
#include <random>
#include <vector>

#include "sphflood/bench/bench.hpp"
#include "sphflood/terrain/bed.hpp"
#include "sphflood/transport/diffusion.hpp"
#include "sphflood/transport/diffusivity.hpp"

namespace {

using namespace sphflood;

// The dam break of N particles advanced a few steps (so the front has spread and h varies),
// then handed over as its particle set (fluid rows) and configuration.
struct State {
  particles::FluidParticles f;
  integrate::SimulationConfig config;
};

const State& state(std::size_t n) {
  static std::size_t cached_n = 0;
  static std::unique_ptr<State> cached;
  if (!cached || cached_n != n) {
    bench::DamBreakOptions o;
    o.particles = n;
    o.transport = bench::Transport::kElder;
    bench::DamBreak d = bench::make_dam_break(o);
    integrate::Simulation sim(std::move(d.particles), d.config);
    for (int k = 0; k < 20; ++k) sim.advance_step(sim.time() + 10.0 * sim.last_dt());
    cached = std::make_unique<State>();
    cached->f = sim.particles();
    cached->f.resize(sim.fluid_count());
    cached->config = d.config;
    cached_n = n;
  }
  return *cached;
}

// A solver on a copy of the state, prepared (ghosts, grid, lists) and solved once.
// `keep_within`: the force pass keeps the candidates within support for the diffusion.
swe::SweParameters solver_parameters(const State& s, bool keep_within) {
  swe::SweParameters p = s.config.swe;
  p.keep_within = keep_within;
  return p;
}

struct Prepared {
  particles::FluidParticles f;
  swe::SweSolver solver;
  explicit Prepared(const State& s, bool keep_within = false)
      : f(s.f), solver(solver_parameters(s, keep_within), s.config.walls, nullptr) {
    solver.set_reference_h(1.2 * 1.0);
    solver.prepare(f, true);
    solver.solve_density(f);
  }
};

void set_threads(benchmark::State& st) { omp_set_num_threads(static_cast<int>(st.range(1))); }

void report(benchmark::State& st, std::size_t n) {
  st.SetItemsProcessed(static_cast<std::int64_t>(st.iterations()) * static_cast<std::int64_t>(n));
}

void BM_CellGrid(benchmark::State& st) {
  set_threads(st);
  const State& s = state(static_cast<std::size_t>(st.range(0)));
  std::vector<double> h(s.f.h);
  for (double& v : h) v *= 1.3;  // the solver's search margin
  neighbors::CellGrid grid;
  for (auto _ : st) {
    grid.build(s.f.x, s.f.y, h, 2);
    benchmark::DoNotOptimize(grid.order().data());
  }
  report(st, s.f.size());
}

void BM_NeighborList(benchmark::State& st) {
  set_threads(st);
  const State& s = state(static_cast<std::size_t>(st.range(0)));
  std::vector<double> h(s.f.h);
  for (double& v : h) v *= 1.3;
  neighbors::CellGrid grid;
  grid.build(s.f.x, s.f.y, h, 2);
  neighbors::NeighborList list;
  for (auto _ : st) {
    list.build(grid, neighbors::NeighborCriterion::kSymmetric);
    benchmark::DoNotOptimize(list.indices().data());
  }
  st.counters["entries_per_particle"] = static_cast<double>(list.entry_count()) / static_cast<double>(s.f.size());
  report(st, s.f.size());
}

// prepare(): ghosts, cell grid and lists together, as the time loop calls it.
void BM_Prepare(benchmark::State& st) {
  set_threads(st);
  Prepared p(state(static_cast<std::size_t>(st.range(0))));
  for (auto _ : st) p.solver.prepare(p.f, false);
  report(st, p.solver.fluid_count());
}

void BM_DensitySolve(benchmark::State& st) {
  set_threads(st);
  const State& s = state(static_cast<std::size_t>(st.range(0)));
  Prepared p(s);
  for (auto _ : st) {
    st.PauseTiming();
    // Back to the state's rho and h, so every iteration does the same Newton-Raphson work.
    std::copy(s.f.rho.begin(), s.f.rho.end(), p.f.rho.begin());
    std::copy(s.f.h.begin(), s.f.h.end(), p.f.h.begin());
    st.ResumeTiming();
    benchmark::DoNotOptimize(p.solver.solve_density(p.f));
  }
  report(st, p.solver.fluid_count());
}

void BM_Forces(benchmark::State& st) {
  set_threads(st);
  Prepared p(state(static_cast<std::size_t>(st.range(0))));
  for (auto _ : st) {
    p.solver.compute_accelerations(p.f);
    benchmark::DoNotOptimize(p.f.ax.data());
  }
  report(st, p.solver.fluid_count());
}

// One flow step of pollutant diffusion (Elder tensor, or isotropic D = 0.1 m^2/s for range 2 = 0):
// the diffusivity, the pair coefficients and the sub-steps (one at this state).
void BM_Diffusion(benchmark::State& st) {
  set_threads(st);
  const State& s = state(static_cast<std::size_t>(st.range(0)));
  Prepared p(s, true);
  p.solver.compute_accelerations(p.f);
  const bool elder = st.range(2) != 0;
  const auto params = elder ? s.config.diffusivity : transport::DiffusivityParameters::isotropic_constant(0.1);
  transport::DiffusionSettings settings = s.config.diffusion;
  transport::Diffusion diffusion(settings);
  transport::DiffusivityField field;
  const std::size_t n = p.solver.fluid_count();
  const double dt = 0.05;  // s, about the dam break's flow step at dx = 1 m
  const auto once = [&] {
    transport::evaluate_diffusivity(params, p.f, n, 2, field);
    return diffusion.advance(p.f, n, field, p.solver.neighbour_offsets(), p.solver.row_source(), dt,
                             p.solver.support_pairs());
  };
  once();  // sizes the work arrays (their first touch would otherwise weigh on few iterations)
  int substeps = 0;
  for (auto _ : st) {
    substeps = once().substeps;
    benchmark::DoNotOptimize(p.f.conc.data());
  }
  st.counters["substeps"] = substeps;
  report(st, n);
}

// The bed fit (MLS, every fluid particle every step) at 10 000 random points of a smooth
// 200 x 200 cell DEM (10 m cells, hills of 20 m): time per sample.
void BM_BedSample(benchmark::State& st) {
  const terrain::Dem dem = terrain::Dem::from_function(200, 200, 10.0, [](double x, double y) {
    return 100.0 + 20.0 * std::sin(x / 150.0) * std::cos(y / 110.0);
  });
  const terrain::BedParticles bed(dem, terrain::Roughness{0.03, {}, "constant"});
  const terrain::BedSampler sampler(bed);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(50.0, 1950.0);
  std::vector<Vec2> points(10000);
  for (Vec2& p : points) p = Vec2(u(rng), u(rng));
  for (auto _ : st)
    for (const Vec2& p : points) benchmark::DoNotOptimize(sampler.sample(p).elevation);
  st.SetItemsProcessed(static_cast<std::int64_t>(st.iterations()) * static_cast<std::int64_t>(points.size()));
}

void sizes(benchmark::internal::Benchmark* b) {
  for (long n : {10000L, 100000L})
    for (long t : {1L, 2L}) b->Args({n, t});
}
void diffusion_sizes(benchmark::internal::Benchmark* b) {
  for (long n : {10000L, 100000L})
    for (long elder : {0L, 1L}) b->Args({n, 1, elder});
}

BENCHMARK(BM_CellGrid)->Apply(sizes)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_NeighborList)->Apply(sizes)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Prepare)->Apply(sizes)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_DensitySolve)->Apply(sizes)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Forces)->Apply(sizes)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Diffusion)->Apply(diffusion_sizes)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_BedSample)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
