#!/usr/bin/env bash
# The main job on the bundled sample: build, then forecast a dam break and pollutant spill in
# the Left Hand Creek canyon (real SRTM terrain, data_samples/lefthand_canyon).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
out=${1:-sphflood_out/lefthand_canyon}
build/release/sphflood run --scene data_samples/lefthand_canyon/scene.toml --out "$out" --overwrite
echo "outputs in $out: drag max_concentration.tif, arrival_time.tif or concentration_t*.tif into QGIS"
echo "(styles load with them); quick looks: $out/*.png; run record: $out/summary.json"
