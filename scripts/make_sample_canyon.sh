#!/usr/bin/env bash
# Regenerates data_samples/lefthand_canyon/lefthand_canyon_dem.tif, a crop of the real SRTM GL3
# DEM in ../shared/data_real (needs gdal-bin; made with GDAL 3.6.2). The committed file is what
# the sample uses; this script records how it was made (provenance:
# data_samples/lefthand_canyon/PROVENANCE.md).
#
# Crop: 70 x 70 cells of 90 m starting at column 120, row 20 of the 190 x 150 source, i.e. the
# eastern, lower part of Left Hand Creek canyon: x 463860 .. 470160, y 4443210 .. 4449510
# (EPSG:32613). The values are copied unchanged (Float32, nodata -9999; none in the window).
set -euo pipefail
cd "$(dirname "$0")/.."
src=${1:-../shared/data_real/lefthand_creek_co_srtmgl3_utm13n_90m.tif}
dst=data_samples/lefthand_canyon/lefthand_canyon_dem.tif
gdal_translate -q -srcwin 120 20 70 70 -co COMPRESS=DEFLATE -co PREDICTOR=3 "$src" "$dst"
rm -f "$dst.aux.xml"
