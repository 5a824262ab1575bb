"""The editor's main window: viewport, tools, inspector, files.

The window is a view plus a set of commands over the model: it turns mouse
clicks into undoable commands (:mod:`app.commands`) and model change events
into viewport updates of exactly the corners, sides and patches that
changed. Nothing the user does may kill it: every model error is caught and
shown in the status bar, every file error in a dialog.
"""

from __future__ import annotations

import logging
import time
from pathlib import Path

import numpy as np
import shiboken6
from PySide6.QtCore import QEventLoop, QSettings, Qt, QTimer
from PySide6.QtGui import QAction, QActionGroup, QKeySequence, QPainter, QUndoStack
from PySide6.QtWidgets import (
    QApplication,
    QDockWidget,
    QFileDialog,
    QLabel,
    QMainWindow,
    QMessageBox,
    QProgressDialog,
    QScrollArea,
)
from pyvistaqt import QtInteractor

from quadcore.network import NetworkChange, NetworkError
from quadcore.session import SessionError, load_session, save_session
from quadcore.surface import Surface, SurfaceError, file_sha256

from . import camera
from . import commands as cmd
from . import scene
from .autosave import Autosave, default_autosave_path
from .document import Document, plural, problem_lines
from .fields import REDO_KEYS, UNDO_KEYS
from .inspector import Inspector
from .logs import LOGGER_NAME
from .navigation import Navigation
from .viewport_input import ViewportInput
from .viewport import Viewport

__all__ = ["MainWindow", "TOOLS", "DEMO_SESSION", "DEMO_SURFACE"]

ASSETS = Path(__file__).resolve().parent.parent / "assets"
DEMO_SESSION = ASSETS / "demo_session.json"
DEMO_SURFACE = ASSETS / "demo_surface.ply"

#: Tool name -> (label, shortcut, status-bar hint).
TOOLS = {
    "select": ("Select", "S", "Click a corner, side or patch to select it; drag a corner to move it "
                              "(left-drag elsewhere orbits, middle pans, wheel zooms, F frames all)."),
    "corner": ("Corner", "C", "Click the surface to place a corner; click a corner to select it."),
    "patch": ("Patch", "P", "Click 3 or 4 corners in turn (or the surface for a new corner); "
                            "click the first corner again to close a triangle. Esc cancels."),
}

def default_up_axis(surface) -> str:
    """The up axis of a surface the artist has not chosen one for: Y, except the Z-up demo."""
    global _DEMO_HASH
    if _DEMO_HASH is None:
        try:
            _DEMO_HASH = file_sha256(DEMO_SURFACE)
        except OSError:
            _DEMO_HASH = ""
    return "z" if surface.content_hash and surface.content_hash == _DEMO_HASH else camera.DEFAULT_UP


_DEMO_HASH: str | None = None

SURFACE_FILTER = "Meshes (*.obj *.ply *.stl *.vtk *.vtp *.off *.glb *.gltf);;All files (*)"
SESSION_FILTER = "quadfill sessions (*.json);;All files (*)"
MESH_FILTER = "Wavefront OBJ (*.obj);;Stanford PLY (*.ply)"
RECENT_MAX = 8
NO_SURFACE_HINT = "No surface open: File ▸ Open Surface (Ctrl+O), or drop a mesh file on the window."
PLURAL = {"corner": "corners", "side": "sides", "patch": "patches"}


class HintLabel(QLabel):
    """The status bar's tool hint: ends in "…" when it does not fit, full text as tooltip.

    A plain QLabel cut the longer hints off mid-word at the usual window
    widths, with no way to read the rest.
    """

    def setText(self, text: str) -> None:  # noqa: N802 - Qt API
        super().setText(text)
        self.setToolTip(text)

    def minimumSizeHint(self):  # noqa: N802 - Qt API
        hint = super().minimumSizeHint()
        hint.setWidth(0)
        return hint

    def displayed_text(self) -> str:
        """The text as drawn at the label's current width."""
        return self.fontMetrics().elidedText(self.text(), Qt.ElideRight, self.contentsRect().width())

    def paintEvent(self, event) -> None:  # noqa: N802 - Qt API
        painter = QPainter(self)
        painter.drawText(self.contentsRect(), int(Qt.AlignLeft | Qt.AlignVCenter), self.displayed_text())


class MainWindow(QMainWindow):
    """The quadfill editor.

    Parameters
    ----------
    surface : path-like, optional
        A surface to open with an empty network.
    session : path-like, optional
        A session to open (wins over ``surface``).
    settings : QSettings, optional
        Where recent files live (tests pass a throw-away one).
    autosave_path : path-like, optional
        Where the recovery copy is written; by default in the user's data
        folder.
    """

    def __init__(self, surface=None, session=None, *, settings: QSettings | None = None,
                 autosave_path=None, size=(1200, 800)) -> None:
        super().__init__()
        self.setWindowTitle("quadfill")
        self.resize(*size)  # unless the settings remember a size (see _restore_window)
        self.setAcceptDrops(True)
        self.settings = settings if settings is not None else QSettings("quadfill", "quadfill")
        self.autosaver = Autosave(autosave_path if autosave_path is not None else default_autosave_path(),
                                  self.autosave, self)
        self.autosave_path = self.autosaver.path

        self.doc: Document | None = None
        self.tool = "select"
        self.selection: tuple | None = None
        self.pending: list[int] = []  # corners clicked so far by the patch tool
        self._unsubscribe = None
        self.last_update_ms = 0.0

        # auto_update=False: pyvistaqt otherwise re-renders 5 times a second
        # whether anything changed or not (a quarter of a core on llvmpipe,
        # idle). The editor renders when the model, the selection or the
        # camera changes; Qt repaints the last frame on expose.
        self.plotter = QtInteractor(self, multi_samples=0, line_smoothing=False,
                                    point_smoothing=False, polygon_smoothing=False, auto_update=False)
        self.setCentralWidget(self.plotter)
        self.viewport = Viewport(self.plotter)
        self.navigation = Navigation(self.viewport, self.settings, default_up_axis)
        self._events = ViewportInput(self)
        self.plotter.installEventFilter(self._events)

        self.stack = QUndoStack(self)
        self.stack.cleanChanged.connect(lambda *_: self._update_title())
        self.stack.indexChanged.connect(lambda *_: self._after_stack_change())
        self.stack.indexChanged.connect(lambda *_: self._autosave_soon())

        self.highlighted_side: int | None = None  # its count field is hovered or focused
        self.inspector = Inspector(self.set_count, self.set_controls, self.fix_parity, self.highlight_side)
        scroll = QScrollArea()
        scroll.setWidgetResizable(True)
        # Scroll down, never sideways: labels wrap and fields shrink instead.
        scroll.setHorizontalScrollBarPolicy(Qt.ScrollBarAlwaysOff)
        scroll.setWidget(self.inspector)
        dock = QDockWidget("Inspector", self)
        dock.setObjectName("inspectorDock")
        dock.setWidget(scroll)
        # Wide enough for the longest alternative's text beside its picture.
        dock.setMinimumWidth(max(280, self.inspector.preferred_width()))
        self.addDockWidget(Qt.RightDockWidgetArea, dock)

        self.hint_label = HintLabel("")
        self.figures_label = QLabel("")
        self.statusBar().addWidget(self.hint_label, 1)
        self.statusBar().addPermanentWidget(self.figures_label)

        self._build_actions()
        self.set_tool("select")
        self._restore_window()

        if session is not None:
            self.open_session(session)
        elif surface is not None:
            self.open_surface(surface)
        if self.doc is None:
            self.inspector.show_selection(None, None)  # says how to open a surface
        self._show_empty_state()
        self._update_hint()
        self._update_title()

    # ----------------------------------------------------------- actions
    def _action(self, text, slot, shortcut=None, tip=None, menu=None, toolbar=None) -> QAction:
        action = QAction(text, self)
        if shortcut is not None:
            action.setShortcut(QKeySequence(shortcut))
            action.setShortcutContext(Qt.WindowShortcut)
        if tip:
            action.setStatusTip(tip)
            action.setToolTip(f"{tip} ({QKeySequence(shortcut).toString()})" if shortcut else tip)
        action.triggered.connect(lambda *_: self._guard(slot))
        if menu is not None:
            menu.addAction(action)
        if toolbar is not None:
            toolbar.addAction(action)
        self.addAction(action)
        return action

    def _build_actions(self) -> None:
        bar = self.menuBar()
        file_menu = bar.addMenu("&File")
        self.open_surface_action = self._action("Open &Surface…", self._ask_open_surface, "Ctrl+O",
                                                "Open a triangle mesh with an empty network", file_menu)
        self._action("Open Se&ssion…", self._ask_open_session, "Ctrl+Shift+O",
                     "Open a saved session", file_menu)
        self.recent_menu = file_menu.addMenu("Open &Recent")
        # Filled as it opens, never while one of its own items is being triggered.
        self.recent_menu.aboutToShow.connect(self._fill_recent)
        self.recent_menu.setEnabled(bool(self.recent_files()))
        file_menu.addSeparator()
        self.save_action = self._action("&Save Session", self.save, QKeySequence.Save,
                                        "Save the session", file_menu)
        self._action("Save Session &As…", self.save_as, "Ctrl+Shift+S",
                     "Save the session under a new name", file_menu)
        self._action("&Export Quad Mesh…", self._ask_export, "Ctrl+E",
                     "Write the welded quad mesh as OBJ or PLY", file_menu)
        file_menu.addSeparator()
        self._action("&Quit", self.close, QKeySequence.Quit, None, file_menu)

        edit = bar.addMenu("&Edit")
        # The stack's own actions keep their text and enabled state; their
        # trigger goes through cmd.undo / cmd.redo, which survive a refusal.
        self.undo_action = self.stack.createUndoAction(self, "&Undo")
        self.undo_action.setShortcuts([QKeySequence(k) for k in UNDO_KEYS])
        self.redo_action = self.stack.createRedoAction(self, "&Redo")
        self.redo_action.setShortcuts([QKeySequence(k) for k in REDO_KEYS])
        for a, slot in ((self.undo_action, self.undo), (self.redo_action, self.redo)):
            a.triggered.disconnect()
            a.triggered.connect(lambda *_, slot=slot: self._guard(slot))
            a.setShortcutContext(Qt.WindowShortcut)
            edit.addAction(a)
            self.addAction(a)
        edit.addSeparator()
        self.delete_action = self._action("&Delete", self.delete_selection, QKeySequence.Delete,
                                          "Delete the selection and what depends on it", edit)
        self.delete_action.setShortcuts([QKeySequence(QKeySequence.Delete), QKeySequence("Backspace")])
        self.fix_parity_action = self._action("Fix &Parity", self.fix_parity, "Ctrl+P",
                                              "Make every patch's total even with the fewest changes", edit)
        edit.addSeparator()
        more = self._action("Add an &Edge", lambda: self.step_selected_count(1), "+",
                            "One more edge on the selected side (also Ctrl+wheel)", edit)
        more.setShortcuts([QKeySequence(k) for k in ("+", "Shift++", "=")])
        self._action("Remove an E&dge", lambda: self.step_selected_count(-1), "-",
                     "One edge less on the selected side (also Ctrl+wheel)", edit)
        self._action("Cancel", self.cancel_pending, "Esc", None, None)

        tools = self.addToolBar("Tools")
        tools.setObjectName("toolsBar")
        self.tool_actions = {}
        group = QActionGroup(self)
        group.setExclusive(True)
        tools_menu = bar.addMenu("&Tools")
        for name, (label, key, hint) in TOOLS.items():
            action = self._action(label, lambda n=name: self.set_tool(n), key, hint.split(";")[0],
                                  tools_menu, tools)
            action.setCheckable(True)
            group.addAction(action)
            self.tool_actions[name] = action
        tools.addSeparator()
        tools.addAction(self.undo_action)
        tools.addAction(self.redo_action)
        tools.addAction(self.delete_action)
        tools.addAction(self.fix_parity_action)
        view = bar.addMenu("&View")
        self.navigation.build_menu(view, self._action)
        self.navigation.selection_points = self.selection_points
        tools.addAction(self.navigation.frame_all_action)

    def _guard(self, slot) -> None:
        """Run an action's slot; a failure becomes a message, not a crash."""
        try:
            slot()
        except Exception as error:
            self.report_error(error)

    # -------------------------------------------------------------- tools
    def set_tool(self, name: str) -> None:
        """Switch the active tool (``"select"``, ``"corner"`` or ``"patch"``)."""
        if name not in TOOLS:
            raise ValueError(f"unknown tool {name!r}")
        self.tool = name
        self.tool_actions[name].setChecked(True)
        self.cancel_pending()
        self._update_hint()

    def cancel_pending(self) -> None:
        """Forget the corners the patch tool has collected (Esc)."""
        if self.pending:
            self.pending = []
            self._redraw_corners()
            self.viewport.render()
        self._update_hint()

    def _update_hint(self) -> None:
        """The status bar's prompt for what to do next, true to the tool's state."""
        if self.doc is None:
            self.hint_label.setText(NO_SURFACE_HINT)
        elif self.tool == "patch" and self.pending:
            n = len(self.pending)
            self.hint_label.setText(f"Patch: {plural(n, 'corner')} so far; "
                                    + ("click the first corner to close a triangle, or a 4th corner"
                                       if n == 3 else "click the next corner") + ". Esc cancels.")
        else:
            self.hint_label.setText(TOOLS[self.tool][2])

    def frame_all(self) -> None:
        """Fit the surface in view."""
        self.navigation.frame_all()

    def selection_points(self) -> np.ndarray | None:
        """Points of the selected corner, side or patch (all corners if nothing is selected)."""
        if self.doc is None:
            return None
        net = self.doc.network
        if self.selection is None or not self.doc.exists(self.selection):
            return np.array([c.position for c in net.corners.values()]).reshape(-1, 3)
        kind, key = self.selection
        if kind == "corner":
            return net.corner(key).position[None]
        if kind == "side":
            return net.side(key).curve
        mesh = net.patch_mesh(key)
        return mesh.points if mesh is not None else scene.patch_outline(net, key)

    # ---------------------------------------------------------- documents
    def set_document(self, doc: Document | None, mesh=None) -> None:
        """Show a new document; the undo history starts afresh.

        ``mesh`` is the surface's :meth:`Viewport.surface_mesh` if the loader
        already computed it.
        """
        if self._unsubscribe is not None:
            self._unsubscribe()
            self._unsubscribe = None
        self.doc = doc
        self.selection = None
        self.highlighted_side = None
        self.pending = []
        self.stack.clear()
        if doc is not None:
            self.viewport.set_surface(doc.surface, mesh)
            self._unsubscribe = doc.network.subscribe(self._on_change)
            self._redraw_all()
            self.navigation.surface_opened(doc.surface)
            self.navigation.home(doc.network)
            loops = doc.surface.n_boundary_loops
            if loops:
                self.statusBar().showMessage(
                    f"This surface has {plural(loops, 'open boundary', 'open boundaries')} (holes or rims): "
                    "keep patches off them.", 10000)
        self._show_empty_state()
        self.inspector.show_selection(doc, None)
        self._update_hint()
        self._update_title()

    def _show_empty_state(self) -> None:
        """With no surface, the viewport itself says how to open one."""
        self.viewport.set_message(None if self.doc is not None else
                                  "Open a surface to start:\nFile ▸ Open Surface (Ctrl+O),\n"
                                  "or drop a mesh file here.")

    def _load_with_progress(self, what: str, work):
        """Run ``work()`` in a worker thread while the window keeps painting.

        Loading a surface of a million triangles (reading it, welding it,
        building its spatial queries) takes seconds. It runs in a thread;
        the GUI thread spins a local event loop behind a window-modal busy
        dialog, so the window repaints and the user cannot start a second
        edit meanwhile. The loaders are numpy/VTK code that builds new
        objects only, so nothing is shared with the GUI thread until the
        result is handed back.

        Returns
        -------
        object
            What ``work`` returned; its exception is re-raised here.
        """
        from concurrent.futures import ThreadPoolExecutor

        dialog = QProgressDialog(f"Loading {what}…", None, 0, 0, self)
        dialog.setWindowTitle("quadfill")
        dialog.setWindowModality(Qt.WindowModal)
        # Shown only if the load is not over in 0.3 s; a busy bar (range 0-0)
        # animates by itself, so nothing has to drive it from here.
        dialog.setMinimumDuration(0)
        dialog.reset()
        QApplication.setOverrideCursor(Qt.WaitCursor)
        loop = QEventLoop()
        with ThreadPoolExecutor(max_workers=1, thread_name_prefix="quadfill-load") as pool:
            future = pool.submit(work)
            timer = QTimer()
            timer.setInterval(20)
            timer.timeout.connect(lambda: loop.quit() if future.done() else None)
            timer.start()
            QTimer.singleShot(300, lambda: None if future.done() else dialog.show())
            try:
                if not future.done():
                    loop.exec()
            finally:
                timer.stop()
                QApplication.restoreOverrideCursor()
                dialog.close()
                dialog.deleteLater()
                # Keys go back to the editor (without a window manager the
                # closed dialog left no window active, and shortcuts died).
                self.activateWindow()
            return future.result()

    @staticmethod
    def _load_surface(path) -> Surface:
        surface = Surface.load(path)
        surface.build_queries()  # the slow part of a big mesh, off the GUI thread too
        return surface

    @staticmethod
    def _load_session(path) -> tuple:
        network = load_session(path)
        return network, Viewport.surface_mesh(network.surface)

    def _open(self, path, title: str, load, errors: tuple, make_document, remember: bool = True) -> bool:
        """Load in the worker thread, then show it; on failure a dialog and the current document stays.

        ``load`` runs in the loader thread and returns ``(loaded, mesh)``;
        ``make_document`` turns ``loaded`` into the document in the GUI thread;
        ``remember`` lists the file under Open Recent.
        """
        if not self._maybe_keep_changes():
            return False
        try:
            loaded, mesh = self._load_with_progress(Path(path).name, load)
        except errors as error:
            self.error_dialog(title, str(error))
            return False
        self.set_document(make_document(loaded), mesh)
        if remember:
            self._add_recent(path)
        return True

    def open_surface(self, path) -> bool:
        """Open a surface with an empty network; errors go to a dialog.

        Returns
        -------
        bool
            Whether it opened (on failure the current document is kept).
        """
        def load():
            surface = self._load_surface(path)
            return surface, Viewport.surface_mesh(surface)  # the drawable mesh is made in the loader thread too

        return self._open(path, "Cannot open surface", load, (SurfaceError, OSError, ValueError), Document)

    def open_session(self, path, remember: bool = True) -> bool:
        """Open a session file; errors go to a dialog (``remember``: list it under Open Recent).

        Returns
        -------
        bool
            Whether it opened (on failure the current document is kept).
        """
        def make_document(network):
            document = Document(network.surface, network)
            document.session_path = Path(path).resolve()
            return document

        return self._open(
            path, "Cannot open session", lambda: self._load_session(path),
            (SessionError, SurfaceError, NetworkError, OSError, ValueError), make_document, remember,
        )

    def save(self) -> bool:
        """Save to the session's file (asks for one the first time)."""
        if self.doc is None:
            return False
        if self.doc.session_path is None or self.doc.session_path == DEMO_SESSION.resolve():
            return self.save_as()
        return self.save_to(self.doc.session_path)

    def save_as(self) -> bool:
        """Ask for a file name and save there."""
        if self.doc is None:
            return False
        path, _ = QFileDialog.getSaveFileName(self, "Save session", str(self._suggest_dir()), SESSION_FILTER)
        if not path:
            return False
        if not path.endswith(".json"):
            path += ".json"
        return self.save_to(path)

    def save_to(self, path) -> bool:
        """Write the session to ``path``; errors go to a dialog."""
        try:
            save_session(self.doc.network, path)
        except (SessionError, OSError, ValueError) as error:
            self.error_dialog("Cannot save session", str(error))
            return False
        self.doc.session_path = Path(path).resolve()
        self.stack.setClean()
        self._add_recent(path)
        self.autosaver.remove()
        self._update_title()
        self.statusBar().showMessage(f"Saved {path}", 4000)
        return True

    def export_to(self, path) -> bool:
        """Write the welded quad mesh (OBJ or PLY by suffix); errors go to a dialog."""
        if self.doc is None:
            return False
        if not self._export_anyway():
            self.statusBar().showMessage("Export cancelled: nothing written", 4000)
            return False
        try:
            mesh = self.doc.network.welded_mesh()
            if mesh.n_faces == 0:
                raise ValueError("there are no quads to export yet: make a patch first")
            mesh.save(path)
        except (OSError, ValueError) as error:
            self.error_dialog("Cannot export quad mesh", str(error))
            return False
        self.statusBar().showMessage(f"Exported {mesh.n_faces} quads to {path}", 4000)
        return True

    def _export_anyway(self) -> bool:
        """If the network has problems, list them and ask before writing (True: go on)."""
        lines = problem_lines(self.doc.network, lambda p: f"patch {self.doc.handle('patch', p)}")
        if not lines:
            return True
        shown = lines[:8] + ([f"… and {len(lines) - 8} more"] if len(lines) > 8 else [])
        answer = QMessageBox.warning(
            self, "Export a mesh with problems?",
            "The quad mesh is not clean:\n\n" + "\n".join(f"• {line}" for line in shown)
            + "\n\nExport it anyway?", QMessageBox.Save | QMessageBox.Cancel, QMessageBox.Cancel)
        return answer == QMessageBox.Save

    def _suggest_dir(self) -> Path:
        if self.doc is not None and self.doc.session_path is not None:
            return self.doc.session_path.parent
        if self.doc is not None and self.doc.surface.path is not None:
            return self.doc.surface.path.parent
        return Path.cwd()

    def _ask_open_surface(self) -> None:
        path, _ = QFileDialog.getOpenFileName(self, "Open surface", str(self._suggest_dir()), SURFACE_FILTER)
        if path:
            self.open_surface(path)

    def _ask_open_session(self) -> None:
        path, _ = QFileDialog.getOpenFileName(self, "Open session", str(self._suggest_dir()), SESSION_FILTER)
        if path:
            self.open_session(path)

    def _ask_export(self) -> None:
        if self.doc is None:
            return
        path, chosen = QFileDialog.getSaveFileName(self, "Export quad mesh", str(self._suggest_dir()), MESH_FILTER)
        if path:
            if Path(path).suffix.lower() not in (".obj", ".ply"):
                path += ".ply" if "PLY" in chosen else ".obj"
            self.export_to(path)

    def open_path(self, path) -> bool:
        """Open a session (``.json``) or a surface, by file name."""
        return self.open_session(path) if str(path).lower().endswith(".json") else self.open_surface(path)

    # ------------------------------------------------------------- recent
    def recent_files(self) -> list[str]:
        """Recently opened or saved files, newest first."""
        value = self.settings.value("recent", [])
        if isinstance(value, str):
            value = [value]
        # The recovery copy is deleted on a clean exit: never offer it (older
        # versions listed it after a recovery).
        return [str(v) for v in (value or []) if not self.autosaver.is_copy(v)]

    def _add_recent(self, path) -> None:
        if self.autosaver.is_copy(path):
            return
        path = str(Path(path).resolve())
        files = [path] + [f for f in self.recent_files() if f != path]
        self.settings.setValue("recent", files[:RECENT_MAX])
        self.recent_menu.setEnabled(True)

    def _fill_recent(self) -> None:
        self.recent_menu.clear()
        files = self.recent_files()
        for f in files:
            action = self.recent_menu.addAction(f)
            action.triggered.connect(lambda *_, f=f: self._guard(lambda: self.open_path(f)))
        self.recent_menu.setEnabled(bool(files))

    # ------------------------------------------------------ drag and drop
    def dragEnterEvent(self, event) -> None:  # noqa: N802 - Qt API
        if event.mimeData().hasUrls() and any(u.isLocalFile() for u in event.mimeData().urls()):
            event.acceptProposedAction()
        else:
            event.ignore()

    def dropEvent(self, event) -> None:  # noqa: N802 - Qt API
        files = [u.toLocalFile() for u in event.mimeData().urls() if u.isLocalFile()]
        if files:
            event.acceptProposedAction()
            self._guard(lambda: self.open_path(files[0]))

    # ------------------------------------------------------ unsaved work
    def _maybe_keep_changes(self) -> bool:
        """Ask what to do with unsaved changes; False means "cancel"."""
        if self.doc is None or self.stack.isClean():
            return True
        answer = QMessageBox.question(
            self, "Unsaved changes", "The network has unsaved changes. Save them first?",
            QMessageBox.Save | QMessageBox.Discard | QMessageBox.Cancel, QMessageBox.Save)
        if answer == QMessageBox.Save:
            return self.save()
        return answer == QMessageBox.Discard

    def _restore_window(self) -> None:
        """Size, position, maximised state and dock layout as the artist last left them."""
        geometry = self.settings.value("window/geometry")
        if geometry is not None:
            self.restoreGeometry(geometry)
        state = self.settings.value("window/state")
        if state is not None:
            self.restoreState(state)

    def closeEvent(self, event) -> None:  # noqa: N802 - Qt API
        if not self._maybe_keep_changes():
            event.ignore()
            return
        self.settings.setValue("window/geometry", self.saveGeometry())
        self.settings.setValue("window/state", self.saveState())
        self.autosaver.remove()
        if self._unsubscribe is not None:
            self._unsubscribe()
            self._unsubscribe = None
        self.plotter.close()
        event.accept()

    def _autosave_soon(self) -> None:
        if shiboken6.isValid(self.stack) and not self.stack.isClean():
            self.autosaver.schedule()

    def autosave(self) -> bool:
        """Write a recovery copy of unsaved work (nothing if all is saved)."""
        if self.doc is None or self.stack.isClean():
            return False
        try:
            self.autosave_path.parent.mkdir(parents=True, exist_ok=True)
            save_session(self.doc.network, self.autosave_path)
        except (SessionError, OSError, ValueError) as error:
            self.statusBar().showMessage(f"Autosave failed: {error}", 6000)
            return False
        return True

    def offer_recovery(self) -> bool:
        """If an autosave from an earlier run exists, offer to open it.

        Returns
        -------
        bool
            Whether the recovered session was opened.
        """
        if not self.autosave_path.is_file():
            return False
        answer = QMessageBox.question(
            self, "Recover unsaved work",
            f"quadfill found unsaved work from an earlier session ({self.autosave_path}). Open it?",
            QMessageBox.Open | QMessageBox.Discard, QMessageBox.Open)
        if answer != QMessageBox.Open:
            self.autosaver.remove()
            return False
        if not self.open_session(self.autosave_path, remember=False):
            return False
        # The recovered work is not saved anywhere real yet.
        self.doc.session_path = None
        self.stack.resetClean()
        self._update_title()
        return True

    # ---------------------------------------------------------- errors
    def error_dialog(self, title: str, message: str) -> None:
        """Show a modal error dialog (tests monkeypatch QMessageBox.critical)."""
        QMessageBox.critical(self, title, message)

    def report_error(self, error: Exception) -> None:
        """An edit the model refused, or an unexpected failure: say so, keep going."""
        if isinstance(error, (NetworkError, ValueError)):
            self.statusBar().showMessage(f"Not done: {error}", 8000)
        else:
            # To the log (app.logs), with the traceback, for a bug report.
            logging.getLogger(LOGGER_NAME).error("internal error", exc_info=error)
            self.statusBar().showMessage(f"Internal error ({type(error).__name__}): {error}", 10000)

    # ----------------------------------------------------------- picking
    def _to_display(self, pos) -> tuple[float, float]:
        """Qt widget position (logical, y down) -> VTK display pixels (y up)."""
        ratio = self.plotter.devicePixelRatioF()
        height = self.plotter.renderer.GetSize()[1]
        return pos.x() * ratio, height - 1 - pos.y() * ratio

    def pick_at(self, pos):
        """What lies under a Qt widget position (see :meth:`Viewport.pick`)."""
        return self.viewport.pick(*self._to_display(pos))

    def click_at(self, pos) -> None:
        """A left click (press and release in place) in the viewport."""
        if self.doc is None:
            return
        pick = self.pick_at(pos)
        if self.tool == "select":
            self.select((pick.kind, pick.key) if pick.kind in ("corner", "side", "patch") else None)
        elif self.tool == "corner":
            if pick.kind == "corner":
                self.select(("corner", pick.key))
            elif pick.point is not None:
                command = self.run(cmd.AddCorner(self.doc, pick.point))
                if command is not None:
                    self.select(("corner", self.doc.current("corner", command.handle)))
            else:
                self.statusBar().showMessage("Missed the surface: click on the model to place a corner", 3000)
        elif self.tool == "patch":
            self._patch_click(pick)

    def _patch_click(self, pick) -> None:
        if pick.kind == "corner":
            corner = pick.key
        elif pick.point is not None:
            command = self.run(cmd.AddCorner(self.doc, pick.point))
            if command is None:
                return
            corner = self.doc.current("corner", command.handle)
        else:
            self.statusBar().showMessage("Missed the surface", 3000)
            return
        if self.pending and corner == self.pending[0]:
            if len(self.pending) == 3:
                self._make_patch()
            else:
                self.statusBar().showMessage("A patch needs 3 or 4 corners", 3000)
            return
        if corner in self.pending:
            self.statusBar().showMessage("That corner is already in the patch", 3000)
            return
        self.pending.append(corner)
        self._redraw_corners()
        self.viewport.render()
        if len(self.pending) == 4:
            self._make_patch()
        else:
            self._update_hint()

    def _make_patch(self) -> None:
        corners, self.pending = self.pending, []
        self._update_hint()
        command = self.run(cmd.MakePatch(self.doc, corners))
        self._redraw_corners()
        if command is not None:
            self.select(("patch", command.patch_id))
        else:
            self.viewport.render()

    # ----------------------------------------------------------- editing
    def run(self, command) -> cmd.NetworkCommand | None:
        """Execute and push a command; a refused edit becomes a status message."""
        try:
            return cmd.run(self.stack, command)
        except (NetworkError, ValueError) as error:
            self.report_error(error)
            return None

    def undo(self) -> None:
        """Undo the last edit; if the model refuses, say why and change nothing."""
        text = self.stack.undoText()
        error = cmd.undo(self.stack)
        if error is not None:
            self.statusBar().showMessage(f"Cannot undo “{text}”: {error}. Undo stops here; "
                                         "make the patch again with the Patch tool (P).", 15000)

    def redo(self) -> None:
        """Redo the next edit; if the model refuses, say why and change nothing."""
        text = self.stack.redoText()
        error = cmd.redo(self.stack)
        if error is not None:
            self.statusBar().showMessage(f"Cannot redo “{text}”: {error}", 12000)

    def select(self, selection: tuple | None) -> None:
        """Select ``(kind, model id)`` or nothing, and show it."""
        old = self.selection
        self.selection = selection
        self.inspector.show_selection(self.doc, selection)
        self._restyle_selection(old, selection)
        self.viewport.render()

    def set_count(self, side_id: int, count: int) -> None:
        """Set a side's count (from a spinbox step): regenerates live."""
        if self.doc is None:
            return
        start = time.perf_counter()
        # The change listener renders synchronously, so the frame for this
        # step is on screen before the spinbox's auto-repeat fires again.
        self.run(cmd.SetCount(self.doc, side_id, count))
        self.last_update_ms = (time.perf_counter() - start) * 1000.0

    def selected_side(self) -> int | None:
        """The selected side's model id, if a side is selected."""
        if self.doc is not None and self.selection is not None and self.selection[0] == "side" \
                and self.doc.exists(self.selection):
            return self.selection[1]
        return None

    def step_selected_count(self, step: int) -> None:
        """Add (+1) or remove (-1) an edge on the selected side: one undoable step each time."""
        side = self.selected_side()
        if side is None:
            self.statusBar().showMessage("Select a side first: +/− and Ctrl+wheel step its edge count", 4000)
            return
        count = self.doc.network.side(side).count + step
        if count < 1:
            self.statusBar().showMessage("A side needs at least 1 edge", 3000)
            return
        start = time.perf_counter()
        self.run(cmd.SetCount(self.doc, side, count, merge=False))
        self.last_update_ms = (time.perf_counter() - start) * 1000.0

    def set_controls(self, patch_id: int, controls: dict, text: str = "Change pattern") -> None:
        """Set a patch's pattern controls (from the inspector)."""
        if self.doc is not None:
            self.run(cmd.SetControls(self.doc, patch_id, controls, text))

    def fix_parity(self) -> None:
        """Apply the model's minimal parity fix as one undoable step."""
        if self.doc is None:
            return
        if not self.doc.network.odd_patches():
            self.statusBar().showMessage("Every patch already has an even total", 3000)
            return
        command = self.run(cmd.FixParity(self.doc))
        if command is not None:
            self.statusBar().showMessage(f"Fixed parity: changed {len(command.new)} side(s) by one", 4000)

    def delete_selection(self) -> None:
        """Delete the selection with everything that depends on it."""
        if self.doc is None or self.selection is None:
            return
        kind, key = self.selection
        command = cmd.DeleteItems(self.doc, **{PLURAL[kind]: [key]})
        self.selection = None
        self.run(command)
        self.inspector.show_selection(self.doc, None)

    def drag_corner_to(self, corner_id: int, pos) -> None:
        """Move a corner live while it is dragged (committed on release)."""
        pick = self.viewport.pick(*self._to_display(pos))
        if pick.point is None:
            return  # off the surface: the corner stays where it last was
        try:
            self.doc.network.move_corner(corner_id, pick.point)
        except NetworkError as error:
            self.report_error(error)

    def finish_drag(self, corner_id: int, start) -> None:
        """Record a finished drag as one undoable move."""
        end = self.doc.network.corner(corner_id).position.copy()
        if not np.array_equal(start, end):
            self.run(cmd.MoveCorner(self.doc, corner_id, start, end))

    def _after_stack_change(self) -> None:
        if not shiboken6.isValid(self.stack):
            return
        # Undo/redo can remove or re-create the selected element.
        if self.selection is not None and self.doc is not None and not self.doc.exists(self.selection):
            self.selection = None
            self.inspector.show_selection(self.doc, None)
        if self.pending and self.doc is not None:
            self.pending = [c for c in self.pending if c in self.doc.network.corners]
            self._update_hint()
        self._update_title()

    # ----------------------------------------------------------- drawing
    def _on_change(self, change: NetworkChange) -> None:
        """Model listener: redraw exactly what changed."""
        try:
            self._apply_change(change)
        except Exception as error:
            self.report_error(error)

    def _apply_change(self, change: NetworkChange) -> None:
        net = self.doc.network
        vp = self.viewport
        for s in change.sides_removed:
            vp.remove_side(s, render=False)
        for p in change.patches_removed:
            vp.remove_patch(p, render=False)
        patches = (change.patches_added | change.patches_changed) - change.patches_removed
        patches = {p for p in patches if p in net.patches}
        for p in sorted(patches):
            self._draw_patch(p)
        sides = (change.sides_added | change.sides_changed) - change.sides_removed
        # A patch turning odd or even recolours all of its sides.
        sides |= {s for p in patches for s in net.patch(p).sides}
        for s in sorted(sides):
            if s in net.sides:
                self._draw_side(s)
        if change.corners_added or change.corners_removed or change.corners_moved:
            self._redraw_corners()
        scene.draw_labels(vp, net, self.selection)
        self._update_status()
        self.inspector.refresh()
        vp.render()

    def highlight_side(self, side_id: int | None) -> None:
        """Show which side a count field stands for (the inspector calls this on hover and focus)."""
        old, self.highlighted_side = self.highlighted_side, side_id
        if old == side_id or self.doc is None:
            return
        for s in (old, side_id):
            if s is not None and s in self.doc.network.sides:
                self._draw_side(s)
        self.viewport.render()

    def _redraw_all(self) -> None:
        scene.draw_network(self.viewport, self.doc.network, self.selection, self.pending, self.highlighted_side)
        self._update_status()
        self.viewport.render()

    def _draw_side(self, side_id: int) -> None:
        scene.draw_side(self.viewport, self.doc.network, side_id, self.selection, self.highlighted_side)

    def _draw_patch(self, patch_id: int) -> None:
        scene.draw_patch(self.viewport, self.doc.network, patch_id, self.selection)

    def _redraw_corners(self) -> None:
        if self.doc is not None:
            scene.draw_corners(self.viewport, self.doc.network, self.selection, self.pending)

    def _restyle_selection(self, old, new) -> None:
        if self.doc is None:
            return
        net = self.doc.network
        for sel in (old, new):
            if sel is None:
                continue
            kind, key = sel
            if kind == "side" and key in net.sides:
                self._draw_side(key)
            elif kind == "patch" and key in net.patches:
                self._draw_patch(key)
        self._redraw_corners()
        scene.draw_labels(self.viewport, net, new)

    def _update_status(self) -> None:
        if self.doc is None:
            self.figures_label.setText("")
            return
        self.figures_label.setText(self.doc.figures().text())

    def _update_title(self) -> None:
        if not shiboken6.isValid(self.stack):  # signals still arriving while Qt tears down
            return
        if self.doc is None:
            self.setWindowTitle("quadfill")
            return
        name = (self.doc.session_path.name if self.doc.session_path is not None
                else (self.doc.surface.path.name if self.doc.surface.path is not None else "untitled"))
        self.setWindowTitle(f"{name}[*] — quadfill")
        self.setWindowModified(not self.stack.isClean())
