#!/usr/bin/env bash
# ctest: `sphflood info --out` on the bundled sample, then open every raster in headless QGIS.
set -euo pipefail
exe=$1
source_dir=$2
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
"$exe" --quiet info --scene "$source_dir/data_samples/reservoir/scene.toml" --out "$out" >/dev/null
/usr/bin/python3 "$source_dir/tests/gis/check_in_qgis.py" EPSG:32613 "$out/bed_elevation.tif" "$out/bed_slope.tif"
