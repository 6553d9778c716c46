#!/usr/bin/env bash
# Regenerates data_samples/reservoir/*.tif from scripts/make_sample_reservoir.py (needs gdal-bin).
set -euo pipefail
cd "$(dirname "$0")/.."
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
python3 scripts/make_sample_reservoir.py "$tmp"
for name in reservoir_dem roughness; do
  gdal_translate -q -a_srs EPSG:32613 -ot Float32 -co COMPRESS=DEFLATE -co PREDICTOR=3 \
    -mo "SOURCE=synthetic, scripts/make_sample_reservoir.py" \
    "$tmp/$name.asc" "data_samples/reservoir/$name.tif"
done
rm -f data_samples/reservoir/*.aux.xml
