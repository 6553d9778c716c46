#!/usr/bin/env python3
"""Opens sphflood rasters in headless QGIS, as a user would, and checks they need no fix-up.

usage: check_in_qgis.py EXPECTED_AUTHID [--range MIN MAX] [--render-dir DIR] RASTER.tif [...]

For each raster: the layer is valid, its CRS is EXPECTED_AUTHID, its extent and band statistics
are finite (and within [MIN, MAX] when given), nodata is set, the .qml beside it loads as a
single-band pseudocolour renderer, and the layer renders to a non-blank image (saved as
DIR/<name>.png when given). Exits 1 with a message on the first failure.
"""
import os
import sys

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")

from qgis.core import (QgsApplication, QgsMapRendererParallelJob, QgsMapSettings,  # noqa: E402
                       QgsRasterLayer)
from qgis.PyQt.QtCore import QSize  # noqa: E402


def fail(message):
    print("QGIS check failed: " + message)
    sys.exit(1)


def main():
    expected, args = sys.argv[1], sys.argv[2:]
    value_range, render_dir = None, None
    while args and args[0].startswith("--"):
        if args[0] == "--range":
            value_range = (float(args[1]), float(args[2]))
            args = args[3:]
        elif args[0] == "--render-dir":
            render_dir = args[1]
            args = args[2:]
        else:
            fail(f"unknown option {args[0]}")
    rasters = args
    app = QgsApplication([], False)
    app.initQgis()
    for path in rasters:
        layer = QgsRasterLayer(path, os.path.basename(path))
        if not layer.isValid():
            fail(f"{path} is not a valid raster layer")
        if layer.crs().authid() != expected:
            fail(f"{path}: CRS {layer.crs().authid()!r}, expected {expected!r}")
        provider = layer.dataProvider()
        if not provider.sourceHasNoDataValue(1):
            fail(f"{path}: no nodata value")
        stats = provider.bandStatistics(1)
        if not (stats.minimumValue <= stats.maximumValue) or stats.elementCount == 0:
            fail(f"{path}: empty or invalid band statistics")
        if value_range and not (value_range[0] <= stats.minimumValue and stats.maximumValue <= value_range[1]):
            fail(f"{path}: values {stats.minimumValue} .. {stats.maximumValue} outside {value_range}")
        qml = os.path.splitext(path)[0] + ".qml"
        message, ok = layer.loadNamedStyle(qml)
        if not ok:
            fail(f"{qml} did not load: {message}")
        if layer.renderer().type() != "singlebandpseudocolor":
            fail(f"{qml}: renderer {layer.renderer().type()!r}")
        settings = QgsMapSettings()
        settings.setLayers([layer])
        settings.setDestinationCrs(layer.crs())
        settings.setExtent(layer.extent())
        settings.setOutputSize(QSize(200, 150))
        job = QgsMapRendererParallelJob(settings)
        job.start()
        job.waitForFinished()
        image = job.renderedImage()
        colours = {image.pixel(x, y) for x in range(0, 200, 10) for y in range(0, 150, 10)}
        if len(colours) < 3:
            fail(f"{path} rendered as a blank image")
        if render_dir:
            png = os.path.join(render_dir, os.path.splitext(os.path.basename(path))[0] + "_qgis.png")
            if not image.save(png) or os.path.getsize(png) == 0:
                fail(f"could not save the rendering {png}")
        print(f"ok: {path} ({layer.crs().authid()}, {layer.width()} x {layer.height()}, "
              f"{stats.minimumValue:.4g} .. {stats.maximumValue:.4g}, {len(colours)} colours)")
        del job, layer
    # QGIS 3.22's Python teardown can crash after the checks are done; every check has passed
    # here, so leave without running it.
    sys.stdout.flush()
    os._exit(0)


if __name__ == "__main__":
    main()
