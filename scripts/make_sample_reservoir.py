#!/usr/bin/env python3
"""Writes the synthetic reservoir sample (data_samples/reservoir) as ESRI ASCII grids.

A 2 km x 1.5 km valley at 10 m cells, falling 0.5 % to the east, with a reservoir basin in the
upper half, a village of building blocks (nodata) on the floodplain, and a Manning roughness grid
at 20 m cells (a coarser grid on purpose: sphflood resamples it onto the DEM with GDAL).
Pure Python, no third-party modules; scripts/make_sample_reservoir.sh turns the grids into
GeoTIFFs with gdal_translate.
"""
import math
import sys

X0, Y0 = 460000.0, 4440000.0   # lower-left corner, WGS 84 / UTM 13N (synthetic terrain)
DX, NX, NY = 10.0, 200, 150


def bed(x, y):
    yc = 750.0 + 60.0 * math.sin(2 * math.pi * x / 1600.0)   # meandering valley axis
    floor = 110.0 - 0.005 * x
    d = abs(y - yc)
    z = floor + 35.0 * (1.0 - math.exp(-(d / 260.0) ** 2)) + 0.002 * d  # valley sides
    r = math.hypot(x - 450.0, y - 750.0)
    if r < 320.0:                                              # reservoir basin, 6 m deep
        z -= 6.0 * (0.5 + 0.5 * math.cos(math.pi * r / 320.0))
    z += 0.3 * math.sin(x / 37.0) * math.cos(y / 53.0)         # small-scale roughness
    return z


def in_building(x, y):
    for bx, by in ((1450.0, 700.0), (1520.0, 820.0), (1600.0, 690.0)):
        if abs(x - bx) <= 15.0 and abs(y - by) <= 10.0:
            return True
    return False


def manning(x, y):
    yc = 750.0 + 60.0 * math.sin(2 * math.pi * x / 1600.0)
    if 1400.0 <= x <= 1650.0 and 640.0 <= y <= 860.0:
        return 0.08            # village
    return 0.03 if abs(y - yc) < 120.0 else 0.05


def write_asc(path, nx, ny, dx, value, nodata=None):
    with open(path, "w") as f:
        f.write(f"ncols {nx}\nnrows {ny}\nxllcorner {X0}\nyllcorner {Y0}\ncellsize {dx}\n")
        if nodata is not None:
            f.write(f"NODATA_value {nodata}\n")
        for row in range(ny):
            y = (ny - row - 0.5) * dx
            vals = []
            for col in range(nx):
                x = (col + 0.5) * dx
                v = value(x, y)
                vals.append(str(nodata) if v is None else f"{v:.3f}")
            f.write(" ".join(vals) + "\n")


def main(out_dir):
    write_asc(f"{out_dir}/reservoir_dem.asc", NX, NY, DX,
              lambda x, y: None if in_building(x, y) else bed(x, y), nodata=-9999)
    write_asc(f"{out_dir}/roughness.asc", NX // 2, NY // 2, 2 * DX, manning)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else ".")
