#!/usr/bin/env bash
# Installs missing Debian packages, then configures and builds sphflood (Release) in build/release.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
cmake -S . -B build/release -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build/release -j "$(nproc)"
