"""The sketch tool: draw strokes on the surface; crossings become corners, closed loops patches.

A left-drag that starts on the surface draws a stroke (a drag that starts
off it orbits, as in the other tools). Its samples are the surface points
under the pointer, each an exact ray pick (:meth:`app.viewport.Viewport.pick`).
Where the pointer leaves the surface (over a silhouette, a gap between two
parts) the stroke breaks: each stretch drawn on the surface is a stroke of
its own, since no curve on the surface joins what is on both sides of the
gap, and all of them are one undo step. The stroke snaps as it is drawn: an end over a corner or a
side (within the viewport's pick tolerance, the same pixels that pick them)
is put on it. The model plans the stroke on every move
(:meth:`~quadcore.network.PatchNetwork.plan_stroke`): markers show where its
corners will be, and where an end snaps by the model's own distance when that
is more pixels, so what the preview shows is what the release makes. On release
the whole stroke is one undoable :class:`~app.commands.AddStrokes`; Esc
drops it.

Shift+drag erases instead: the stroke is drawn in the erase colour, the
sides it crosses are marked as it goes, and on release they are deleted
(with the patches on them) in one undoable step.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..viewport import PICK_TOLERANCE_PX
from .base import Tool

__all__ = ["SketchTool", "Stroke"]

#: Pointer moves closer than this (display pixels) to the last sample add no sample.
MIN_SAMPLE_SPACING_PX = 3.0
#: How near (display pixels) the pointer must come back to the stroke's start to close it:
#: the tolerance that picks corners and sides, so every snap is as near.
SNAP_PX = PICK_TOLERANCE_PX


@dataclass(frozen=True)
class Stroke:
    """What the sketch tool shows while a stroke is drawn.

    Attributes
    ----------
    pieces : tuple of numpy.ndarray (n, 3)
        Its samples on the surface so far (with its ends snapped), one array
        for each stretch the pointer stayed on the surface.
    erasing : bool
        An erase stroke: the sides it crosses are deleted on release.
    snap : numpy.ndarray (3,) or None
        Where its end joins the network now (a corner, a point on a side,
        its own start), if anywhere.
    doomed : frozenset of int
        The sides an erase stroke has crossed so far.
    corners : numpy.ndarray (k, 3)
        Where the model will put the stroke's corners (its crossings with
        sides and itself, its ends), as planned for the network now.
    """

    pieces: tuple
    erasing: bool = False
    snap: np.ndarray | None = None
    doomed: frozenset = field(default_factory=frozenset)
    corners: np.ndarray = field(default_factory=lambda: np.empty((0, 3)))


class SketchTool(Tool):
    """Strokes drawn on the surface become sides (see module notes)."""

    name, label, shortcut = "sketch", "Sketch", "Q"
    hint = ("Drag on the surface to draw a side: crossings become corners, closed loops of 2 to 6 sides "
            "patches; Shift+drag across sides erases them; Esc cancels a stroke.")

    def __init__(self) -> None:
        self._reset()

    def _reset(self) -> None:
        self.drawing = False
        self.erasing = False
        self.samples: list[list[np.ndarray]] = []  # surface points in drawing order, one list a piece
        self.broken = True  # the pointer is off the surface: the next sample starts a piece
        self.screen: list[tuple[float, float]] = []  # where the pointer was, for the erase test
        self.start_snap: np.ndarray | None = None
        self.end_snap: np.ndarray | None = None
        self.doomed: set[int] = set()  # sides an erase stroke crossed
        self.planned: dict[int, tuple] = {}  # piece index -> the model's plan of it (corners, end snaps)

    def prompt(self, editor) -> str:
        if not self.drawing:
            return self.hint
        if self.erasing:
            return f"Erasing: {len(self.doomed)} side(s) crossed; release to erase them, Esc cancels."
        return "Drawing: release to make the sides, Esc cancels."

    # -------------------------------------------------------------- drag
    def press(self, editor, pick, mods: frozenset = frozenset()) -> bool:
        if pick.point is None and pick.anchor is None:
            return False  # off the surface: the drag orbits
        self._reset()
        self.drawing = True
        self.erasing = "Shift" in mods
        if self.erasing:
            self._erase_sample(editor, pick)
        else:
            self.start_snap = self._snap(editor, pick)
            self._add_sample(self.start_snap if self.start_snap is not None else pick.point)
            if pick.screen is not None:
                self.screen.append(pick.screen)
        self._show(editor)
        return True

    def move(self, editor, pick) -> None:
        if not self.drawing:
            return  # cancelled with Esc while the button is still down
        if self.erasing:
            self._erase_sample(editor, pick)
        else:
            self._draw_sample(editor, pick)
        self._show(editor)

    def release(self, editor, pick) -> None:
        if not self.drawing:
            return
        self.move(editor, pick)
        erasing, doomed = self.erasing, set(self.doomed)
        pieces = [piece for piece in self.pieces() if len(piece) >= 2 and _length(piece) > 0.0]
        self._reset()
        editor.set_stroke(None)
        if erasing:
            editor.erase_sides(doomed)
        elif not pieces:
            editor.message("Drag further to draw a side")
        else:
            editor.add_stroke(*pieces)

    def cancel(self, editor) -> None:
        if self.drawing:
            self._reset()
            editor.set_stroke(None)
            editor.message("Stroke cancelled")

    # ----------------------------------------------------------- samples
    def pieces(self) -> list[np.ndarray]:
        """The stroke so far, a (n, 3) array for each stretch on the surface, its end snapped
        where the marker shows."""
        pieces = [list(piece) for piece in self.samples]
        if self.end_snap is not None and pieces:
            last = pieces[-1]
            if len(last) >= 2:
                last[-1] = self.end_snap
            else:
                last.append(self.end_snap)
        return [np.array(piece, dtype=float).reshape(-1, 3) for piece in pieces]

    def _add_sample(self, point) -> None:
        if self.broken or not self.samples:
            self.samples.append([])
            self.broken = False
        self.samples[-1].append(np.asarray(point, dtype=float))

    def _far_enough(self, pick) -> bool:
        if pick.screen is None or not self.screen:
            return True
        return float(np.hypot(*np.subtract(pick.screen, self.screen[-1]))) >= MIN_SAMPLE_SPACING_PX

    def _draw_sample(self, editor, pick) -> None:
        if not self._far_enough(pick):
            return
        self.end_snap = self._snap(editor, pick)
        if self.end_snap is None:
            self.end_snap = self._own_start(pick)
        point = pick.point if pick.point is not None else pick.anchor
        if point is None:
            self.broken = True  # off the surface: the stroke goes on as a new piece where the pointer comes back
            return
        self._add_sample(point)
        if pick.screen is not None:
            self.screen.append(pick.screen)

    @staticmethod
    def _snap(editor, pick) -> np.ndarray | None:
        """Where an end here is put: on the corner or side under the pointer (the pick's pixels).
        The model snaps farther than that when zoomed in; its plan shows where (see _show)."""
        if pick.anchor is not None:
            return np.asarray(pick.anchor, dtype=float)
        return None

    def _own_start(self, pick) -> np.ndarray | None:
        """The stroke's first point if the pointer is back over it (a closed loop), else None."""
        if len(self.screen) < 3 or pick.screen is None:
            return None
        first = np.asarray(self.screen[0])
        # Only once the stroke has gone away from its start, or every stroke would close at once.
        away = max(float(np.hypot(*(np.asarray(p) - first))) for p in self.screen)
        close = float(np.hypot(*(np.asarray(pick.screen) - first)))
        if away > 4 * SNAP_PX and close <= SNAP_PX:
            return self.samples[0][0]
        return None

    def _erase_sample(self, editor, pick) -> None:
        # Off the surface too: an erase stroke is a screen path.
        if pick.screen is None or not self._far_enough(pick):
            return
        if self.screen:
            self.doomed.update(editor.sides_crossed(np.array([self.screen[-1], pick.screen])))
        self.screen.append(pick.screen)
        if pick.point is not None:
            self._add_sample(pick.point)
        else:
            self.broken = True

    def _show(self, editor) -> None:
        just_started = len(self.samples) == 1 and len(self.samples[0]) <= 1
        snap = None if self.erasing else (self.end_snap if self.end_snap is not None else
                                          self.start_snap if just_started else None)
        pieces = self.pieces()
        corners = np.empty((0, 3))
        if not self.erasing and pieces:
            corners, end_snaps = self._plan(editor, pieces)
            if snap is None and end_snaps[1][0] != "open" and len(corners):
                snap = corners[-1]  # the model's own snap reaches farther than the pick's pixels
        editor.set_stroke(Stroke(tuple(pieces), self.erasing, snap, frozenset(self.doomed), corners))

    def _plan(self, editor, pieces) -> tuple[np.ndarray, tuple]:
        """Where the model will put the corners of every piece, planned on the network as it is
        (a few ms a plan: only the piece being drawn is planned again), and how the last piece's
        ends meet the network."""
        for i, piece in enumerate(pieces):
            if i == len(pieces) - 1 or i not in self.planned:
                self.planned[i] = editor.plan_stroke(piece)
        corners = np.vstack([self.planned[i][0] for i in range(len(pieces))])
        return corners, self.planned[len(pieces) - 1][1]


def _length(points: np.ndarray) -> float:
    return float(np.linalg.norm(np.diff(points, axis=0), axis=1).sum())
