#!/usr/bin/env python3
"""Opens a run's forecast.qgz in headless QGIS, as a user double-clicking it would, and checks it.

usage: check_qgis_project.py RUN_DIR INPUT_DEM [--screenshot PNG]

RUN_DIR holds a completed run (summary.json, forecast.qgz); INPUT_DEM is the DEM the scene read.
Checks, exiting 1 with a message on the first failure:
  - the project reads, every layer is valid and its file lies in RUN_DIR (relative paths);
  - the project CRS is the input DEM's, and a map canvas (QGIS's main window) opens in it,
    showing the project's default view;
  - the layers: the DEM hillshade, the eight envelopes (hazard included), a depth, speed and concentration layer per
    output time (summary.json outputs_s) and the gauges and receptors when the run had any;
  - every raster is drawn as the .qml beside its file says (renderer type, classification
    range and colour stops);
  - the temporal controller's range starts at run.start_time and ends one output interval past
    the last output, its step is the output interval, each snapshot's fixed range runs from
    1 ms after its output time to 1 ms before the next, and each frame of the controller shows
    exactly one snapshot of each series, the one of its output time;
  - a frame rendered at the middle output time differs from the first frame.
The middle frame is saved as PNG when --screenshot is given.
"""
import json
import os
import sys

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")

from qgis.core import (QgsApplication, QgsInterval, QgsMapRendererParallelJob, QgsMapSettings,  # noqa: E402
                       QgsProject, QgsRasterLayer, QgsTemporalNavigationObject)
from qgis.gui import QgsMapCanvas  # noqa: E402
from qgis.PyQt.QtCore import QDateTime, QSize, Qt  # noqa: E402

ENVELOPES = ["max_depth", "max_level", "flood_arrival_time", "max_concentration", "arrival_time",
             "time_of_max_concentration", "max_depth_velocity", "hazard_class"]
SERIES = ["concentration", "depth", "speed"]


def fail(message):
    print("QGIS project check failed: " + message)
    sys.stdout.flush()
    os._exit(1)


def style_signature(layer):
    """What a raster renderer draws: its type, for a pseudocolour ramp its range and stops, for a palette its classes."""
    renderer = layer.renderer()
    if renderer.type() == "paletted":
        return (renderer.type(), tuple((c.value, c.color.name(), c.label) for c in renderer.classes()))
    if renderer.type() != "singlebandpseudocolor":
        return (renderer.type(),)
    shader = renderer.shader().rasterShaderFunction()
    stops = tuple((round(i.value, 9), i.color.name()) for i in shader.colorRampItemList())
    transparency = renderer.rasterTransparency()
    hidden = tuple((round(p.min, 12), round(p.max, 12), p.percentTransparent)
                   for p in (transparency.transparentSingleValuePixelList() if transparency else []))
    return (renderer.type(), round(renderer.classificationMin(), 9), round(renderer.classificationMax(), 9), stops,
            hidden)


def render(project, layers, frame_range, size):
    settings = QgsMapSettings()
    settings.setLayers(layers)
    settings.setDestinationCrs(project.crs())
    settings.setExtent(project.viewSettings().defaultViewExtent())
    settings.setOutputSize(size)
    settings.setIsTemporal(True)
    settings.setTemporalRange(frame_range)
    job = QgsMapRendererParallelJob(settings)
    job.start()
    job.waitForFinished()
    if job.errors():
        fail(f"rendering errors: {[e.message for e in job.errors()]}")
    return job.renderedImage()


def main():
    run_dir, input_dem, args = sys.argv[1], sys.argv[2], sys.argv[3:]
    screenshot = args[1] if len(args) == 2 and args[0] == "--screenshot" else None
    with open(os.path.join(run_dir, "summary.json")) as f:
        summary = json.load(f)
    times = summary["outputs_s"]
    start_text = summary["scene"]["run.start_time"]["value"]
    every = summary["output_every_s"]
    if len(times) < 3:
        fail(f"the run has {len(times)} output times; the check needs 3 or more")

    app = QgsApplication([], True)
    app.initQgis()
    canvas = QgsMapCanvas()  # reads its extent and CRS from the project, as the main window's does
    canvas.resize(600, 400)
    project = QgsProject.instance()
    if not project.read(os.path.join(run_dir, "forecast.qgz")):
        fail(f"forecast.qgz does not read: {project.error()}")

    # Layers: valid, inside the run folder, the expected set.
    layers = {}
    for layer in project.mapLayers().values():
        if not layer.isValid():
            fail(f"layer {layer.name()!r} ({layer.source()}) is not valid")
        path = layer.source().split("|")[0]
        if os.path.dirname(os.path.realpath(path)) != os.path.realpath(run_dir):
            fail(f"layer {layer.name()!r} reads {path}, outside the run folder")
        layers[os.path.basename(path)] = layer
    expected = {"dem.tif"} | {e + ".tif" for e in ENVELOPES}
    snapshots = {s: [] for s in SERIES}
    for name in layers:
        for s in SERIES:
            if name.startswith(s + "_t") and name.endswith(".tif"):
                snapshots[s].append(name)
    for s in SERIES:
        snapshots[s].sort()  # the time tags sort in time order
        if len(snapshots[s]) != len(times):
            fail(f"{len(snapshots[s])} {s} layers for {len(times)} output times")
        expected |= set(snapshots[s])
    for points in ("gauges.gpkg", "receptors.gpkg"):
        if os.path.exists(os.path.join(run_dir, points)):
            expected.add(points)
    if set(layers) != expected:
        fail(f"layers {sorted(set(layers) ^ expected)} missing or unexpected")

    # CRS: the input DEM's.
    dem = QgsRasterLayer(input_dem, "input dem")
    if not dem.isValid() or project.crs() != dem.crs():
        fail(f"project CRS {project.crs().authid()!r}, input DEM {dem.crs().authid()!r}")
    view = project.viewSettings().defaultViewExtent()
    if canvas.mapSettings().destinationCrs() != dem.crs() or not canvas.extent().contains(view) or \
            not dem.extent().intersects(view):
        fail(f"the canvas opens at {canvas.extent().toString()} in {canvas.mapSettings().destinationCrs().authid()}, "
             f"the project's view is {view.toString()}")

    # Styles: as the .qml beside each raster says.
    for name, layer in layers.items():
        if not name.endswith(".tif"):
            continue
        styled = QgsRasterLayer(layer.source(), name)
        message, ok = styled.loadNamedStyle(os.path.splitext(layer.source())[0] + ".qml")
        if not ok:
            fail(f"{name}: its .qml does not load: {message}")
        if style_signature(layer) != style_signature(styled):
            fail(f"{name}: drawn as {style_signature(layer)}, its .qml says {style_signature(styled)}")
    if layers["dem.tif"].renderer().type() != "hillshade":
        fail(f"dem.tif drawn by {layers['dem.tif'].renderer().type()!r}, not as a hillshade")

    # Time: the controller's range and step, the snapshots' windows, one snapshot per frame.
    start = QDateTime.fromString(start_text, Qt.ISODate)
    ms = [round(t * 1000) for t in times]
    settings = project.timeSettings()
    want_range = (start, start.addMSecs(ms[-1] + (ms[-1] - ms[-2])))
    got_range = (settings.temporalRange().begin(), settings.temporalRange().end())
    if got_range != want_range:
        fail(f"project temporal range {[t.toString(Qt.ISODateWithMs) for t in got_range]}, expected "
             f"{[t.toString(Qt.ISODateWithMs) for t in want_range]}")
    if abs(QgsInterval(settings.timeStep(), settings.timeStepUnit()).seconds() - every) > 1e-9:
        fail(f"time step {settings.timeStep()} {settings.timeStepUnit()}, output interval {every} s")
    for s in SERIES:
        for k, name in enumerate(snapshots[s]):
            window = layers[name].temporalProperties().fixedTemporalRange()
            end = ms[k + 1] - 1 if k + 1 < len(ms) else ms[k] + ms[k] - ms[k - 1] - 1
            if not layers[name].temporalProperties().isActive() or \
                    (window.begin(), window.end()) != (start.addMSecs(ms[k] + 1), start.addMSecs(end)):
                fail(f"{name}: temporal range {window}, expected {ms[k] + 1} .. {end} ms after {start_text}")
    navigation = QgsTemporalNavigationObject()
    navigation.setTemporalExtents(settings.temporalRange())
    navigation.setFrameDuration(QgsInterval(settings.timeStep(), settings.timeStepUnit()))
    if navigation.totalFrameCount() != len(times):
        fail(f"the temporal controller has {navigation.totalFrameCount()} frames for {len(times)} output times")
    frames = [navigation.dateTimeRangeForFrameNumber(k) for k in range(len(times))]
    for k, frame in enumerate(frames):
        for s in SERIES:
            shown = [n for n in snapshots[s] if layers[n].temporalProperties().isVisibleInTemporalRange(frame)]
            if shown != [snapshots[s][k]]:
                fail(f"frame {k} ({frame}) shows {shown}, expected {snapshots[s][k]}")

    # Rendering: the layers the layer tree shows, top first; the middle frame against the first.
    visible = [n.layer() for n in project.layerTreeRoot().findLayers() if n.isVisible()]
    size = QSize(480, 360)
    first = render(project, visible, frames[0], size)
    middle = render(project, visible, frames[len(frames) // 2], size)
    changed = sum(first.pixel(x, y) != middle.pixel(x, y) for x in range(size.width()) for y in range(size.height()))
    if changed < 100:
        fail(f"the middle frame differs from the first in {changed} pixels only")
    if screenshot and not middle.save(screenshot):
        fail(f"could not save {screenshot}")
    print(f"ok: forecast.qgz: {len(layers)} valid layers in {project.crs().authid()}, {len(frames)} frames "
          f"from {start_text} in {every:g} s steps; the middle frame differs from the first in {changed} of "
          f"{size.width() * size.height()} pixels")
    # QGIS 3.22's Python teardown can crash after the checks are done; leave without it.
    sys.stdout.flush()
    os._exit(0)


if __name__ == "__main__":
    main()
