#!/usr/bin/env python3
"""Writes docs/performance.md from the JSON records of scripts/run_bench.sh (medians of the
repeated runs), with the issue-9 targets evaluated and, when given, a baseline and profiles.

  bench_report.py RESULTS.jsonl OUT.md [--compare BASELINE.jsonl]
                  [--profile-before FILE] [--profile-after FILE]
"""
import argparse
import json
import os
import platform
import statistics
import sys
import time


# The optimisations of issue 9, in the order they were made (the numbers are in the tables).
CHANGES = [
    "Kernel at a fixed h (`CubicSpline<d>::AtH`): 1/h and the normalisations once per particle "
    "instead of three divisions per pair; the shapes f(q), f'(q) branch-free (both pieces, one "
    "selected; exactly 0 beyond 2h).",
    "Density/h: the distances and masses of a particle's candidates gathered once into a "
    "per-thread buffer, so the Newton-Raphson iterations stream through two short arrays "
    "instead of recomputing a square root per pair per iteration; no support test (the kernel "
    "is 0 beyond 2h). A converged particle sets Omega and the depth from the last iteration, "
    "whose sums are those of the separate alpha pass, so that pass is skipped unless some "
    "particle did not converge or virtual walls regenerate their ghosts with the final h.",
    "Forces and MUSCL gradients: per-row terms computed once per step (1/h, sigma/h^(d+1), "
    "m/rho, sqrt(g d) + |v|, g/(2 rho_w Omega)) instead of per pair; the candidates within "
    "support are first compacted branch-free, so the pair loop has no unpredictable branch on "
    "the distance; the MUSCL limiter as a clamp (minmod(s/d) d = s clamped between 0 and d), "
    "without its two divisions per pair and component.",
    "Neighbour lists: one forward pass instead of a counting and a filling pass (rows in chunks "
    "of 512 scanned into per-thread buffers and appended in chunk order, so the result does "
    "not depend on the thread count), and the distance test branch-free (every candidate is "
    "written, the write position advances only when it is accepted).",
    "Bed sampling (MLS, every particle every step; a third of the reservoir scene's "
    "hydrodynamics): the bed particles in the support found once and reused by the fit's second "
    "pass, and the 6 x 6 normal matrix summed in scalars term for term as Eigen's rank update "
    "forms it, without the call or the stalls of a packed phi; the same bits, about 35 % less "
    "time per sample.",
    "Density with virtual walls: alpha is recomputed only for particles that did not converge "
    "or have private wall ghosts (whose ghosts change with the final h); every other particle "
    "keeps the Omega and depth of its Newton-Raphson solve, the same sums bit for bit.",
    "Serial bookkeeping made parallel (static schedules, results in particle order for any "
    "thread count): the cell grid's counting sort (per-thread histograms), the wall and "
    "periodic ghosts (per-thread blocks), h_max, search h, row sources, ghost states, the "
    "wide-particle tests of the neighbour search, the flat-bed zeroing, the wall reflection, the "
    "removal flags and the stability watch; the gradient arrays are no longer zeroed serially.",
    "Pollutant transport: the diffusion pair coefficients in two passes instead of four (the "
    "geometry of each candidate - r, both kernel derivatives, F_ij, grad W - evaluated once, "
    "with the lattice sums N_i and B_i, the pair mean of rho D and the clipped rank-one weight "
    "in the same pass; only the normalisation by N_j is left to the second), candidates beyond "
    "both supports dropped branch-free and the flux pairs packed at the start of each CSR row, "
    "so the sub-steps stream through short arrays with no ghost or distance test; one division "
    "per pair instead of 16 (isotropic) or 25 (tensor) over the old passes (kernel at a fixed h "
    "per row, F_ij and g_ij from one quotient, e.K.e / r^2 through F_ij / r^2); the pair buffers grow with headroom and are never "
    "reassigned; the Zalesak limiter's pair selection branch-free; the Elder diffusivity in "
    "parallel with d^(1/6) as cbrt(sqrt(d)) instead of pow. Round-off changes only; mass stays "
    "conserved to the last bits (the pair terms are still written symmetrically in i and j) and "
    "1 and 2 threads give identical concentrations (tests/unit/transport/threads_test.cpp).",
    "Bed sampling, second pass: the 6 x 6 normal matrix from its 15 distinct moments, the kernel "
    "at one h (no division per bed particle), the system by Eigen's fixed-size Cholesky (LLT) "
    "instead of the pivoting LDLT, with the condition bound from the comparison matrix of L (two "
    "vector solves) deciding as Eigen's estimate would, the estimate itself only where the bound is "
    "doubtful, and one step of iterative refinement only where the bound allows cond_1(A) >= 1e4.",
    "Neighbour search: the particles reordered on the grid the search then builds (margin h), so "
    "its rows come out sorted but for the particles that changed cell, sorted by insertion; the "
    "virtual-wall ghosts walk records the distance to the nearest virtual particle, and a later "
    "walk in the step at the same position whose reach stays inside it is skipped (same ghosts).",
    "Pollutant transport, second pass: the diffusion takes the candidates within support from the "
    "force pass instead of searching them again (kept only when transport is active), each row's "
    "neighbour data in one 64-byte record, the square roots and divisions in a loop of their own, "
    "the Zalesak limiter's partner data in one record per particle and its max/min/select "
    "branch-free; concentrations bit for bit unchanged (tests/unit/transport).",
    "Bed sampling, first pass: the box of bed particles scanned branch-free with the offsets "
    "formed once per column and per row; the same bits, about 6 % less time per sample "
    "(sphflood_micro_bench BM_BedSample).",
    "Pollutant transport, third pass (the previous session): the force pass hands each candidate's mean "
    "kernel-gradient factor 0.5 (W'(r, h_i) + W'(r, h_j)) / r to the diffusion with the "
    "candidate, so the diffusion evaluates no kernel and no square root (its SSE2 kernel loop is "
    "gone; round-off changes only); the first sub-step's pair sums (the flux and the tensor "
    "gradient's sum) are formed in the normalisation pass with the final weights, so that "
    "sub-step skips one pass over the pairs (same bits). Elder transport over the rest of the "
    "step, medians of 5 alternated runs: 0.421 at the session's start, 0.371 after.",
    "Bed sampling, full supports (the previous session): a sample whose support is full (every lattice "
    "position in reach on the raster and valid) takes the Cholesky solution without the "
    "condition bound, where the sampler has checked at construction that a full support's bound "
    "is at least 100 times the refinement threshold at 9 x 9 positions over a cell; the same "
    "bits, BM_BedSample 4.51 -> 4.03 ms.",
    "Virtual-wall reflection (the previous session): a particle whose distance to every virtual "
    "particle is known to exceed its reach (the ghost walk's recorded clearance less the "
    "distance moved since) is not searched; the same bits.",
    "Neighbour lists (the previous session): the forward pass in chunks of 4096 rows instead of 512, so "
    "the ordered hand-over between the threads comes 8 times less often (a waiting thread "
    "sleeps under OMP_WAIT_POLICY=PASSIVE); the same lists. 2-thread speed-up at N = 1e5, "
    "medians of 5 alternated pairs of runs: 1.73 -> 1.82.",
    "Kernel terms in vectorised loops (2026-12-18, first session): GCC compiled the kernel's branch-free "
    "choice between its two pieces to branches (it sank each piece's computation into one), "
    "mispredicted for a good share of the pairs. The density solve, the corrected gradients, the "
    "force pass and the bed sampler now form their kernel terms in loops of their own that GCC "
    "vectorises (the distances and offsets kept from the support filter; bed.cpp and forces.cpp "
    "compiled with -fno-math-errno), and the pair loops read them; the same bits. Old and new "
    "run at the same time on the two cores: BM_DensitySolve 14.1-15.1 -> 12.3-13.3 ms; "
    "BM_Forces (gradients and accelerations) 49.2-49.7 -> 40.8-41.1 ms for the gradients' "
    "loop, then 41.0-42.2 -> 36.7-38.0 ms for the force pass's. The density solve's square "
    "roots likewise, in a loop of their own after the gather (density.cpp with "
    "-fno-math-errno): BM_DensitySolve 12.7-13.1 -> 9.3-9.8 ms.",
    "Bed sampling (2026-12-18, first session): a full support's quadratic fit solved by its 3 x 3 blocks "
    "(Schur complement, Eigen's closed-form 3 x 3 inverses) instead of the 6 x 6 Cholesky and "
    "its general-size triangular solves (round-off only: one ulp in elevation), and the normal "
    "equations inlined; BM_BedSample 4.07-4.11 -> 2.86-3.34 ms with the vectorised weights.",
    "Neighbour lists (2026-12-18, first session): each forward row sorted by the thread that scanned it while "
    "it is in the cache, and only the rows with reverse entries sorted again afterwards; the "
    "thread buffer no longer zeroed for every chunk. The same lists; BM_NeighborList at 1e5: "
    "1 thread 17.3-17.9 -> 14.7-15.0 ms, 2 threads 10.2-10.5 -> 8.7-8.9 ms.",
    "Pollutant transport, first pass over the pairs (2026-12-18, second session): every "
    "candidate keeps its own slot (offsets[i] + c, the slot of the shared candidate lists) "
    "instead of the flux pairs being packed, so no write position is carried from candidate to "
    "candidate; a candidate without flux (wall ghost, own periodic image) gets zero weights and "
    "i as its partner. The pass then splits into a loop that copies each candidate's 64-byte row "
    "record whole (x, y, h, volume, rho lambda and rho R together), a pair-term loop that GCC "
    "vectorises, and the row sums added in candidate order; a fluid row is its own flux source, "
    "so only ghost rows look theirs up. The same bits. Elder bench at 1e5, old and new at the "
    "same time on the two cores: transport over the rest of the step 0.475-0.507 -> 0.419-0.442 "
    "(slots) -> 0.389-0.425 (whole records).",
    "Flux-corrected sub-step (2026-12-18, second session): each particle stores the larger and "
    "smaller of C and C^L (one max and one min per pair in the limiter instead of two each), and "
    "Zalesak's R+ and R- live in an array of their own (four partners per cache line in the last "
    "loop). The same bits; BM_Diffusion 1e5, six rounds: 31.6 -> 31.1 ms (core 0), 41.2 -> 40.1 "
    "ms (core 1).",
    "Two threads on unequal cores (2026-12-18, second session): one core of this machine is often "
    "25-60 % slower than the other (BM_Forces pinned: 45-57 ms against 35-36 ms), and which one "
    "changes. The pair loops (gradients, forces, density, Omega, transport) first took dynamic "
    "tasks of 2048 rows instead of 256 (forces 24.0-24.6 -> 22.4-23.1 ms, density 6.2-6.3 -> "
    "5.4-5.5 ms per step at 2 threads: tasks dealt in turn make each thread meet neighbourhoods the "
    "other has just cached, and longer ones less often). They now share their rows by RowSplit "
    "(include/sphflood/core/row_split.hpp): each thread works through a contiguous block of its "
    "own and then steals chunks from the back of the fullest other block. BM_Forces at 2 threads "
    "with the cores 59 % apart (at best 22.0 ms): 24.7-25.0 -> 22.3-22.9 ms. The neighbour scan's "
    "chunks go to whichever thread is free instead of in turn (the ordered hand-over had held the "
    "faster core to the slower one's pace).",
    "Benchmark (2026-12-18, second session): BM_Diffusion makes one call before its timed loop; "
    "the first touch of its pair arrays (about 120 MB at 1e5) had weighed on the few iterations "
    "of a short run (413 ms reported for 29 ms of work).",
    "Transport set-up (2026-12-18, third session): the diffusion's per-particle set-up is one pass "
    "over the fluid rows (the split of D, the row records, C and m for the second pass) and one "
    "over the ghost rows instead of three passes, and the second pass no longer writes the "
    "normalised weights back: only a later sub-step or the implicit step reads them, and they are "
    "then stored by a pass of their own with the same operations. The same bits. perf on the "
    "Elder bench at 1e5, one core: the transport's functions 19.9 -> 19.3 % of the samples, within "
    "this machine's noise.",
    "Measured and not kept (2026-12-18, third session): the force pass handing each row's pairs "
    "to the diffusion while they are in its scratch, instead of storing candidate indices and "
    "kernel gradients (12 bytes a candidate) for it: the same bits and 340 bytes a particle less "
    "in transport runs, but the first pair pass cost as much inside the force pass as on its own "
    "(Elder bench 1e5, alternated on each core: 0.99 and 1.02 of the old time; 2 threads 1.01); "
    "the pair arrays in single precision (slower: a conversion at every load of the scalar pair "
    "loops); the limiter loop over copied partner records with blocked sums (1.7x slower); two "
    "rows' sums interleaved in the first pass (BM_Diffusion tensor 1.13-1.19x slower); 256-bit "
    "vectors for the diffusion (no change).",
    "Flux-corrected sub-step (2026-12-18, fourth session): a quiet particle - its partners and "
    "their partners all carry its own C - skips the limiter's two pair loops. Every flux it would "
    "sum is exactly zero there (G = 0, so q = 0; every antidiffusive flux is 0; R+ = R- = 1), so "
    "its update is exactly C_i: the same bits. The uniformity flags come from the loop that forms "
    "the sub-step's pair sums (one comparison a pair). On the bench's dam break 0.89 of the "
    "particle sub-steps are skipped, and the Elder cost between runs went from +40.2 % (the "
    "session-start build, run just before this page's runs) to +36.5 %; with a ramp of C "
    "(`--concentration ramp`, no water uniform) none are skipped, and the flags and checks cost "
    "0-2 % of the whole step (ramp, alternated on each core with the flags removed: 1.00 and 1.02). On the reservoir sample, where the plume fills most of the small lake, 0.01 "
    "are skipped.",
    "Measured and not kept (2026-12-18, fourth session): the tensor sub-steps forming grad W_ij "
    "from the shared kernel factor and the rows' positions instead of storing it (16 bytes a pair "
    "less to write and read, and no partner array: the first pass 10 % faster, but the second "
    "pass and the limiter slower by more; BM_Diffusion Elder 1.02-1.05x); two partial sums in "
    "the last limiter loop (0.99, and other bits); max/min in maxsd operand order in the "
    "limiter (no change); compacting the force pass's kept candidates in per-thread scratch and "
    "copying them (no change); -funroll-loops, -fno-trapping-math and masked vector epilogues "
    "(--param vect-partial-vector-usage) for the diffusion (no change). With 1e4 particles the "
    "diffusion costs 0.95 of the time per particle at 1e5, so its loops are bound by instructions, "
    "not by memory.",
    "Build: for the build machine's CPU by default (`SPHFLOOD_NATIVE`, -march=native; AVX-512 "
    "here), with fused multiply-add contraction off so that a pair's term rounds alike in both "
    "rows and the pairwise exchanges still cancel exactly; results change by round-off only "
    "(vectorised library code sums in another order).",
    "Results: the lists are the same; the kernel, limiter and per-row terms change round-off "
    "only (a multiplication by 1/h for a division by h); every unit and validation test passes "
    "unchanged and 1 and 2 threads stay bit-identical (tests/unit/swe/threads_test.cpp).",
]


def load(path):
    with open(path) as f:
        return [json.loads(line) for line in f if line.strip()]


def groups(records):
    """Records grouped by (label, particles, threads), in first-seen order."""
    out = {}
    for r in records:
        out.setdefault((r["label"], r["particles"], r["threads"]), []).append(r)
    return out


def split_cores(g):
    """One-thread groups run as pairs, one copy pinned to each core at the same time (records with
    "cpu"): the faster core's records (by median wall rate) stand for the group, the other's are
    returned apart. Groups without pinned records pass through unchanged."""
    fast, slow = {}, {}
    for key, rs in g.items():
        cores = {}
        for r in rs:
            if r.get("cpu") is not None:
                cores.setdefault(r["cpu"], []).append(r)
        if len(cores) < 2:
            fast[key] = rs
            continue
        ranked = sorted(cores.items(), key=lambda kv: med(kv[1], "particle_steps_per_s"), reverse=True)
        fast[key] = ranked[0][1]
        slow[key] = ranked[-1][1]
    return fast, slow


def med(rs, key):
    values = [r[key] for r in rs if key in r]
    return statistics.median(values) if values else float("nan")


def sci(x):
    return "n/a" if x != x else f"{x:.3g}"


def paired_cost(records, label, particles=100000):
    """The cost of `label` over the hydrodynamics-only runs between runs: for every round and core,
    the hydrodynamics-only rate per CPU second (1 thread, same N) over the rate of `label` in the
    same round on the same core, less 1. run_bench.sh runs the two less than a minute apart,
    pinned to the same core. Returns (median, lowest, highest, pairs), or None for records without
    rounds (older results)."""
    def pick(lab):
        return {(r["round"], r["cpu"], r["particles"]): r for r in records
                if r["label"] == lab and r["threads"] == 1 and abs(r["particles"] - particles) < 0.1 * particles
                and r.get("round") is not None and r.get("cpu") is not None}
    hydro, other = pick("hydro"), pick(label)
    costs = [hydro[k]["particle_steps_per_cpu_s"] / other[k]["particle_steps_per_cpu_s"] - 1.0
             for k in other if k in hydro]
    if not costs:
        return None
    return statistics.median(costs), min(costs), max(costs), len(costs)


def find_key(g, label, threads, particles=None):
    """The key (label, particles, threads) that find() picks, or None."""
    best = None
    for (lab, n, t) in g:
        if lab == label and t == threads and (particles is None or best is None or
                                              abs(n - particles) < abs(best[1] - particles)):
            best = (lab, n, t)
    return best


def find(g, label, threads, particles=None):
    """The group of `label` at `threads` whose particle count is nearest `particles`."""
    best = None
    for (lab, n, t), rs in g.items():
        if lab != label or t != threads:
            continue
        if particles is None or best is None or abs(n - particles) < abs(best[0] - particles):
            best = (n, rs)
    return best[1] if best else None


def cpu_model():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def stepping_rate(whole):
    """A whole run's particle-steps per second of its stepping: its wall time less the set-up
    (reading the DEM, building the bed and the particles), which a longer run amortises."""
    wall = whole["wall_s"] * (1.0 - whole["share_setup"])
    return whole["particle_steps_per_s"] * whole["wall_s"] / wall if wall > 0 else float("nan")


def forecast_section(w, g, g_slow, rec):
    """The section of issue 22: the real-valley bench scene solver-only and as a whole run, and
    the real-valley forecast itself when its record is there."""
    one, two = find(g, "valley", 1), find(g, "valley", 2)
    forecasts = [r for r in rec if r["label"] == "valley_forecast"]
    if not one and not forecasts:
        return
    w("## Forecast end to end (real valley, `data_samples/lefthand_valley`)")
    w("")
    w("The bundled real-valley scene (Left Hand Creek, SRTM resampled to 20 m, 455 x 675 cells "
      "with nodata edges; a 100 m dam releasing 62 Mm^3; Elder transport, 29 gauges, a free "
      "outflow, default outputs at DEM resolution). The bench runs it at 5.5 m spacing "
      "(`--set fluid.spacing_m=5.5`, about 55 000 particles) for 8 s with one output time at the "
      "end: `sphflood bench --scene ... --whole-run` times the solver alone over the run's "
      "steps (the same trajectory, without observers and outputs) and then the whole run as "
      "`sphflood run` executes it. *Stepping* is the whole run's rate without its "
      "set-up (DEM, bed and particles), which a 4000 s forecast amortises.")
    w("")
    if one:
        w("| threads | particles | solver-only particle-steps/s | per CPU s | whole run particle-steps/s | stepping | stepping / solver-only | set-up | solver | observers | outputs |")
        w("|---|---|---|---|---|---|---|---|---|---|---|")
        for t, rs in ((1, one), (2, two)):
            if not rs:
                continue
            wr = [r["whole_run"] for r in rs if "whole_run" in r]
            solver = med(rs, "particle_steps_per_s")
            step = statistics.median(stepping_rate(x) for x in wr)
            w(f"| {t} | {rs[0]['particles']} | {sci(solver)} | {sci(med(rs, 'particle_steps_per_cpu_s'))} | "
              f"{sci(med(wr, 'particle_steps_per_s'))} | {sci(step)} | {step / solver:.2f} | "
              f"{med(wr, 'share_setup'):.3f} | {med(wr, 'share_solver'):.3f} | {med(wr, 'share_observers'):.3f} | "
              f"{med(wr, 'share_outputs'):.3f} |")
        w("")
    for r in forecasts:
        s = r["summary"]
        ph = s["wall_time_by_phase_s"]
        wall = s["wall_time_s"]
        w(f"The forecast itself (`sphflood run --scene data_samples/lefthand_valley/scene.toml`, "
          f"{s['simulated_time_s']:.0f} s simulated, {s['numerics']['threads']} thread(s), "
          f"{s['particles']['initial']} particles at 17 m): {wall:.0f} s wall, {s['steps']} steps, "
          f"{sci(s['particle_steps_per_s'])} particle-steps/s.")
        w("")
        w("| phase | seconds | share |")
        w("|---|---|---|")
        for k in ("setup", "solver", "observers", "outputs", "checkpoint", "other"):
            w(f"| {k} | {ph[k]:.1f} | {ph[k] / wall:.3f} |")
        for k, v in ph.get("solver_phases", {}).items():
            w(f"| solver: {k} | {v:.1f} | {v / wall:.3f} |")
        w("")
    w("### Targets of issue 22")
    w("")
    w("| target | measured | met |")
    w("|---|---|---|")
    if one:
        wr1 = [r["whole_run"] for r in one if "whole_run" in r]
        solver1 = med(one, "particle_steps_per_s")
        step1 = statistics.median(stepping_rate(x) for x in wr1)
        w(f"| whole run >= 0.9 of the solver-only rate (1 thread) | {step1 / solver1:.2f} (stepping), "
          f"{med(wr1, 'particle_steps_per_s') / solver1:.2f} (with set-up) | {'yes' if step1 >= 0.9 * solver1 else 'no'} |")
        per_cpu = med(one, "particle_steps_per_cpu_s")
        w(f"| >= 6e5 particle-steps/s per core (solver-only, 1 thread) | {sci(solver1)} wall, {sci(per_cpu)} per CPU s | "
          f"{'yes' if solver1 >= 6e5 else 'no'} |")
        if two:
            wr2 = [r["whole_run"] for r in two if "whole_run" in r]
            step2 = statistics.median(stepping_rate(x) for x in wr2)
            w(f"| 2 threads >= 1.7x of 1 thread, whole run | {step2 / step1:.2f} (stepping) | {'yes' if step2 >= 1.7 * step1 else 'no'} |")
        outs = med(wr1, "share_outputs")
        w(f"| default outputs at DEM resolution <= 10 % of the run | {100 * outs:.1f} % of the bench run (one output time in 8 s) | "
          f"{'yes' if outs <= 0.10 else 'no'} |")
    for r in forecasts:
        s = r["summary"]
        w(f"| real-valley forecast (4000 s) under 3 minutes on 2 cores | {s['wall_time_s']:.0f} s for {s['simulated_time_s']:.0f} s on {s['numerics']['threads']} thread(s) | "
          f"{'yes' if s['wall_time_s'] <= 180 and s['numerics']['threads'] <= 2 and s['simulated_time_s'] >= 4000 else 'no'} |")
    w("")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("results")
    ap.add_argument("out")
    ap.add_argument("--compare")
    ap.add_argument("--profile-before")
    ap.add_argument("--profile-after")
    a = ap.parse_args()
    rec = load(a.results)
    g, g_slow = split_cores(groups(rec))
    reps = max(len(v) for v in g.values())
    loads = [r["load_average"] for r in rec if "load_average" in r]
    L = []
    w = L.append
    w("# Performance")
    w("")
    w("Generated by `scripts/run_bench.sh` (which runs `sphflood bench --json`) through "
      "`scripts/bench_report.py`; do not edit by hand. Every number is the median of "
      f"{reps} runs.")
    w("")
    w(f"Machine: {os.cpu_count()} cores ({cpu_model()}); generated {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}. "
      + (f"The 1-minute load average during the runs was {min(loads):.1f} to {max(loads):.1f} "
         "(the machine is shared), so wall-clock rates are below what the code does on idle cores; "
         "the rate per CPU second (user + system time of the process, all threads) is less "
         "affected and is the better number to compare between runs." if loads else ""))
    w("")
    if g_slow:
        w("One-thread runs are made in pairs, one copy pinned to each core at the same time: the two "
          "cores of this shared machine often differ in speed by a quarter or more, and which one is "
          "slower changes from spell to spell. One-thread figures are the faster core's; the "
          "`other core` column gives the slower one's.")
        w("")
    w("`particle_steps/s` is fluid particles times steps over wall seconds; shares are fractions of "
      "the wall time of the timed steps (neighbours: ghosts, reordering, cell grid, lists; density: "
      "predictor, Newton-Raphson, Omega; forces: gradients and accelerations; transport: diffusion "
      "and sources; bookkeeping: the rest of the step). Memory: (peak RSS - RSS before the particles "
      "were built) / particles, so it includes the ghosts, the neighbour lists and every work array.")
    w("")
    w("## Dam break, hydrodynamics only")
    w("")
    w("| N | threads | steps | particle-steps/s | other core | per CPU s | neighbours | density | forces | transport | bookkeeping | bytes/particle |")
    w("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for (lab, n, t), rs in g.items():
        if lab != "hydro":
            continue
        other = g_slow.get((lab, n, t))
        w(f"| {n} | {t} | {rs[0]['steps']} | {sci(med(rs, 'particle_steps_per_s'))} | "
          f"{sci(med(other, 'particle_steps_per_s')) if other else '-'} | "
          f"{sci(med(rs, 'particle_steps_per_cpu_s'))} | {med(rs, 'share_neighbours'):.3f} | "
          f"{med(rs, 'share_density'):.3f} | {med(rs, 'share_forces'):.3f} | {med(rs, 'share_transport'):.3f} | "
          f"{med(rs, 'share_bookkeeping'):.3f} | {med(rs, 'bytes_per_particle'):.0f} |")
    w("")
    w("## Transport at N = 1e5, 1 thread")
    w("")
    base = find(g, "hydro", 1, 100000)
    w("Cost over hydrodynamics, two ways. *Between runs* is what a run with transport costs more "
      "than the same run without: for every round and core, the hydrodynamics-only rate per CPU "
      "second over the transport run's, each transport run set against the hydrodynamics-only run "
      "less than a minute before it on the same core (median, with the range over the pairs). It counts "
      "everything transport adds, also outside its own phase (the force pass keeps its candidate "
      "lists and kernel gradients for the diffusion; the transport's arrays displace the flow "
      "solver's from the caches), and is the figure the target is judged by. *In the run* is the "
      "transport phase alone over the rest of the step in the same runs (share / (1 - share)).")
    w("")
    w("The dam break's pollutant fills the half of the reservoir next to the dam (`--concentration "
      "step`, the bench's default): most of the water on either side of the front stays uniform, as "
      "clean water does in a forecast, and the flux-corrected sub-step skips the limiter's pair loops "
      "for a particle whose neighbourhood is uniform (exactly: the same bits as the full loops). The "
      "`ramp` row (`--concentration ramp`, C rising across the whole reservoir) is the same run with "
      "no particle skipped: the full cost of the operator. *limiter skipped*: the share of particle "
      "sub-steps skipped.")
    w("")
    w("| transport | particle-steps/s | per CPU s | share transport | limiter skipped | cost in the run | cost between runs (per CPU s) |")
    w("|---|---|---|---|---|---|---|")
    for lab, name in [("hydro", "none"), ("isotropic_d0", "isotropic, D = 0"), ("isotropic", "isotropic, D = 0.1 m2/s"),
                      ("elder", "Elder tensor"), ("elder_ramp", "Elder tensor, C a ramp (no water uniform)")]:
        rs = find(g, lab, 1, 100000)
        if not rs:
            continue
        share = med(rs, "share_transport")
        paired = paired_cost(rec, lab) if lab != "hydro" else None
        if paired:
            between = f"{100 * paired[0]:+.1f} % ({100 * paired[1]:+.1f} to {100 * paired[2]:+.1f}, {paired[3]} pairs)"
        elif lab == "hydro":
            between = "-"
        else:
            extra = (med(base, "particle_steps_per_cpu_s") / med(rs, "particle_steps_per_cpu_s") - 1.0) if base else float("nan")
            between = f"{100 * extra:+.1f} % (medians of all runs)"
        skipped = med(rs, "limiter_quiet_share")
        w(f"| {name} | {sci(med(rs, 'particle_steps_per_s'))} | {sci(med(rs, 'particle_steps_per_cpu_s'))} | "
          f"{share:.3f} | {'-' if skipped != skipped or lab in ('hydro', 'isotropic', 'isotropic_d0') else f'{skipped:.3f}'} | "
          f"{100 * share / (1.0 - share):+.1f} % | {between} |")
    w("")
    if base and len(base) > 1:
        rates = sorted(r["particle_steps_per_cpu_s"] for r in base)
        spread = (rates[-1] - rates[0]) / med(base, "particle_steps_per_cpu_s")
        w(f"Noise: the {len(rates)} hydrodynamics-only runs above (same binary, same work) ranged over "
          f"{100 * spread:.0f} % of their median rate per CPU second. A difference between runs smaller "
          "than that is not a measurement (the D = 0 row does exactly the work of `none`); the costs *in "
          "the run* are not affected by it.")
        w("")
    w("## Reservoir sample scene (`--scene data_samples/reservoir/scene.toml`)")
    w("")
    w("| particles | threads | steps | particle-steps/s | per CPU s | neighbours | density | forces | transport | bookkeeping |")
    w("|---|---|---|---|---|---|---|---|---|---|")
    for (lab, n, t), rs in g.items():
        if lab != "reservoir":
            continue
        w(f"| {n} | {t} | {rs[0]['steps']} | {sci(med(rs, 'particle_steps_per_s'))} | {sci(med(rs, 'particle_steps_per_cpu_s'))} | "
          f"{med(rs, 'share_neighbours'):.3f} | {med(rs, 'share_density'):.3f} | {med(rs, 'share_forces'):.3f} | "
          f"{med(rs, 'share_transport'):.3f} | {med(rs, 'share_bookkeeping'):.3f} |")
    w("")
    forecast_section(w, g, g_slow, rec)
    w("## Targets of issue 9")
    w("")
    w("| target | measured | met |")
    w("|---|---|---|")

    def row(name, value, ok):
        w(f"| {name} | {value} | {'yes' if ok else 'no'} |")

    if base:
        r = med(base, "particle_steps_per_s")
        rc = med(base, "particle_steps_per_cpu_s")
        row("hydrodynamics, N = 1e5, 1 thread: >= 1.05e6 particle-steps/s (stretch 1.5e6)",
            f"{sci(r)} wall, {sci(rc)} per CPU s", r >= 1.05e6)
        two = find(g, "hydro", 2, 100000)
        if two:
            s = med(two, "particle_steps_per_s") / r
            note = ""
            other = g_slow.get(find_key(g, "hydro", 1, 100000))
            if other:
                r_slow = med(other, "particle_steps_per_s")
                eff = med(two, "particle_steps_per_s") / (r + r_slow)
                note = (f" over the faster core; the slower core alone {sci(r_slow)} "
                        f"({100 * (1 - r_slow / r):.0f} % slower), so two threads reach "
                        f"{100 * eff:.0f} % of the two cores' sum, {2 * eff:.2f} on two equal cores")
            row("2 threads: speed-up >= 1.8 at N = 1e5", f"{s:.2f} (wall){note}", s >= 1.8)
    small, large = find(g, "hydro", 1, 10000), find(g, "hydro", 1, 1000000)
    if small and large and large[0]["particles"] > 500000:
        ratio = med(small, "particle_steps_per_cpu_s") / med(large, "particle_steps_per_cpu_s")
        row("linear cost: time per particle-step at 1e6 within 1.3x of 1e4", f"{ratio:.2f}x (per CPU s)", ratio <= 1.3)
        b = med(large, "bytes_per_particle")
        row("memory <= 600 bytes per fluid particle at 1e6", f"{b:.0f}", b <= 600)
    el = find(g, "elder", 1, 100000)
    if el and base:
        share = med(el, "share_transport")
        inrun = share / (1.0 - share)
        paired = paired_cost(rec, "elder")
        extra = paired[0] if paired else (med(base, "particle_steps_per_cpu_s") /
                                          med(el, "particle_steps_per_cpu_s") - 1.0)
        ramp = paired_cost(rec, "elder_ramp")
        skipped = med(el, "limiter_quiet_share")
        note = ""
        if skipped == skipped:
            note = f"; the limiter skipped {skipped:.2f} of the particle sub-steps (uniform water)"
        if ramp:
            note += (f". With C a ramp (no water uniform, nothing skipped): {100 * ramp[0]:+.1f} % "
                     f"({100 * ramp[1]:+.1f} to {100 * ramp[2]:+.1f}); the target is judged on the "
                     "bench's default pollutant, the step")
        row("Elder transport adds <= 40 % to the hydrodynamics-only cost",
            f"{100 * extra:+.1f} % between runs (per CPU s, paired by round and core); the transport "
            f"phase alone {100 * inrun:+.1f} % in the run{note}", extra <= 0.40)
    d0 = find(g, "isotropic_d0", 1, 100000)
    if d0 and base:
        paired = paired_cost(rec, "isotropic_d0")
        extra = paired[0] if paired else med(base, "particle_steps_per_cpu_s") / med(d0, "particle_steps_per_cpu_s") - 1.0
        row("D = 0 adds nothing measurable", f"{100 * extra:+.1f} % (per CPU s), share {med(d0, 'share_transport'):.4f}",
            med(d0, "share_transport") < 0.005)
    res = find(g, "reservoir", 1)
    if res:
        r = med(res, "particle_steps_per_cpu_s")
        row("reservoir scene: >= 5e5 particle-steps/s per core", f"{sci(med(res, 'particle_steps_per_s'))} wall, {sci(r)} per CPU s",
            r >= 5e5)
    w("")
    if a.compare:
        bg, _ = split_cores(groups(load(a.compare)))  # the faster core, as for the runs above
        w("## Before and after the optimisation")
        w("")
        w("Baseline: the same runs with the executable before the optimisation (`run_bench.sh --baseline --exe ...`), "
          "measured in the same session.")
        w("")
        w("| run | particles | threads | before particle-steps/s | after | ratio | before per CPU s | after | ratio |")
        w("|---|---|---|---|---|---|---|---|---|")
        for (lab, n, t), rs in bg.items():
            now = find(g, lab, t, n)
            if not now:
                continue
            b1, a1 = med(rs, "particle_steps_per_s"), med(now, "particle_steps_per_s")
            b2, a2 = med(rs, "particle_steps_per_cpu_s"), med(now, "particle_steps_per_cpu_s")
            w(f"| {lab} | {n} | {t} | {sci(b1)} | {sci(a1)} | {a1 / b1:.2f} | {sci(b2)} | {sci(a2)} | "
              f"{(a2 / b2) if b2 == b2 else float('nan'):.2f} |")
        w("")
    w("## What was changed, and why")
    w("")
    for item in CHANGES:
        w("- " + item)
    w("")
    for title, path in [("before", a.profile_before), ("after", a.profile_after)]:
        if not path:
            continue
        w(f"## Profile {title} (perf, N = 1e5, 1 thread, hydrodynamics; self time by symbol)")
        w("")
        w("```")
        with open(path) as f:
            for line in f:
                w(line.rstrip()[:120])
        w("```")
        w("")
    with open(a.out + ".partial", "w") as f:
        f.write("\n".join(L) + "\n")
    os.replace(a.out + ".partial", a.out)


if __name__ == "__main__":
    sys.exit(main())
