"""Benchmark: the sketch workflow's editor side, in the real window (prints figures; asserts nothing).

Run::

    .venv/bin/python bench/bench_sketch_editor.py      # starts its own Xvfb if there is no DISPLAY

On a grid network over the Stanford bunny (69k triangles; 7 x 6 patches,
then 20 x 6 for the strip) it reports:

* ``pointer move while drawing``: one move of a sketch stroke, from the Qt
  event to the finished frame (the pick under the pointer, the preview's
  update, the frame), and the same without the frame;
* ``stroke release``: a 100-sample stroke across the grid that closes
  patches, from the release to the model updated and the window redrawn
  (after its preview's plan, as when drawn); ``ours`` is the command's own
  work (the records it takes for undo), the rest the model's
  :meth:`add_stroke` and the redraw;
* ``bend``: a pointer move dragging the middle of a side in the select
  tool (the side re-drawn and both its patches cut, meshed and drawn again,
  live), with and without the frame, and the release (its undo step);
* ``strip step``: ``+`` on a strip of 20 rectangles, the model's
  :meth:`step_strip` alone, and the whole step with its undo records and
  the redraw.
"""

from __future__ import annotations

import os
import statistics
import time
from pathlib import Path

import numpy as np

from bench_app import BUNNY_GRID, MESHES, SIZE, ensure_display  # the same window, mesh and grid

REPEATS = 15


def _fmt(times) -> str:
    return f"{statistics.median(times):.1f} ms (best {min(times):.1f})"


def _window(app, doc):
    from PySide6.QtCore import QSettings

    from app.window import MainWindow

    settings = QSettings(str(Path("/tmp") / "quadfill-bench.ini"), QSettings.IniFormat)
    window = MainWindow(settings=settings, autosave_path="/tmp/quadfill-bench-autosave.json", size=SIZE)
    window.show()
    window.set_document(doc)
    for _ in range(10):
        app.processEvents()
    return window


def _screen(window, point):
    from PySide6.QtCore import QPoint

    disp = window.viewport.world_to_display(np.asarray(point, dtype=float))[0]
    height = window.plotter.renderer.GetSize()[1]
    return QPoint(int(round(disp[0])), int(round(height - 1 - disp[1])))


def _move(window, pos, modifiers=None):
    from PySide6.QtCore import QEvent, QPointF, Qt
    from PySide6.QtGui import QMouseEvent
    from PySide6.QtWidgets import QApplication

    QApplication.sendEvent(window.plotter, QMouseEvent(QEvent.MouseMove, QPointF(pos),
                                                       QPointF(window.plotter.mapToGlobal(pos)), Qt.NoButton,
                                                       Qt.LeftButton, modifiers or Qt.NoModifier))


def _timed_moves(window, framed, unframed) -> tuple[list, list]:
    """Milliseconds of each pointer move (button held) through ``framed`` with the frame drawn, then
    through ``unframed`` with rendering off (our work alone)."""
    total = []
    for pos in framed:
        t0 = time.perf_counter()
        _move(window, pos)
        total.append((time.perf_counter() - t0) * 1000)
    real_render = window.plotter.render
    window.plotter.render = lambda *a, **k: None
    ours = []
    try:
        for pos in unframed:
            t0 = time.perf_counter()
            _move(window, pos)
            ours.append((time.perf_counter() - t0) * 1000)
    finally:
        window.plotter.render = real_render
    return total, ours


def _stroke_points(surface, n=100):
    """A stroke up the middle of the bunny grid's middle column, seen along its view: it crosses
    every row's sides (7) and splits the column's 6 patches in two."""
    center, up = np.array(BUNNY_GRID["center"]), np.array(BUNNY_GRID["up"], dtype=float)
    origins = [center + 0.1 * np.array([0, 0, 1.0]) + (t * 0.07) * up
               for t in np.linspace(-0.5, 0.5, n)]
    hits = surface.ray_pick(np.array(origins), np.tile(BUNNY_GRID["view"], (n, 1)).astype(float))
    return hits.points[hits.hit]


def drawing(app, window) -> None:
    """Pointer moves of a stroke being drawn: pick, preview, frame."""
    from PySide6.QtCore import Qt
    from PySide6.QtTest import QTest

    points = _stroke_points(window.doc.surface)
    window.editor.set_tool("sketch")
    positions = [_screen(window, p) for p in points]
    QTest.mousePress(window.plotter, Qt.LeftButton, Qt.NoModifier, positions[0])
    total, ours = _timed_moves(window, positions[1:60], positions[60:])
    window.editor.cancel()
    QTest.mouseRelease(window.plotter, Qt.LeftButton, Qt.NoModifier, positions[-1])
    net = window.doc.network
    print(f"  pointer move while drawing ({len(net.sides)} sides drawn): {_fmt(total)} to the finished frame, "
          f"{_fmt(ours)} without the frame")


class _Timed:
    """Wraps some methods of an object, adding the time spent in them up."""

    def __init__(self, obj, names):
        self.obj, self.names, self.seconds = obj, names, 0.0

    def __enter__(self):
        for name in self.names:
            real = getattr(self.obj, name)

            def timed(*args, _real=real, **kwargs):
                t0 = time.perf_counter()
                try:
                    return _real(*args, **kwargs)
                finally:
                    self.seconds += time.perf_counter() - t0

            setattr(self.obj, name, timed)
        return self

    def __exit__(self, *exc):
        for name in self.names:
            delattr(self.obj, name)


def release(app, window) -> None:
    """A 100-sample stroke across the grid: the command, the model, the redraw."""
    from app import commands as cmd
    from quadcore.network.strokes import removed_records

    net, doc = window.doc.network, window.doc
    points = _stroke_points(doc.surface)
    whole, records, model = [], [], []
    real_render = window.plotter.render
    for _ in range(REPEATS):
        window.plotter.render = lambda *a, **k: None
        try:
            # As drawn: the release's last pointer move plans the finished stroke for its preview (a pointer
            # move's cost, measured above), and the release makes that plan.
            window.editor.plan_stroke(points)
            with _Timed(net, ["records", "density_record"]) as ours:
                t0 = time.perf_counter()
                window.editor.add_stroke(points)
                whole.append((time.perf_counter() - t0) * 1000)
        finally:
            window.plotter.render = real_render
        records.append(ours.seconds * 1000)
        command = window.stack.command(window.stack.index() - 1)
        window.stack.undo()
        app.processEvents()
        # The model alone, with no window listening and no records.
        window._unsubscribe()
        try:
            t0 = time.perf_counter()
            with net.batch():
                change = net.add_stroke(points)
            net.update()
            model.append((time.perf_counter() - t0) * 1000)
            with net.batch():
                cmd._remove(net, net.records(corners=change.corners_added & set(net.corners),
                                             sides=change.sides_added & set(net.sides),
                                             patches=change.patches_added & set(net.patches)))
                net.restore(removed_records(command.strokes[0]._before, change))
        finally:
            window._unsubscribe = net.subscribe(window._on_change)
    window.set_document(doc)  # the model alone left the view out of step
    app.processEvents()
    print(f"  stroke release ({len(points)} samples, {len(command.change.sides_removed)} sides crossed, "
          f"{len(command.change.patches_added)} patches made again): release to model updated and redrawn "
          f"(no frame) {_fmt(whole)}; of it the undo records {_fmt(records)}; the model's plan, add_stroke "
          f"and meshing alone {_fmt(model)}")


def bend(app, window, label: str) -> None:
    """Pointer moves dragging the middle of a side (select tool): live, its patches following."""
    from PySide6.QtCore import Qt
    from PySide6.QtTest import QTest

    from app import scene

    net = window.doc.network
    window.editor.set_tool("select")
    # An inner side (two patches on it), near the middle of the network.
    centre = np.mean([c.position for c in net.corners.values()], axis=0)
    side = min((s for s in net.sides if len(net.side_patches(s)) == 2),
               key=lambda s: np.linalg.norm(scene.side_midpoint(net.side(s).curve) - centre))
    curve = net.side(side).curve
    middle = scene.side_midpoint(curve)
    start = _screen(window, middle)
    tangent = np.subtract(*(_screen(window, curve[k]).toTuple() for k in (-1, 0)))
    across = np.array([-tangent[1], tangent[0]], dtype=float) / max(np.hypot(*tangent), 1.0)
    path = [start + type(start)(*np.round(across * 14 * np.sin(t)).astype(int)) for t in np.linspace(0, 6, 61)]
    QTest.mousePress(window.plotter, Qt.LeftButton, Qt.NoModifier, start)
    total, ours = _timed_moves(window, path[1:31], path[31:])
    t0 = time.perf_counter()
    QTest.mouseRelease(window.plotter, Qt.LeftButton, Qt.NoModifier, path[-1])
    released = (time.perf_counter() - t0) * 1000
    assert window.stack.undoText() == f"Bend side {side}", window.stack.undoText()
    window.stack.undo()
    app.processEvents()
    quads = sum(net.patch_mesh(p).n_faces for p in net.side_patches(side))
    print(f"  bend ({label}: side {side}, its 2 patches {quads} quads): pointer move {_fmt(total)} to the "
          f"finished frame, {_fmt(ours)} without the frame; release (the undo step) {released:.1f} ms")


def strip_step(app, window) -> None:
    """+ on a strip of 20 rectangles."""
    net, doc = window.doc.network, window.doc
    side = next(s for s in sorted(net.sides) if len(net.strip(s)) == 21)
    window.editor.select(("strip", side))
    model, whole, ours = [], [], []
    for i in range(REPEATS):
        t0 = time.perf_counter()
        window.editor.step_selected_count(1 if i % 2 == 0 else -1)
        whole.append((time.perf_counter() - t0) * 1000)
        app.processEvents()
    real_render = window.plotter.render
    window.plotter.render = lambda *a, **k: None
    try:
        for i in range(REPEATS):
            t0 = time.perf_counter()
            window.editor.step_selected_count(1 if i % 2 == 0 else -1)
            ours.append((time.perf_counter() - t0) * 1000)
    finally:
        window.plotter.render = real_render
    window._unsubscribe()
    try:
        for i in range(REPEATS):
            t0 = time.perf_counter()
            net.step_strip(side, 1 if i % 2 == 0 else -1)
            net.update()
            model.append((time.perf_counter() - t0) * 1000)
    finally:
        window._unsubscribe = net.subscribe(window._on_change)
    print(f"  strip step (21 sides, 20 rectangles, {sum(net.patch_mesh(p).n_faces for p in net.patches)} quads): "
          f"the model's step_strip and meshing {_fmt(model)}; the whole step with its undo records and redraw "
          f"{_fmt(whole)} to the finished frame, {_fmt(ours)} without the frame")


def main() -> int:
    ensure_display()
    from PySide6.QtWidgets import QApplication

    from app.document import Document
    from quadcore.builders import grid_network
    from quadcore.surface import Surface

    app = QApplication.instance() or QApplication([])
    bunny = Surface.load(MESHES / "stanford-bunny.obj")
    print(f"bunny: {bunny.n_triangles} triangles; load {os.getloadavg()[0]:.1f}")
    net = grid_network(bunny, columns=7, rows=6, **BUNNY_GRID)
    net.update()
    window = _window(app, Document(bunny, net))
    print(f"grid 7 x 6 ({len(net.patches)} patches, {len(net.sides)} sides):")
    window.viewport.look_at_points([c.position for c in net.corners.values()])
    drawing(app, window)
    release(app, window)
    bend(app, window, "bunny grid")
    strip = grid_network(bunny, columns=20, rows=6, **BUNNY_GRID)
    strip.update()
    window.stack.clear()
    window.set_document(Document(bunny, strip))
    app.processEvents()
    print(f"grid 20 x 6 ({len(strip.patches)} patches):")
    strip_step(app, window)
    from quadcore.session import load_session

    demo = load_session(Path(__file__).resolve().parent.parent / "assets" / "demo_session.json")
    demo.update()
    window.stack.clear()
    window.set_document(Document(demo.surface, demo))
    window.viewport.look_at_points([c.position for c in demo.corners.values()])
    app.processEvents()
    print(f"demo ({demo.surface.n_triangles} triangles, {len(demo.patches)} patches):")
    bend(app, window, "demo")
    window.stack.setClean()
    window.close()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
