"""What the editor is doing, with no Qt in it: the document, the active tool, the selection,
and the corners a tool has collected.

Tools (:mod:`app.tools`) read and change it; the window subscribes and
shows each change (status bar, viewport, inspector). Tests drive it, its
tools and their commands without a window.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from . import commands as cmd
from .document import Document, plural
from .tools import TOOLS, Tool
from .tools.sketch import Stroke

__all__ = ["EditorState", "Listener"]

#: A selection's kind -> the keyword of :class:`~app.commands.DeleteItems` that takes it.
_DELETE_KEYWORD = {"corner": "corners", "side": "sides", "patch": "patches", "strip": "sides"}

#: Called as ``listener(what, detail)``: ``what`` is "tool", "selection" (detail: the previous
#: selection), "pending", "stroke" (the sketch tool's stroke in progress changed), "message"
#: (detail: the text and how many ms to show it) or "error" (detail: the exception).
Listener = Callable[[str, object], None]


def _planned_on(net) -> tuple:
    """What a stroke's plan depends on besides its points: the network (compared by identity), its
    version and the settings a stroke reads (symmetry, automatic patches, the target edge length its
    snap and spacing come from)."""
    return (net, net.graph.version, net.symmetry, net.auto_patches, net.target_edge_length)


class EditorState:
    """The editor's state and the tools' one way to act.

    Parameters
    ----------
    run : callable(command) -> command or None
        Executes an undoable command and pushes it (the window's, which
        shows a refusal and returns None).

    Attributes
    ----------
    sides_crossed : callable(path) -> list of side ids
        The sides a screen path (display positions, (k, 2)) crosses where
        they are seen; the window's viewport answers it (no window: none).
    """

    def __init__(self, run: Callable) -> None:
        self.run = run
        self.sides_crossed: Callable = lambda path: []
        self.stroke: Stroke | None = None
        self.doc: Document | None = None
        self.tools: dict[str, Tool] = {name: tool() for name, tool in TOOLS.items()}
        self.tool: Tool = next(iter(self.tools.values()))  # the first in the toolbar
        self.selection: tuple | None = None  # (kind, model id)
        self.pending: tuple[int, ...] = ()  # corners the tool has collected, in order
        self._listeners: list[Listener] = []
        #: The last stroke planned for the preview: (what it was planned on, points, plan), for the release.
        self._last_plan: tuple | None = None

    def subscribe(self, listener: Listener) -> Callable[[], None]:
        """Call ``listener`` on every change; returns the function that stops it."""
        self._listeners.append(listener)
        return lambda: self._listeners.remove(listener)

    def _tell(self, what: str, detail=None) -> None:
        for listener in list(self._listeners):
            listener(what, detail)

    def set_document(self, doc: Document | None) -> None:
        """Start on a new document: nothing selected or collected (the caller redraws)."""
        self.doc, self.selection, self.pending = doc, None, ()
        self._last_plan = None

    def set_tool(self, name: str) -> None:
        """Switch the active tool by its name in :data:`app.tools.TOOLS`; the old one is cancelled."""
        if name not in self.tools:
            raise ValueError(f"unknown tool {name!r}; the tools are {', '.join(self.tools)}")
        self.tool.cancel(self)
        self.tool = self.tools[name]
        self._tell("tool")

    def cancel(self) -> None:
        """Esc: the active tool drops what it has collected."""
        self.tool.cancel(self)

    def select(self, selection: tuple | None) -> None:
        """Select ``(kind, model id)`` or nothing."""
        old, self.selection = self.selection, selection
        self._tell("selection", old)

    def set_pending(self, corners) -> None:
        """The corners the active tool has collected so far."""
        corners = tuple(corners)
        if corners != self.pending:
            self.pending = corners
            self._tell("pending")

    def plan_stroke(self, points) -> tuple[np.ndarray, tuple]:
        """What :meth:`~quadcore.network.PatchNetwork.add_stroke` would do with a stroke through
        ``points`` now: where its corners go, (k, 3), and how its start and end meet the network
        (``StrokePlan.end_snaps``); no corners and open ends for a stroke it would refuse."""
        nothing = (np.empty((0, 3)), (("open", None), ("open", None)))
        if self.doc is None or len(points) < 2:
            return nothing
        try:
            plan = self.doc.network.plan_stroke(points)
        except cmd.NetworkError:
            return nothing
        # The release plans the same points on the same network again, a few ms: it takes this one instead.
        self._last_plan = (_planned_on(self.doc.network), np.array(points, dtype=float).reshape(-1, 3), plan)
        return plan.corner_points, plan.end_snaps

    def _planned(self, points):
        """The preview's plan of a stroke through exactly these points, if it was made on the network as it
        is (same version, same settings), else None."""
        if self._last_plan is None or self.doc is None:
            return None
        on, planned_points, plan = self._last_plan
        points = np.asarray(points, dtype=float).reshape(-1, 3)
        if on != _planned_on(self.doc.network) or points.shape != planned_points.shape \
                or not np.array_equal(points, planned_points):
            return None
        return plan

    def set_stroke(self, stroke: Stroke | None) -> None:
        """The sketch tool's stroke in progress (None: none)."""
        self.stroke = stroke
        self._tell("stroke")

    def message(self, text: str, ms: int = 3000) -> None:
        """A short note for the artist (a missed click, a refused step), shown for ``ms``."""
        self._tell("message", (text, ms))

    def report(self, error: Exception) -> None:
        """An edit the model refused, or a failure: the window says so."""
        self._tell("error", error)

    def selected(self, kind: str) -> int | None:
        """The selected element's model id if it is a ``kind`` and exists, else None
        (a strip is known by the side it was selected through)."""
        if self.doc is not None and self.selection is not None and self.selection[0] == kind \
                and self.doc.exists(self.selection):
            return self.selection[1]
        return None

    def prune(self) -> None:
        """After an undo or redo: forget a selection or collected corners that are gone."""
        if self.doc is None:
            return
        if self.selection is not None and not self.doc.exists(self.selection):
            self.select(None)
        self.set_pending(c for c in self.pending if c in self.doc.network.corners)

    def select_strip(self, side_id: int | None = None) -> None:
        """Select the quad strip through ``side_id`` (by default the selected side's, or the
        selected strip's again)."""
        if self.doc is None:
            return
        if side_id is None:
            side_id = self.selected("side")
            if side_id is None:
                side_id = self.selected("strip")
        if side_id is None:
            self.message("Select a side first: its strip is the sides across the rectangles in a row", 4000)
            return
        self.select(("strip", side_id))
        n = len(self.strip_sides())
        self.message(f"Strip of {n} side{'s' if n != 1 else ''}: +/− step them all", 4000)

    def strip_sides(self) -> list[int]:
        """The sides of the selected strip (none if no strip is selected)."""
        side = self.selected("strip")
        return [] if side is None else list(self.doc.network.strip(side))

    # ------------------------------------------------------------- edits
    def set_count(self, side_id: int, count: int) -> None:
        """Set a side's count (a spinbox step; steps of one side merge into one undo entry)."""
        if self.doc is not None:
            self.run(cmd.SetCount(self.doc, side_id, count))

    def step_selected_count(self, step: int) -> None:
        """Add (+1) or remove (-1) an edge on the selected side, or on every side of the selected
        strip: one undoable step each time."""
        strip = self.selected("strip")
        if strip is not None:
            self.run(cmd.StepStrip(self.doc, strip, step))
            return
        side = self.selected("side")
        if side is None:
            self.message("Select a side first: +/− and Ctrl+wheel step its edge count", 4000)
            return
        count = self.doc.network.side(side).count + step
        if count < 1:
            self.message("A side needs at least 1 edge")
            return
        self.run(cmd.SetCount(self.doc, side, count, merge=False))

    def set_fill(self, patch_id: int, fill, text: str = "Change pattern") -> None:
        """Choose how a patch is filled (a :class:`quadcore.FillChoice`); ``text`` names the undo entry."""
        if self.doc is not None:
            self.run(cmd.SetFill(self.doc, patch_id, fill, text))

    def fix_parity(self) -> None:
        """Apply the model's minimal parity fix as one undoable step."""
        if self.doc is None:
            return
        if not self.doc.network.odd_patches():
            self.message("Every patch already has an even total")
            return
        command = self.run(cmd.FixParity(self.doc))
        if command is not None:
            self.message(f"Fixed parity: changed {len(command.new)} side(s) by one", 4000)

    def delete_selection(self) -> None:
        """Delete the selection with everything that depends on it."""
        if self.doc is None or self.selection is None:
            return
        kind, key = self.selection
        keys = self.strip_sides() if kind == "strip" else [key]
        command = cmd.DeleteItems(self.doc, **{_DELETE_KEYWORD[kind]: keys})
        self.select(None)
        self.run(command)

    def add_stroke(self, *pieces) -> None:
        """A finished sketch stroke becomes sides, corners and patches: one undoable step.

        Each piece (an (n, 3) array) is drawn as a stroke of its own, in order: the sketch
        tool breaks a drag where the pointer left the surface.
        """
        if self.doc is None or not pieces:
            return
        command = self.run(cmd.AddStrokes(self.doc, pieces, first_plan=self._planned(pieces[0])))
        self._last_plan = None
        if command is None:
            return
        if command.refused:
            self.message(f"{plural(len(command.refused), 'piece')} of the stroke not drawn: "
                         f"{command.refused[0]}", 6000)
            return
        made = len(command.change.patches_added)
        loops = self.doc.network.unfilled_loops()
        if loops:
            self.message(f"{plural(len(loops), 'closed loop')} of 7 or more sides not filled: a patch has at "
                         "most 6 sides, so split it with another stroke", 6000)
        elif made:
            self.message(f"Stroke: {plural(made, 'patch', 'patches')} made", 3000)

    def begin_bend(self, side_id: int) -> dict:
        """A live bend of a side starts: what the side and its patches are now, for
        :meth:`bend_side` (the undo) or :meth:`cancel_bend`."""
        return cmd.bend_records(self.doc.network, side_id)

    def bend_live(self, side_id: int, points) -> None:
        """Re-draw a side through ``points`` now, its patches following, without an undo step (the
        pointer moving in a bend); :meth:`bend_side` on release makes it one."""
        try:
            self.doc.network.set_side_curve(side_id, points)
        except cmd.NetworkError as error:
            self.report(error)

    def bend_side(self, side_id: int, points, before: dict | None = None) -> None:
        """Re-draw a side through ``points`` between its corners (a bend): one undoable step.
        ``before``: :meth:`begin_bend`'s records if it was bent live since (a refused bend puts
        them back)."""
        if self.doc is None:
            return
        if self.run(cmd.SetSideCurve(self.doc, side_id, points, before=before)) is not None:
            self.select(("side", side_id))
        elif before is not None:
            self.cancel_bend(before)

    def cancel_bend(self, before: dict) -> None:
        """Esc in a live bend: the side and its patches back as :meth:`begin_bend` found them."""
        cmd.put_back_bend(self.doc.network, before)

    def erase_sides(self, sides, text: str = "Erase") -> None:
        """Delete these sides, with the patches on them and the corners they leave with no side; a
        corner they leave with two sides running on through it goes, the two joined into one (the
        side a stroke split is whole again): one undoable step."""
        if self.doc is None:
            return
        net = self.doc.network
        sides = {s for s in sides if s in net.sides}
        if net.symmetry is not None:  # the model removes each side with its mirror: their corners go too
            sides |= {m for s in sides if (m := net.side_mirror(s)) is not None}
        if not sides:
            self.message("Nothing to erase: drag across sides to erase them")
            return
        command = self.run(cmd.EraseSides(self.doc, sides, text=text))
        self.prune()
        if command is not None:
            self.message("Erased " + erased_summary(command.change), 3000)

    def erase_open_sides(self) -> None:
        """Delete every side that bounds no patch (and the corners left with none): one step."""
        if self.doc is None:
            return
        net = self.doc.network
        open_sides = [s for s in net.sides if not net.side_patches(s)]
        if not open_sides:
            self.message("Every side bounds a patch: nothing to erase")
            return
        self.erase_sides(open_sides, "Erase open sides")

    def set_target_edge_length(self, length: float) -> None:
        """The network's density: every side's count from a new target edge length (one step;
        steps in a row merge)."""
        if self.doc is None or float(length) == self.doc.network.target_edge_length:
            return
        command = self.run(cmd.SetTargetEdgeLength(self.doc, length))
        if command is not None and self.doc.network.sides and not command.change.sides_changed:
            self.message("Edge length set; no count changed: every side's count was set by hand "
                         "(new sides take the new length)", 6000)


def erased_summary(change) -> str:
    """What an erase took away, as the artist sees it: "3 sides, 1 patch".

    A join (a corner the erase left on a straight run) removes two sides
    and adds the one they make, and may fill the loop again: those are no
    sides or patches gone.
    """
    sides = len(change.sides_removed) - 2 * len(change.sides_added)
    patches = len(change.patches_removed) - len(change.patches_added)
    erased = [plural(max(sides, 0), "side")]
    if patches > 0:
        erased.append(plural(patches, "patch", "patches"))
    return ", ".join(erased)
