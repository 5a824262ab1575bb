"""The editor's main window: viewport, tools, inspector, files.

The window is a view plus a set of commands over the model: the active
tool (:mod:`app.tools`) turns mouse clicks into undoable commands
(:mod:`app.commands`), and the window turns model change events into
viewport updates of exactly the corners, sides and patches that changed,
and editor state changes (:mod:`app.state`) into the status bar, the
inspector and the marks on the selection. Files are :mod:`app.files`'s.
Nothing the user does may kill it: every model error is caught and shown
in the status bar, every file error in a dialog.
"""

from __future__ import annotations

import logging

import numpy as np
import shiboken6
from PySide6.QtCore import QSettings, Qt
from PySide6.QtGui import QAction, QActionGroup, QKeySequence, QPainter, QUndoStack
from PySide6.QtWidgets import QDockWidget, QLabel, QMainWindow, QScrollArea
from pyvistaqt import QtInteractor

from quadcore.network import NetworkChange, NetworkError

from . import commands as cmd
from . import scene
from .blink import BlinkTimeout
from .document import Document, plural
from .fields import REDO_KEYS, UNDO_KEYS
from .files import DEMO_SESSION, DEMO_SURFACE, Files, default_up_axis
from .inspector import Inspector
from .logs import LOGGER_NAME
from .navigation import Navigation
from .state import EditorState
from .symmetry import SymmetryControl
from .viewport import Viewport
from .viewport_input import ViewportInput

__all__ = ["MainWindow", "DEMO_SESSION", "DEMO_SURFACE"]

NO_SURFACE_HINT = "No surface open: File ▸ Open Surface (Ctrl+O), or drop a mesh file on the window."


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
        self.editor = EditorState(self.run)
        self.editor.subscribe(self._on_editor)
        self._unsubscribe = None

        # auto_update=False: pyvistaqt otherwise re-renders 5 times a second
        # whether anything changed or not (a quarter of a core on llvmpipe,
        # idle). The editor renders when the model, the selection or the
        # camera changes; Qt repaints the last frame on expose.
        self.plotter = QtInteractor(self, multi_samples=0, line_smoothing=False,
                                    point_smoothing=False, polygon_smoothing=False, auto_update=False)
        self.setCentralWidget(self.plotter)
        self.viewport = Viewport(self.plotter)
        self.scene = scene.NetworkView(self.viewport, self.editor)
        self.editor.sides_crossed = self.viewport.sides_crossed
        self.navigation = Navigation(self.viewport, self.settings, default_up_axis)
        self._events = ViewportInput(self)
        self.plotter.installEventFilter(self._events)

        self.stack = QUndoStack(self)
        self.stack.cleanChanged.connect(lambda *_: self.update_title())
        self.stack.indexChanged.connect(lambda *_: self._after_stack_change())
        self.files = Files(self, autosave_path)

        self.inspector = Inspector(self.editor.set_count, self.editor.set_fill, self.editor.fix_parity,
                                   self.highlight_side, set_edge_length=self.editor.set_target_edge_length)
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
        self.tool_actions[self.editor.tool].setChecked(True)
        self._restore_window()
        self.blink = BlinkTimeout(self)

        if session is not None:
            self.files.open_session(session)
        elif surface is not None:
            self.files.open_surface(surface)
        if self.doc is None:
            self.inspector.show_selection(None, None)  # says how to open a surface
        self._show_empty_state()
        self._update_hint()
        self.update_title()

    @property
    def doc(self) -> Document | None:
        """The open document (None before a surface is opened)."""
        return self.editor.doc

    # ----------------------------------------------------------- actions
    def _action(self, text, slot, shortcut=None, tip=None, menu=None, toolbar=None) -> QAction:
        action = QAction(text, self)
        if shortcut is not None:
            action.setShortcut(QKeySequence(shortcut))
            action.setShortcutContext(Qt.WindowShortcut)
        if tip:
            action.setStatusTip(tip)
            action.setToolTip(f"{tip} ({QKeySequence(shortcut).toString()})" if shortcut else tip)
        action.triggered.connect(lambda *_: self.guard(slot))
        if menu is not None:
            menu.addAction(action)
        if toolbar is not None:
            toolbar.addAction(action)
        self.addAction(action)
        return action

    def _build_actions(self) -> None:
        bar = self.menuBar()
        self.files.build_menu(bar.addMenu("&File"), self._action)

        edit = bar.addMenu("&Edit")
        # The stack's own actions keep their text and enabled state; their
        # trigger goes through cmd.undo / cmd.redo, which survive a refusal.
        self.undo_action = self.stack.createUndoAction(self, "&Undo")
        self.undo_action.setShortcuts([QKeySequence(k) for k in UNDO_KEYS])
        self.redo_action = self.stack.createRedoAction(self, "&Redo")
        self.redo_action.setShortcuts([QKeySequence(k) for k in REDO_KEYS])
        for a, slot in ((self.undo_action, self.undo), (self.redo_action, self.redo)):
            a.triggered.disconnect()
            a.triggered.connect(lambda *_, slot=slot: self.guard(slot))
            a.setShortcutContext(Qt.WindowShortcut)
            edit.addAction(a)
            self.addAction(a)
        edit.addSeparator()
        self.delete_action = self._action("&Delete", self.editor.delete_selection, QKeySequence.Delete,
                                          "Delete the selection and what depends on it", edit)
        self.delete_action.setShortcuts([QKeySequence(QKeySequence.Delete), QKeySequence("Backspace")])
        self.fix_parity_action = self._action("Fix &Parity", self.editor.fix_parity, "Ctrl+P",
                                              "Make every patch's total even with the fewest changes", edit)
        edit.addSeparator()
        more = self._action("Add an &Edge", lambda: self.editor.step_selected_count(1), "+",
                            "One more edge on the selected side (also Ctrl+wheel)", edit)
        more.setShortcuts([QKeySequence(k) for k in ("+", "Shift++", "=")])
        self._action("Remove an E&dge", lambda: self.editor.step_selected_count(-1), "-",
                     "One edge less on the selected side (also Ctrl+wheel)", edit)
        edit.addSeparator()
        self._action("Select &Strip", self.editor.select_strip, "L",
                     "Select the quad strip through the selected side (also Ctrl+click a side)", edit)
        self._action("Erase &Open Sides", self.editor.erase_open_sides, None,
                     "Delete every side that bounds no patch", edit)
        self._action("Edge &Length…", self.edit_edge_length, None,
                     "The network's density: the edge length every side's count aims at", edit)
        self._action("Cancel", self.editor.cancel, "Esc", None, None)

        tools = self.addToolBar("Tools")
        tools.setObjectName("toolsBar")
        self.tool_actions = {}  # tool object -> its action
        group = QActionGroup(self)
        group.setExclusive(True)
        tools_menu = bar.addMenu("&Tools")
        for name, tool in self.editor.tools.items():
            action = self._action(tool.label, lambda n=name: self.editor.set_tool(n), tool.shortcut,
                                  tool.hint.split(";")[0], tools_menu, tools)
            action.setCheckable(True)
            group.addAction(action)
            self.tool_actions[tool] = action
        tools_menu.addSeparator()
        self.auto_patches_action = self._action(
            "Patches from Closed &Strokes", self._set_auto_patches, None,
            "A sketch stroke that closes a loop of 2 to 6 sides makes a patch in it", tools_menu)
        self.auto_patches_action.setCheckable(True)
        self.auto_patches_action.setChecked(True)
        tools.addSeparator()
        tools.addAction(self.undo_action)
        tools.addAction(self.redo_action)
        tools.addAction(self.delete_action)
        tools.addAction(self.fix_parity_action)
        view = bar.addMenu("&View")
        self.navigation.build_menu(view, self._action)
        self.navigation.selection_points = self.selection_points
        tools.addAction(self.navigation.frame_all_action)
        self.symmetry = SymmetryControl(self, view, tools, tools_menu)

    def guard(self, slot) -> None:
        """Run an action's slot; a failure becomes a message, not a crash."""
        try:
            slot()
        except Exception as error:
            self.report_error(error)

    # ------------------------------------------------------- editor state
    def _on_editor(self, what: str, detail) -> None:
        """Editor state listener: show what changed."""
        if what == "selection":
            self.inspector.show_selection(self.doc, self.editor.selection)
            self.scene.show_selection(detail, self.editor.selection)
            self.viewport.render()
        elif what == "pending":
            self.scene.show_corners()
            self.viewport.render()
        elif what == "stroke":
            if self.doc is not None:
                self.scene.show_stroke()
                self.viewport.render()
        elif what == "tool":
            self.tool_actions[self.editor.tool].setChecked(True)
        elif what == "message":
            self.statusBar().showMessage(*detail)
        elif what == "error":
            self.report_error(detail)
        self._update_hint()

    def _update_hint(self) -> None:
        """The status bar's prompt for what to do next, true to the tool's state."""
        self.hint_label.setText(NO_SURFACE_HINT if self.doc is None else self.editor.tool.prompt(self.editor))

    def selection_points(self) -> np.ndarray | None:
        """Points of the selected corner, side or patch (all corners if nothing is selected)."""
        if self.doc is None:
            return None
        net, selection = self.doc.network, self.editor.selection
        if selection is None or not self.doc.exists(selection):
            return np.array([c.position for c in net.corners.values()]).reshape(-1, 3)
        kind, key = selection
        if kind == "corner":
            return net.corner(key).position[None]
        if kind == "side":
            return net.side(key).curve
        if kind == "strip":
            return np.vstack([net.side(s).curve for s in net.strip(key)])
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
        self.editor.set_document(doc)
        self.scene.highlighted_side = None
        self.stack.clear()
        if doc is not None:
            self.viewport.set_surface(doc.surface, mesh)
            self._unsubscribe = doc.network.subscribe(self._on_change)
            doc.network.auto_patches = self.auto_patches_action.isChecked()
            self.scene.show_all()
            self._update_status()
            self.viewport.render()
            self.navigation.surface_opened(doc.surface)
            self.navigation.home(doc.network)
            loops = doc.surface.n_boundary_loops
            if loops:
                self.statusBar().showMessage(
                    f"This surface has {plural(loops, 'open boundary', 'open boundaries')} (holes or rims): "
                    "keep patches off them.", 10000)
        self._show_empty_state()
        self.symmetry.sync()
        self.inspector.show_selection(doc, None)
        self._update_hint()
        self.update_title()

    def _show_empty_state(self) -> None:
        """With no surface, the viewport itself says how to open one (in ASCII: VTK's font has no arrows)."""
        self.viewport.set_message(None if self.doc is not None else
                                  "Open a surface to start:\nFile > Open Surface (Ctrl+O),\n"
                                  "or drop a mesh file here.")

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
            self.guard(lambda: self.files.open_path(files[0]))

    def _restore_window(self) -> None:
        """Size, position, maximised state and dock layout as the artist last left them."""
        geometry = self.settings.value("window/geometry")
        if geometry is not None:
            self.restoreGeometry(geometry)
        state = self.settings.value("window/state")
        if state is not None:
            self.restoreState(state)

    def showEvent(self, event) -> None:  # noqa: N802 - Qt API
        super().showEvent(event)
        # A message given before the window was first shown (a surface opened at start-up) left the
        # status bar's own widgets visible under it: giving it again now hides them as it should.
        message = self.statusBar().currentMessage()
        if message and not event.spontaneous():
            self.statusBar().clearMessage()  # the same text again would be ignored
            self.statusBar().showMessage(message, 10000)

    def closeEvent(self, event) -> None:  # noqa: N802 - Qt API
        if not self.files.maybe_keep_changes():
            event.ignore()
            return
        self.settings.setValue("window/geometry", self.saveGeometry())
        self.settings.setValue("window/state", self.saveState())
        self.files.autosaver.remove()
        if self._unsubscribe is not None:
            self._unsubscribe()
            self._unsubscribe = None
        self.plotter.close()
        event.accept()

    # ---------------------------------------------------------- errors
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
        if not self.stack.canUndo():
            return
        error = cmd.undo(self.stack)
        if error is not None:
            self.statusBar().showMessage(f"Cannot undo “{text}”: {error}. Undo stops here.", 15000)
        else:
            # (Also replaces what the edit said of itself, which the undo made untrue.)
            self.statusBar().showMessage(f"Undid “{text}”", 3000)

    def redo(self) -> None:
        """Redo the next edit; if the model refuses, say why and change nothing."""
        text = self.stack.redoText()
        if not self.stack.canRedo():
            return
        error = cmd.redo(self.stack)
        if error is not None:
            self.statusBar().showMessage(f"Cannot redo “{text}”: {error}", 12000)
        else:
            self.statusBar().showMessage(f"Redid “{text}”", 3000)

    def _after_stack_change(self) -> None:
        if not shiboken6.isValid(self.stack):
            return
        # Undo/redo can remove or re-create the selected element, or turn symmetry on or off.
        self.editor.prune()
        self.symmetry.sync()
        self.update_title()

    # ----------------------------------------------------------- drawing
    def _on_change(self, change: NetworkChange) -> None:
        """Model listener: redraw exactly what changed."""
        try:
            self._apply_change(change)
        except Exception as error:
            self.report_error(error)

    def _apply_change(self, change: NetworkChange) -> None:
        self.scene.show_change(change)
        self._update_status()
        self.inspector.refresh()
        self.viewport.render()

    def _set_auto_patches(self) -> None:
        """Tools ▸ Patches from Closed Strokes: the model's setting, for this and every later document."""
        if self.doc is not None:
            self.doc.network.auto_patches = self.auto_patches_action.isChecked()

    def edit_edge_length(self) -> None:
        """Edit ▸ Edge Length: the inspector's density field, focused (it shows with nothing selected)."""
        if self.doc is None:
            return
        self.editor.select(None)
        self.inspector.focus_edge_length()

    def highlight_side(self, side_id: int | None) -> None:
        """Show which side a count field stands for (the inspector calls this on hover and focus)."""
        if self.scene.highlight_side(side_id):
            self.viewport.render()

    def _update_status(self) -> None:
        if self.doc is None:
            self.figures_label.setText("")
            return
        self.figures_label.setText(self.doc.figures().text())

    def update_title(self) -> None:
        if not shiboken6.isValid(self.stack):  # signals still arriving while Qt tears down
            return
        if self.doc is None:
            self.setWindowTitle("quadfill")
            return
        name = (self.doc.session_path.name if self.doc.session_path is not None
                else (self.doc.surface.path.name if self.doc.surface.path is not None else "untitled"))
        self.setWindowTitle(f"{name}[*] — quadfill")
        self.setWindowModified(not self.stack.isClean())
