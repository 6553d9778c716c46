#!/usr/bin/env bash
# ctest (label qgis): a short forecast on the sample reservoir (terrain on a UTM grid with a dam
# break, a spill, a gauge and a receptor; outputs 30 s apart) with a start time, its folder moved elsewhere,
# then headless QGIS opens its forecast.qgz and checks layers, styles, CRS, times and two
# rendered frames (check_qgis_project.py); forecast.nc's time is counted from the same start.
# usage: qgis_opens_project.sh SPHFLOOD SOURCE_DIR [SCREENSHOT.png]
# With SCREENSHOT the middle frame is saved there.
set -euo pipefail
exe=$1
source_dir=$2
screenshot=${3:-}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
scene="$source_dir/data_samples/reservoir"
"$exe" --quiet run --scene "$scene/scene.toml" --duration 120 --output-every 30 --gauge village,461450,4440750 \
  --receptor intake,461450,4440750 \
  --set run.start_time=2026-12-25T15:30:00+01:00 --set output.quicklooks=false --set output.particles=false \
  --out "$out/run" >/dev/null
# Relative paths: the project opens wherever the folder goes.
mv "$out/run" "$out/moved"
if ls -A "$out/moved" | grep -q '\.partial$'; then
  echo "a temporary .partial file was left in the run folder" >&2
  exit 1
fi
/usr/bin/python3 "$source_dir/tests/gis/check_qgis_project.py" "$out/moved" "$scene/reservoir_dem.tif" \
  --screenshot "$out/middle_frame.png"
/usr/bin/python3 - "$out/moved/forecast.nc" <<'PY'
import sys
from osgeo import gdal
time = gdal.OpenEx(sys.argv[1], gdal.OF_MULTIDIM_RASTER).GetRootGroup().OpenMDArray("time")
units, calendar = time.GetUnit(), time.GetAttribute("calendar").Read()
if units != "seconds since 2026-12-25 14:30:00" or calendar != "standard":
    sys.exit(f"forecast.nc time: units {units!r}, calendar {calendar!r}; expected seconds since the start, 14:30 UTC")
print(f"ok: forecast.nc time in {units} ({calendar})")
PY
if [ -n "$screenshot" ]; then
  cp "$out/middle_frame.png" "$screenshot"
fi
