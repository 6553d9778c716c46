#!/usr/bin/env bash
# The benchmark matrix: `sphflood bench --json` for N = 1e4, 1e5, 1e6 on 1 and 2 threads, the
# transport variants at N = 1e5, the bundled reservoir scene and the real-valley bench scene
# (data_samples/lefthand_valley at 5.5 m, 55 000 particles, timed solver-only and as a whole
# `sphflood run`), each run REPS times (default 3); the JSON records go to bench/results.jsonl
# under the output folder and docs/performance.md is generated from them
# (scripts/bench_report.py; nothing typed by hand).
#
#   scripts/run_bench.sh [--exe PATH] [--reps N] [--out DIR] [--quick | --baseline]
#                        [--profile FILE] [--compare BASELINE.jsonl]
#                        [--forecast | --forecast-from RUN_DIR]
#
# --forecast: also run the real-valley forecast itself (data_samples/lefthand_valley/scene.toml,
# 4000 s, all cores; about 3 minutes on 2 cores) and report its summary.json; --forecast-from
# RUN_DIR reports the summary.json of such a run made before (`sphflood run --scene ... --out
# RUN_DIR`) instead of running it again.
# --quick: N = 1e4 and 1e5 only (a few minutes). --baseline: only the runs that docs compare
# before and after (N = 1e5, both thread counts, Elder, the reservoir), no report; run it with
# --exe of an older build and pass its results.jsonl to a later run as --compare. --profile FILE: also record a perf profile of
# the N = 1e5 single-thread hydrodynamics run and write its top entries to FILE (needs
# linux-perf; perf is not a project dependency); PROFILE_BEFORE=FILE in the environment adds
# an earlier profile (written the same way with --baseline --profile) to the report. Timings on a shared machine are noisy: the
# records carry the CPU seconds and the load average as well as the wall time.
set -euo pipefail
cd "$(dirname "$0")/.."
EXE=build/release/sphflood
REPS=3
OUT=build/release/bench
QUICK=0
PROFILE=""
BASELINE=0
COMPARE=""
FORECAST=""
while [ $# -gt 0 ]; do
  case "$1" in
    --exe) EXE="$2"; shift 2 ;;
    --reps) REPS="$2"; shift 2 ;;
    --out) OUT="$2"; shift 2 ;;
    --quick) QUICK=1; shift ;;
    --profile) PROFILE="$2"; shift 2 ;;
    --baseline) BASELINE=1; shift ;;
    --compare) COMPARE="$2"; shift 2 ;;
    --forecast) FORECAST=run; shift ;;
    --forecast-from) FORECAST="$2"; shift 2 ;;
    *) echo "run_bench.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
[ -x "$EXE" ] || { echo "run_bench.sh: no executable $EXE (build first: bash scripts/build.sh)" >&2; exit 2; }
export OMP_WAIT_POLICY=PASSIVE
mkdir -p "$OUT"
RESULTS="$OUT/results.jsonl"
: > "$RESULTS.partial"

# The configurations are queued first and run interleaved (every configuration once, then the
# next round), so that a slow spell of the shared machine falls on all of them alike and the
# ratios between configurations (thread speed-up, transport cost) stay meaningful.
CONFIGS=()
queue() { CONFIGS+=("$*"); }

# The one-thread runs at N = 1e5 with and without transport come one after the other, so that
# the report can set each transport run against the hydrodynamics-only run of the same round on
# the same core, less than a minute apart (the cores' speeds drift from minute to minute).
if [ "$BASELINE" = 1 ]; then
  queue hydro --particles 100000 --steps 30 --threads 1 --transport none
  queue elder --particles 100000 --steps 30 --threads 1 --transport elder
  queue hydro --particles 100000 --steps 30 --threads 2 --transport none
  queue reservoir --scene data_samples/reservoir/scene.toml --steps 200 --threads 1
else
  queue hydro --particles 100000 --steps 30 --threads 1 --transport none
  queue elder --particles 100000 --steps 30 --threads 1 --transport elder
  queue elder_ramp --particles 100000 --steps 30 --threads 1 --transport elder --concentration ramp
  queue isotropic --particles 100000 --steps 30 --threads 1 --transport isotropic --diffusivity 0.1
  queue isotropic_d0 --particles 100000 --steps 30 --threads 1 --transport isotropic --diffusivity 0
  queue hydro --particles 100000 --steps 30 --threads 2 --transport none
  SIZES="10000:200"
  [ "$QUICK" = 1 ] || SIZES="$SIZES 1000000:8"
  for entry in $SIZES; do
    n="${entry%%:*}"; k="${entry##*:}"
    for t in 1 2; do queue hydro --particles "$n" --steps "$k" --threads "$t" --transport none; done
  done
  for t in 1 2; do queue reservoir --scene data_samples/reservoir/scene.toml --steps 200 --threads "$t"; done
  # The real-valley bench scene: the forecast scene at 5.5 m, 8 s with one output time at the
  # end: the solver alone over the run's steps and the whole run (set-up, observers, outputs)
  # side by side.
  VALLEY="--scene data_samples/lefthand_valley/scene.toml --set fluid.spacing_m=5.5 --set run.duration_s=8 --set run.output_every_s=8"
  for t in 1 2; do queue valley $VALLEY --threads "$t" --whole-run; done
fi
# One-thread runs go to both cores at once, one copy pinned to each (taskset): the two cores of
# this shared machine often differ in speed by a quarter or more, and which one is slower
# changes, so an unpinned run lands on either and the spread hides every comparison. Each record
# carries its "cpu"; the report takes the faster core's runs and names the other's.
PAIR=0
if command -v taskset >/dev/null && [ "$(nproc)" -ge 2 ]; then PAIR=1; fi
# A bench record (JSON on stdin) with its label, the round and the core it was pinned to ("-":
# none).
tag() {
  python3 -c 'import json,sys; r=json.loads(sys.stdin.read()); r["label"]=sys.argv[1]; r["round"]=int(sys.argv[2]); r["cpu"]=None if sys.argv[3]=="-" else int(sys.argv[3]); print(json.dumps(r))' "$label" "$rep" "$1"
}
for rep in $(seq 1 "$REPS"); do
  for config in "${CONFIGS[@]}"; do
    set -- $config
    label="$1"; shift
    if [ "$PAIR" = 1 ] && [[ " $* " == *" --threads 1 "* ]]; then
      echo "run_bench: $label (round $rep of $REPS, one copy on each core): sphflood bench $*" >&2
      taskset -c 0 "$EXE" --quiet bench "$@" --json > "$OUT/cpu0.json" & pid0=$!
      taskset -c 1 "$EXE" --quiet bench "$@" --json > "$OUT/cpu1.json" & pid1=$!
      status=0
      wait "$pid0" || status=$?
      wait "$pid1" || status=$?
      [ "$status" = 0 ] || { echo "run_bench: $label failed (exit $status)" >&2; exit 1; }
      for cpu in 0 1; do tag "$cpu" < "$OUT/cpu$cpu.json" >> "$RESULTS.partial"; done
    else
      echo "run_bench: $label (round $rep of $REPS): sphflood bench $*" >&2
      "$EXE" --quiet bench "$@" --json | tag - >> "$RESULTS.partial"
    fi
  done
done
mv "$RESULTS.partial" "$RESULTS"

# The real-valley forecast as a user runs it, one record from its summary.json.
if [ -n "$FORECAST" ]; then
  RUN_DIR="$FORECAST"
  if [ "$FORECAST" = run ]; then
    RUN_DIR="$OUT/valley_forecast"
    echo "run_bench: the real-valley forecast (4000 s; about 3 minutes on 2 cores)" >&2
    "$EXE" --quiet run --scene data_samples/lefthand_valley/scene.toml --out "$RUN_DIR" --overwrite
  fi
  python3 -c 'import json,sys,os
s = json.load(open(os.path.join(sys.argv[1], "summary.json")))
print(json.dumps({"label": "valley_forecast", "particles": s["particles"]["initial"],
                  "threads": s["numerics"]["threads"], "summary": s}))' "$RUN_DIR" >> "$RESULTS"
fi

if [ -n "$PROFILE" ]; then
  perf record -q -o "$OUT/perf.data" -F 999 "$EXE" --quiet bench --particles 100000 --steps 30 --threads 1 >/dev/null 2>&1
  perf report -i "$OUT/perf.data" --no-children --sort symbol --stdio 2>/dev/null |
    grep -v '^#' | grep -v '^$' | sed -n '1,15p' | sed -E 's/ +- +- *$//; s/ +$//' > "$PROFILE"
fi
if [ "$BASELINE" = 1 ]; then
  echo "run_bench: wrote $RESULTS" >&2
  exit 0
fi
python3 scripts/bench_report.py "$RESULTS" docs/performance.md ${COMPARE:+--compare "$COMPARE"} \
  ${PROFILE_BEFORE:+--profile-before "$PROFILE_BEFORE"} ${PROFILE:+--profile-after "$PROFILE"}
echo "run_bench: wrote $RESULTS and docs/performance.md" >&2
