"""The editor's files: open a surface or a session, save, export, recent files, recovery.

One window's file lifecycle. Loading runs in a worker thread behind a busy
dialog, so the window keeps painting; a file that cannot be used shows a
dialog and keeps the current document; unsaved work is asked about before
it is replaced, and copied for recovery within seconds of every change
(:mod:`app.autosave`).
"""

from __future__ import annotations

from pathlib import Path

import shiboken6
from PySide6.QtCore import QEventLoop, Qt, QTimer
from PySide6.QtGui import QKeySequence
from PySide6.QtWidgets import QApplication, QFileDialog, QMessageBox, QProgressDialog

from quadcore.network import NetworkError, compiled
from quadcore.network.session import SessionError, load_session, save_session
from quadcore.network.surface import Surface, SurfaceError, file_sha256

from . import camera
from .autosave import Autosave, default_autosave_path
from .document import Document, problem_lines
from .viewport import Viewport

__all__ = ["Files", "DEMO_SESSION", "DEMO_SURFACE", "default_up_axis"]

ASSETS = Path(__file__).resolve().parent.parent / "assets"
DEMO_SESSION = ASSETS / "demo_session.json"
DEMO_SURFACE = ASSETS / "demo_surface.ply"
SURFACE_FILTER = "Meshes (*.obj *.ply *.stl *.vtk *.vtp *.off *.glb *.gltf);;All files (*)"
SESSION_FILTER = "quadfill sessions (*.json);;All files (*)"
MESH_FILTER = "Wavefront OBJ (*.obj);;Stanford PLY (*.ply)"
RECENT_MAX = 8
_DEMO_HASH: str | None = None


def default_up_axis(surface) -> str:
    """The up axis of a surface the artist has not chosen one for: Y, except the Z-up demo."""
    global _DEMO_HASH
    if _DEMO_HASH is None:
        try:
            _DEMO_HASH = file_sha256(DEMO_SURFACE)
        except OSError:
            _DEMO_HASH = ""
    return "z" if surface.content_hash and surface.content_hash == _DEMO_HASH else camera.DEFAULT_UP


class Files:
    """The File menu's work for one window.

    Parameters
    ----------
    window : app.window.MainWindow
        Shows what is opened (:meth:`~app.window.MainWindow.set_document`)
        and owns the undo stack whose clean state says what is saved.
    autosave_path : path-like, optional
        Where the recovery copy is written; by default in the user's data folder.
    """

    def __init__(self, window, autosave_path=None) -> None:
        self.window = window
        self.settings = window.settings
        self.autosaver = Autosave(autosave_path if autosave_path is not None else default_autosave_path(),
                                  self.autosave, window)
        self.autosave_path = self.autosaver.path
        self.recent_menu = None
        window.stack.indexChanged.connect(lambda *_: self._autosave_soon())

    @property
    def doc(self) -> Document | None:
        return self.window.doc

    def build_menu(self, menu, add_action) -> None:
        """Fill the File menu; ``add_action(text, slot, shortcut, tip, menu)`` makes one action."""
        add_action("Open &Surface…", lambda: self._ask_open("Open surface", SURFACE_FILTER, self.open_surface),
                   "Ctrl+O", "Open a triangle mesh with an empty network", menu)
        add_action("Open Se&ssion…", lambda: self._ask_open("Open session", SESSION_FILTER, self.open_session),
                   "Ctrl+Shift+O", "Open a saved session", menu)
        self.recent_menu = menu.addMenu("Open &Recent")
        # Filled as it opens, never while one of its own items is being triggered.
        self.recent_menu.aboutToShow.connect(self._fill_recent)
        self.recent_menu.setEnabled(bool(self.recent_files()))
        menu.addSeparator()
        add_action("&Save Session", self.save, QKeySequence.Save, "Save the session", menu)
        add_action("Save Session &As…", self.save_as, "Ctrl+Shift+S", "Save the session under a new name", menu)
        add_action("&Export Quad Mesh…", self._ask_export, "Ctrl+E", "Write the welded quad mesh as OBJ or PLY", menu)
        menu.addSeparator()
        add_action("&Quit", self.window.close, QKeySequence.Quit, None, menu)

    def _error(self, title: str, message: str) -> None:
        QMessageBox.critical(self.window, title, message)

    def _status(self, text: str, ms: int = 4000) -> None:
        self.window.statusBar().showMessage(text, ms)

    # ------------------------------------------------------------ opening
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

        dialog = QProgressDialog(f"Loading {what}…", None, 0, 0, self.window)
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
                self.window.activateWindow()
            return future.result()

    @staticmethod
    def _load_surface(path) -> Surface:
        surface = Surface.load(path)
        surface.build_queries()  # the slow part of a big mesh, off the GUI thread too
        compiled.warm_up()  # and so is the first edit's compiled code
        return surface

    @staticmethod
    def _load_session(path) -> tuple:
        network = load_session(path)
        compiled.warm_up()
        return network, Viewport.surface_mesh(network.surface)

    def _open(self, path, title: str, load, errors: tuple, make_document, remember: bool = True) -> bool:
        """Load in the worker thread, then show it; on failure a dialog and the current document stays.

        ``load`` runs in the loader thread and returns ``(loaded, mesh)``;
        ``make_document`` turns ``loaded`` into the document in the GUI thread;
        ``remember`` lists the file under Open Recent.
        """
        if not self.maybe_keep_changes():
            return False
        try:
            loaded, mesh = self._load_with_progress(Path(path).name, load)
        except errors as error:
            self._error(title, str(error))
            return False
        self.window.set_document(make_document(loaded), mesh)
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

    def open_made_surface(self, path, make, title: str) -> bool:
        """Open a surface that ``make()`` makes and writes to ``path`` (run in the loading thread), with an empty
        network, as :meth:`open_surface` opens a file: unsaved changes asked about first, a failure shown in a
        dialog titled ``title`` and the current document kept.

        Returns
        -------
        bool
            Whether it opened.
        """
        def load():
            surface = make()
            surface.build_queries()
            compiled.warm_up()
            return surface, Viewport.surface_mesh(surface)

        return self._open(path, title, load, (SurfaceError, OSError, ValueError), Document)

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

    def open_path(self, path) -> bool:
        """Open a session (``.json``) or a surface, by file name."""
        return self.open_session(path) if str(path).lower().endswith(".json") else self.open_surface(path)

    # ------------------------------------------------------------- saving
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
        path, _ = QFileDialog.getSaveFileName(self.window, "Save session", str(self._suggest_dir()), SESSION_FILTER)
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
            self._error("Cannot save session", str(error))
            return False
        self.doc.session_path = Path(path).resolve()
        self.window.stack.setClean()
        self._add_recent(path)
        self.autosaver.remove()
        self.window.update_title()
        self._status(f"Saved {path}")
        return True

    def export_to(self, path) -> bool:
        """Write the welded quad mesh (OBJ or PLY by suffix); errors go to a dialog."""
        if self.doc is None:
            return False
        if not self._export_anyway():
            self._status("Export cancelled: nothing written")
            return False
        try:
            mesh = self.doc.network.welded_mesh()
            if mesh.n_faces == 0:
                raise ValueError("there are no quads to export yet: make a patch first")
            mesh.save(path)
        except (OSError, ValueError) as error:
            self._error("Cannot export quad mesh", str(error))
            return False
        self._status(f"Exported {mesh.n_faces} quads to {path}")
        return True

    def _export_anyway(self) -> bool:
        """If the network has problems, list them and ask before writing (True: go on)."""
        lines = problem_lines(self.doc.network)
        if not lines:
            return True
        shown = lines[:8] + ([f"… and {len(lines) - 8} more"] if len(lines) > 8 else [])
        answer = QMessageBox.warning(
            self.window, "Export a mesh with problems?",
            "The quad mesh is not clean:\n\n" + "\n".join(f"• {line}" for line in shown)
            + "\n\nExport it anyway?", QMessageBox.Save | QMessageBox.Cancel, QMessageBox.Cancel)
        return answer == QMessageBox.Save

    # ------------------------------------------------------------ dialogs
    def _suggest_dir(self) -> Path:
        if self.doc is not None and self.doc.session_path is not None:
            return self.doc.session_path.parent
        if self.doc is not None and self.doc.surface.path is not None:
            return self.doc.surface.path.parent
        return Path.cwd()

    def _ask_open(self, title: str, filters: str, open_file) -> None:
        path, _ = QFileDialog.getOpenFileName(self.window, title, str(self._suggest_dir()), filters)
        if path:
            open_file(path)

    def _ask_export(self) -> None:
        if self.doc is None:
            return
        path, chosen = QFileDialog.getSaveFileName(self.window, "Export quad mesh", str(self._suggest_dir()),
                                                   MESH_FILTER)
        if path:
            if Path(path).suffix.lower() not in (".obj", ".ply"):
                path += ".ply" if "PLY" in chosen else ".obj"
            self.export_to(path)

    def maybe_keep_changes(self) -> bool:
        """Ask what to do with unsaved changes; False means "cancel"."""
        if self.doc is None or self.window.stack.isClean():
            return True
        answer = QMessageBox.question(
            self.window, "Unsaved changes", "The network has unsaved changes. Save them first?",
            QMessageBox.Save | QMessageBox.Discard | QMessageBox.Cancel, QMessageBox.Save)
        if answer == QMessageBox.Save:
            return self.save()
        return answer == QMessageBox.Discard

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
            action.triggered.connect(lambda *_, f=f: self.window.guard(lambda: self.open_path(f)))
        self.recent_menu.setEnabled(bool(files))

    # ----------------------------------------------------------- recovery
    def _autosave_soon(self) -> None:
        if shiboken6.isValid(self.window.stack) and not self.window.stack.isClean():
            self.autosaver.schedule()

    def autosave(self) -> bool:
        """Write a recovery copy of unsaved work (nothing if all is saved)."""
        if self.doc is None or self.window.stack.isClean():
            return False
        try:
            self.autosave_path.parent.mkdir(parents=True, exist_ok=True)
            save_session(self.doc.network, self.autosave_path)
        except (SessionError, OSError, ValueError) as error:
            self._status(f"Autosave failed: {error}", 6000)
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
            self.window, "Recover unsaved work",
            f"quadfill found unsaved work from an earlier session ({self.autosave_path}). Open it?",
            QMessageBox.Open | QMessageBox.Discard, QMessageBox.Open)
        if answer != QMessageBox.Open:
            self.autosaver.remove()
            return False
        if not self.open_session(self.autosave_path, remember=False):
            return False
        # The recovered work is not saved anywhere real yet.
        self.doc.session_path = None
        self.window.stack.resetClean()
        self.window.update_title()
        return True
