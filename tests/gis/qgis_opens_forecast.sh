#!/usr/bin/env bash
# ctest (label qgis): a short forecast on the synthetic reservoir, then headless QGIS opens the
# concentration and depth rasters with their styles, reports the DEM's CRS, checks the value
# ranges (0 <= C <= C0 = 1) and renders PNGs.
set -euo pipefail
exe=$1
source_dir=$2
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
"$exe" --quiet run --scene "$source_dir/data_samples/reservoir/scene.toml" --duration 60 --output-every 30 \
  --out "$out/run" >/dev/null
mkdir -p "$out/png"
/usr/bin/python3 "$source_dir/tests/gis/check_in_qgis.py" EPSG:32613 --range 0 1 --render-dir "$out/png" \
  "$out/run/concentration_t000060.tif" "$out/run/max_concentration.tif"
/usr/bin/python3 "$source_dir/tests/gis/check_in_qgis.py" EPSG:32613 --range 0.001 50 --render-dir "$out/png" \
  "$out/run/depth_t000060.tif" "$out/run/max_depth.tif"
test -s "$out/png/concentration_t000060_qgis.png"
