#!/usr/bin/env bash
# The whole test suite: build, then run every ctest test (unit, and later validation) in Release.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
ctest --test-dir build/release --output-on-failure -j "$(nproc)" "$@"
