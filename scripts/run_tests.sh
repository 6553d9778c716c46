#!/usr/bin/env bash
# The whole test suite: build, then run every ctest test (unit, and later validation) in Release.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-PASSIVE}  # ctest runs tests side by side: do not spin
ctest --test-dir build/release --output-on-failure -j "$(nproc)" "$@"
