#!/usr/bin/env bash
# ctest (label gis): a short forecast with a gauge and outputs 2.5 s apart on the sample
# reservoir, then GDAL's Python bindings check its COGs, forecast.nc and gauges.gpkg.
set -euo pipefail
exe=$1
source_dir=$2
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
dem="$source_dir/data_samples/reservoir/reservoir_dem.tif"
"$exe" --quiet run --scene "$source_dir/data_samples/reservoir/scene.toml" --duration 10 --output-every 2.5 \
  --gauge village,461450,4440750 --gauge dam,460800,4440750 --out "$out/run" >/dev/null
test -f "$out/run/depth_t000002.500.tif"
/usr/bin/python3 "$source_dir/tests/gis/check_forecast_files.py" "$out/run" "$dem"
