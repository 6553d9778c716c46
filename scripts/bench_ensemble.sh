#!/usr/bin/env bash
# Members per hour of `sphflood ensemble` on the real-valley scene (data_samples/lefthand_valley,
# SPACING m, 6 100 particles at 17 m, DURATION s simulated), 1 rank x 2 threads against 2 ranks x 1 thread
# (mpirun); the maps of the two runs are compared bit for bit. Usage: bench_ensemble.sh [M] [DURATION]
# [SPACING]: SPACING 5.5 with DURATION 8 is the real-valley bench scene of scripts/run_bench.sh
# (55 000 particles).
set -euo pipefail
cd "$(dirname "$0")/.."
M=${1:-4}
DURATION=${2:-60}
SPACING=${3:-17}
EXE=build/release/sphflood
OUT=${BENCH_OUT:-$(mktemp -d)}
mkdir -p "$OUT"
export OMP_WAIT_POLICY=PASSIVE
# Open MPI refuses root unless told (CI containers run as root).
if [ "$(id -u)" -eq 0 ]; then export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1; fi
ARGS=(ensemble --scene data_samples/lefthand_valley/scene.toml --members "$M" --seed 1
      --set "run.duration_s=$DURATION" --set "run.output_every_s=$DURATION" --set "fluid.spacing_m=$SPACING"
      --set "ensemble.vary=roughness=lognormal(0.035,0.2); transport.alpha_trans=uniform(0.3,0.9)"
      --set "ensemble.source_disc=464300,4447020,100" --quiet)
# Members per hour of wall time, and per hour of CPU time (user + system of every process, from
# /usr/bin/time: on a shared machine the better number to compare), with the load average.
rate() { python3 -c "import json,sys; s=json.load(open('$1/ensemble_summary.json')); \
cpu=sum(float(x) for x in open('$1.time').read().split()[1:3]); \
print(f\"{s['members_done']} members in {s['wall_time_s']:.1f} s: {3600*s['members_done']/s['wall_time_s']:.0f} members/hour, \
{3600*s['members_done']/cpu:.0f} per CPU hour\")"; }
load() { cut -d' ' -f1 /proc/loadavg; }
echo "load average before: $(load)"
OMP_NUM_THREADS=2 /usr/bin/time -f "%e %U %S" -o "$OUT/serial.time" "$EXE" "${ARGS[@]}" --out "$OUT/serial" --threads 2
echo "1 rank x 2 threads: $(rate "$OUT/serial") (load average $(load))"
OMP_NUM_THREADS=1 /usr/bin/time -f "%e %U %S" -o "$OUT/mpi.time" mpirun -np 2 --oversubscribe "$EXE" "${ARGS[@]}" \
  --out "$OUT/mpi" --threads 1
echo "2 ranks x 1 thread: $(rate "$OUT/mpi") (load average $(load))"
for f in "$OUT"/serial/*.tif; do
  cmp -s "$f" "$OUT/mpi/$(basename "$f")" || { echo "maps differ: $(basename "$f")"; exit 1; }
done
echo "maps identical bit for bit ($(ls "$OUT"/serial/*.tif | wc -l) rasters); results in $OUT"
