"""Benchmark: from a spinbox step to the updated frame, in the real editor window.

Prints figures; asserts nothing. Run::

    .venv/bin/python bench/bench_app.py            # starts its own Xvfb if there is no DISPLAY

For the demo session and for a bunny network of about 20k quads it reports,
per spinbox step (a side's count +2 / -2, so patches stay fillable):

* ``total``: the step as the user sees it, spinbox signal to finished frame
  (the window renders synchronously in the change listener);
* ``render``: one frame of the same scene with nothing changed;
* ``ours``: total minus render: the model's regeneration of the touched
  patches plus the viewport's update (the issue's goal: within 16 ms);

the CPU the editor uses when idle (a shown window with a selection, nobody
touching it: it should render nothing), and the cost of a frame with 4x
multisampling, the setting the editor turns off on software OpenGL.
"""

from __future__ import annotations

import os
import statistics
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
MESHES = REPO / "tests" / "data"
BUNNY_GRID = dict(center=[-0.015, 0.08, 0.0], view=[0, 0, -1], up=[0, 1, 0], width=0.08, height=0.06)
SIZE = (1280, 800)
STEPS = 20


def _timed(fn, repeats):
    out = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        out.append((time.perf_counter() - start) * 1000.0)
    return out


def _steps(box, start_value, fn=None):
    """Time STEPS spinbox steps alternating +2 / back."""
    from PySide6.QtWidgets import QApplication

    times = []
    for i in range(STEPS):
        value = start_value + (2 if i % 2 == 0 else 0)
        t0 = time.perf_counter()
        (fn or box.setValue)(value)  # a spinbox arrow: valueChanged -> command -> redraw -> frame
        times.append((time.perf_counter() - t0) * 1000.0)
        QApplication.processEvents()
    return times


def _fmt(times) -> str:
    return f"{statistics.median(times):.1f} ms (min {min(times):.1f})"


def measure(window, label: str) -> None:
    """Step the most shared side of the network up and down, timing each step."""
    from PySide6.QtWidgets import QApplication

    net = window.doc.network
    side = max(net.sides, key=lambda s: (len(net.side_patches(s)), -s))
    window.editor.select(("patch", net.side_patches(side)[0]))
    box = window.inspector.count_boxes[side]
    QApplication.processEvents()
    touched = sum(net.patch_mesh(p).n_faces for p in net.side_patches(side))
    start = box.value()
    total = _steps(box, start)
    # Our own work: the same steps with the frame itself stubbed out.
    real_render = window.plotter.render
    window.plotter.render = lambda *args, **kwargs: None
    try:
        ours = _steps(box, start)
    finally:
        window.plotter.render = real_render
    # The model alone, with no window listening.
    window._unsubscribe()
    try:
        model = _steps(box, start, lambda v: (net.set_count(side, v), net.update()))
    finally:
        window._unsubscribe = net.subscribe(window._on_change)
    render = _timed(window.plotter.render, STEPS)
    print(f"{label}: {net.predicted_face_count()} quads, {len(net.patches)} patches; a step touches "
          f"{len(net.side_patches(side))} patches / {touched} quads")
    print(f"  spinbox step to finished frame: {_fmt(total)}; one frame alone: {_fmt(render)}")
    print(f"  our work per step: {_fmt(ours)}, of which the model's regeneration {_fmt(model)}")


def idle_cpu(app, window, seconds: float = 10.0, focus_count: bool = False) -> float:
    """Fraction of one core the editor's process uses while nobody touches it.

    The window is shown with a document and a selection, the event loop runs
    untouched for ``seconds``; CPU time is the process's (all threads:
    llvmpipe renders in this process), over wall time. ``focus_count``: with
    the keyboard focus left in a count field (its text cursor blinks).
    """
    import resource

    from PySide6.QtCore import QEventLoop, QTimer

    window.editor.select(("patch", min(window.doc.network.patches)))
    for _ in range(20):
        app.processEvents()
    if focus_count:
        from app.blink import BLINK_TIMEOUT_MS

        window.activateWindow()
        next(iter(window.inspector.count_boxes.values())).setFocus()
        # Measured once the cursor has stopped blinking (it blinks for this long after the last key).
        settle = QEventLoop()
        QTimer.singleShot(BLINK_TIMEOUT_MS + 500, settle.quit)
        settle.exec()
    time.sleep(0.5)

    def cpu() -> float:
        usage = resource.getrusage(resource.RUSAGE_SELF)
        return usage.ru_utime + usage.ru_stime

    frames = []
    renderer = window.plotter.renderer
    tag = renderer.AddObserver("EndEvent", lambda *_: frames.append(1))
    c0, t0 = cpu(), time.perf_counter()
    loop = QEventLoop()  # not app.exec(): app.quit() would close the window
    QTimer.singleShot(int(seconds * 1000), loop.quit)
    loop.exec()
    used, wall = cpu() - c0, time.perf_counter() - t0
    renderer.RemoveObserver(tag)
    where = ", a count field focused, its cursor at rest" if focus_count else ""
    print(f"idle for {wall:.1f} s{where}: {100.0 * used / wall:.1f}% of a core, {len(frames)} frames rendered")
    return used / wall


def load_stall(window, triangles_nsub: int = 8) -> None:
    """Open a ~1.3M-triangle surface and report the longest pause of the GUI thread."""
    import tempfile

    import numpy as np
    import pyvista as pv
    from PySide6.QtCore import QTimer

    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "big.ply"
        pv.Icosphere(nsub=triangles_nsub).save(path)
        ticks = []
        timer = QTimer()
        timer.timeout.connect(lambda: ticks.append(time.perf_counter()))
        timer.start(10)
        t0 = time.perf_counter()
        window.files.open_surface(path)
        total = time.perf_counter() - t0
        timer.stop()
    gaps = np.diff([t0] + ticks) if ticks else np.array([total])
    print(f"open a {window.doc.surface.n_triangles}-triangle surface: {total:.2f} s, "
          f"longest GUI-thread pause {gaps.max() * 1000:.0f} ms (10 ms timer)")


def msaa_cost(session) -> None:
    """One frame of the demo scene off screen, without and with 4x multisampling."""
    import pyvista as pv

    from app import scene
    from app.viewport import Viewport
    from quadcore.session import load_session

    net = load_session(session)
    frames = {}
    for samples in (0, 4):
        pv.global_theme.multi_samples = samples
        plotter = pv.Plotter(off_screen=True, window_size=list(SIZE))
        viewport = Viewport(plotter)  # switches anti-aliasing off ...
        plotter.ren_win.SetMultiSamples(samples)  # ... so set it again before the first frame
        viewport.set_surface(net.surface)
        scene.show_network(viewport, net)
        scene.home_view(viewport, net)
        plotter.render()
        frames[samples] = statistics.median(_timed(plotter.ren_win.Render, 10))
        plotter.close()
    print(f"off-screen frame of the demo at {SIZE[0]}x{SIZE[1]}: {frames[0]:.1f} ms without multisampling, "
          f"{frames[4]:.1f} ms with 4x ({frames[4] / frames[0]:.1f}x); the editor renders without")


def ensure_display() -> None:
    """Run this script again under a virtual X server if there is no display: QtInteractor needs a
    real one (Qt's offscreen platform renders it blank)."""
    if not os.environ.get("DISPLAY"):
        os.execvp("xvfb-run", ["xvfb-run", "-a", "-s", "-screen 0 1920x1200x24", sys.executable, *sys.argv])
    os.environ.pop("QT_QPA_PLATFORM", None)


def main() -> int:
    ensure_display()
    from PySide6.QtCore import QSettings
    from PySide6.QtWidgets import QApplication

    from app.document import Document
    from app.window import DEMO_SESSION, MainWindow
    from quadcore.builders import grid_network
    from quadcore.surface import Surface

    app = QApplication.instance() or QApplication([])
    settings = QSettings(str(Path("/tmp") / "quadfill-bench.ini"), QSettings.IniFormat)
    window = MainWindow(session=DEMO_SESSION, settings=settings,
                        autosave_path="/tmp/quadfill-bench-autosave.json", size=SIZE)
    window.show()
    for _ in range(10):
        app.processEvents()
    print(f"window {SIZE[0]}x{SIZE[1]}, viewport {window.plotter.width()}x{window.plotter.height()}, "
          f"{window.plotter.ren_win.ReportCapabilities().splitlines()[1].strip()}")
    idle_cpu(app, window)
    idle_cpu(app, window, focus_count=True)
    measure(window, "demo session")

    bunny_path = MESHES / "stanford-bunny.obj"
    if bunny_path.is_file():
        t0 = time.perf_counter()
        bunny = Surface.load(bunny_path)
        net = grid_network(bunny, columns=7, rows=6, count=22, **BUNNY_GRID)
        net.update()
        print(f"bunny network built in {time.perf_counter() - t0:.2f} s")
        window.set_document(Document(bunny, net))
        for _ in range(10):
            app.processEvents()
        measure(window, "bunny network")
    else:
        print(f"(no bunny at {bunny_path}: skipped)")

    window.stack.setClean()
    load_stall(window)
    window.stack.setClean()
    window.close()
    msaa_cost(DEMO_SESSION)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
