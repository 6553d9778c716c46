#!/usr/bin/env bash
# Regenerates data_samples/lefthand_valley/lefthand_valley_dem_20m.tif from the real SRTM GL3
# DEM in ../shared/data_real (needs gdal-bin; made with GDAL 3.6.2). The committed file is what
# the sample uses; this script records how it was made (provenance:
# data_samples/lefthand_valley/PROVENANCE.md).
#
# The eastern 9.1 km of the 90 m UTM source, x 461060 .. 470160, y 4437810 .. 4451310
# (EPSG:32613), resampled bilinearly to 20 m (455 x 675 cells): a grid as fine as the flood
# needs, not new detail. The source's nodata (-9999: its warped top, bottom and west edges) stays
# nodata.
set -euo pipefail
cd "$(dirname "$0")/.."
src=${1:-../shared/data_real/lefthand_creek_co_srtmgl3_utm13n_90m.tif}
dst=data_samples/lefthand_valley/lefthand_valley_dem_20m.tif
gdalwarp -q -overwrite -tr 20 20 -r bilinear -te 461060 4437810 470160 4451310 \
  -co COMPRESS=DEFLATE -co PREDICTOR=3 "$src" "$dst"
rm -f "$dst.aux.xml"
