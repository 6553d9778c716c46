#!/usr/bin/env bash
# Installs the Debian 12 packages sphflood needs; idempotent, and a no-op when all are present.
set -euo pipefail

PACKAGES=(
  build-essential cmake pkg-config
  libgdal-dev gdal-bin
  libeigen3-dev
  libhdf5-dev
  libnetcdf-dev                 # forecast.nc: netCDF-C appends a record at every output time
  libzip-dev                    # forecast.qgz: the run's QGIS project is a zip
  libgtest-dev libgmock-dev libbenchmark-dev
  libcli11-dev libtomlplusplus-dev nlohmann-json3-dev
  python3-qgis qgis-providers   # headless QGIS: the test that outputs open in QGIS as they are
  python3-matplotlib            # the work-precision plot of `sphflood verify`
  python3-gdal python3-numpy    # scripts/make_lab_isolated_obstacle.py (the laboratory flume's rasters)
  libopenmpi-dev openmpi-bin    # `mpirun sphflood ensemble`: members farmed out over MPI ranks
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

echo "sphflood: installing missing Debian packages: ${missing[*]}" >&2
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then
    SUDO="sudo"
  else
    echo "sphflood: need root or sudo to install: ${missing[*]}" >&2
    exit 1
  fi
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
