#!/usr/bin/env bash
# The main job on the bundled sample: build, then describe the reservoir DEM and write its bed rasters.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
out=${1:-sphflood_out/reservoir}
build/release/sphflood info --scene data_samples/reservoir/scene.toml --out "$out"
echo "outputs in $out: open bed_elevation.tif and bed_slope.tif in QGIS (styles load with them)"
