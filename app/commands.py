"""Undoable edits of the network, as ``QUndoCommand`` objects.

Every change the editor makes to the model goes through one of these, so
Ctrl+Z / Ctrl+Shift+Z undo and redo all of them.

Three rules make them safe:

* **Execute first, then push.** Qt calls ``redo()`` from C++ when a command
  is pushed, and a Python exception raised there is printed and swallowed,
  leaving the stack out of step with the model. So :func:`run` calls the
  command's :meth:`NetworkCommand.execute` itself, where a
  :class:`~quadcore.network.NetworkError` reaches the caller (the window
  shows it in the status bar) with the model rolled back, and only a
  command that succeeded is pushed; its first ``redo()`` is then a no-op.
* **Model ids and records.** The network never gives an id to another
  element and puts removed elements back under their ids
  (:meth:`~quadcore.network.PatchNetwork.restore`), so commands hold model
  ids: undoing a removal restores the records taken before it, and redoing
  an addition restores the records of what it added.
* **A refused undo changes nothing.** A restore is checked like a new
  element and may be refused; it then changes nothing, and the command
  keeps the error. :func:`undo` and :func:`redo` put the stack back where it
  was and return the error, so the stack never runs out of step with the
  model.
"""

from __future__ import annotations

from typing import Iterable, Sequence

import numpy as np
from PySide6.QtGui import QUndoCommand, QUndoStack
from quadcore import FillChoice
from quadcore.network import NetworkError
from quadcore.network.strokes import STRAIGHT_THROUGH_DEGREES

from .document import Document

__all__ = [
    "NetworkCommand",
    "AddCorner",
    "MoveCorner",
    "SetCount",
    "SetFill",
    "FixParity",
    "MakePatch",
    "DeleteItems",
    "Rewrite",
    "AddStroke",
    "AddStrokes",
    "SetSideCurve",
    "EraseSides",
    "bend_records",
    "put_back_bend",
    "StepStrip",
    "SetTargetEdgeLength",
    "run",
    "undo",
    "redo",
    "NetworkError",
]


def run(stack: QUndoStack, command: "NetworkCommand") -> "NetworkCommand":
    """Execute ``command`` now and, if it succeeds, push it onto ``stack``.

    Raises
    ------
    quadcore.network.NetworkError
        If the edit is invalid; the model is unchanged and nothing is pushed.
    """
    command.execute()
    stack.push(command)
    return command


def undo(stack: QUndoStack) -> NetworkError | None:
    """Undo the stack's last command; if the model refuses, nothing changes.

    Returns
    -------
    NetworkError or None
        Why the undo was refused (the stack and the model are as before).
    """
    if not stack.canUndo():
        return None
    command = stack.command(stack.index() - 1)
    stack.undo()
    error = getattr(command, "failure", None)
    if error is not None:
        command.failure = None
        command._skip_redo = True  # the model never left the done state
        stack.redo()
    return error


def redo(stack: QUndoStack) -> NetworkError | None:
    """Redo the stack's next command; if the model refuses, nothing changes (see :func:`undo`)."""
    if not stack.canRedo():
        return None
    command = stack.command(stack.index())
    stack.redo()
    error = getattr(command, "failure", None)
    if error is not None:
        command.failure = None
        command._skip_undo = True
        stack.undo()
    return error


def _remove(net, records: dict) -> None:
    """Remove the recorded elements: patches, then sides, then corners.

    One already gone is skipped: with symmetry on, records list each
    element's mirror, which removing the element removed with it.
    """
    for record in records["patches"]:
        if record["id"] in net.patches:
            net.remove_patch(record["id"])
    for record in records["sides"]:
        if record["id"] in net.sides:
            net.remove_side(record["id"])
    for record in records["corners"]:
        if record["id"] in net.corners:
            net.remove_corner(record["id"])


class NetworkCommand(QUndoCommand):
    """Base of all network edits.

    Subclasses implement :meth:`_do` and :meth:`_undo`; :meth:`execute`
    performs the first ``_do`` (raising on error), after which Qt's first
    ``redo()`` call is skipped.
    """

    def __init__(self, doc: Document, text: str) -> None:
        super().__init__(text)
        self.doc = doc
        self._skip_redo = False
        self._skip_undo = False
        #: Set when the model refused a later undo or redo (see :func:`undo`).
        self.failure: NetworkError | None = None

    @property
    def net(self):
        return self.doc.network

    def execute(self) -> None:
        """Apply the edit for the first time (may raise)."""
        with self.net.batch():
            self._do(first=True)
        self._skip_redo = True

    def redo(self) -> None:  # noqa: D102 - Qt API
        if self._skip_redo:
            self._skip_redo = False
            return
        try:
            with self.net.batch():
                self._do(first=False)
        except NetworkError as error:  # the model is as it was; see undo()
            self.failure = error

    def undo(self) -> None:  # noqa: D102 - Qt API
        if self._skip_undo:
            self._skip_undo = False
            return
        try:
            with self.net.batch():
                self._undo()
        except NetworkError as error:
            self.failure = error

    def _do(self, first: bool) -> None:
        raise NotImplementedError

    def _undo(self) -> None:
        raise NotImplementedError


class AddCorner(NetworkCommand):
    """Place a corner at a surface point."""

    def __init__(self, doc: Document, point) -> None:
        super().__init__(doc, "Add corner")
        self.point = np.asarray(point, dtype=float).copy()
        self.corner_id: int | None = None
        self._added: dict | None = None

    def _do(self, first: bool) -> None:
        if first:
            self.corner_id = self.net.add_corner(self.point)
            self._added = self.net.records(corners=[self.corner_id])
        else:
            self.net.restore(self._added)

    def _undo(self) -> None:
        self.net.remove_corner(self.corner_id)


class MoveCorner(NetworkCommand):
    """Move a corner along the surface (one command per finished drag).

    Parameters
    ----------
    doc : Document
    corner_id : int
    old, new : array_like (3,)
        Positions before and after. During a drag the window moves the corner
        live without the stack; ``execute`` then only makes sure it is at
        ``new``.
    """

    def __init__(self, doc: Document, corner_id: int, old, new) -> None:
        super().__init__(doc, "Move corner")
        self.corner_id = corner_id
        self.old = np.asarray(old, dtype=float).copy()
        self.new = np.asarray(new, dtype=float).copy()

    def _move(self, point) -> None:
        if not np.array_equal(self.net.corner(self.corner_id).position, point):
            self.net.move_corner(self.corner_id, point)

    def _do(self, first: bool) -> None:
        self._move(self.new)

    def _undo(self) -> None:
        self._move(self.old)


class SetCount(NetworkCommand):
    """Change one side's edge count.

    Consecutive spinbox steps of the same side merge into one undo entry, so
    holding a spinbox arrow is undone in one Ctrl+Z; with ``merge=False``
    (the viewport's +/- keys and Ctrl+wheel) every step is its own entry.
    An entry once undone takes no more steps: after an undo and a redo, the
    next step is an entry of its own.
    """

    MERGE_ID = 1001

    def __init__(self, doc: Document, side_id: int, count: int, merge: bool = True) -> None:
        self.side_id = side_id
        super().__init__(doc, self._describe(int(count)))
        self.old = int(doc.network.side(side_id).count)
        self.new = int(count)
        self.merge = merge
        self._undone_once = False

    def _describe(self, count: int) -> str:
        return f"Side {self.side_id}: {count} edge{'s' if count != 1 else ''}"

    def id(self) -> int:  # noqa: D102 - Qt API
        # -1: never merged (a key press or wheel notch in the viewport is one step each).
        return self.MERGE_ID if self.merge else -1

    def mergeWith(self, other: QUndoCommand) -> bool:  # noqa: N802, D102 - Qt API
        if (not isinstance(other, SetCount) or other.side_id != self.side_id or not other.merge
                or self._undone_once):
            return False
        self.new = other.new
        self.setText(self._describe(self.new))
        if self.new == self.old:
            self.setObsolete(True)
        return True

    def _do(self, first: bool) -> None:
        self.net.set_count(self.side_id, self.new)

    def _undo(self) -> None:
        self.net.set_count(self.side_id, self.old)
        self._undone_once = True


class SetFill(NetworkCommand):
    """Choose how one patch is filled (a :class:`quadcore.FillChoice`: pattern, orientation, controls)."""

    def __init__(self, doc: Document, patch_id: int, fill: FillChoice, text: str = "Change pattern") -> None:
        super().__init__(doc, text)
        self.patch_id = patch_id
        self.old = doc.network.patch(patch_id).fill
        self.new = fill

    def _do(self, first: bool) -> None:
        self.net.set_fill(self.patch_id, self.new)

    def _undo(self) -> None:
        self.net.set_fill(self.patch_id, self.old)


class FixParity(NetworkCommand):
    """Apply the model's minimal parity fix (fewest sides changed by one)."""

    def __init__(self, doc: Document) -> None:
        super().__init__(doc, "Fix parity")
        self.new = doc.network.parity_fix()
        self.old = {s: doc.network.side(s).count for s in self.new}

    def _do(self, first: bool) -> None:
        self.net.set_counts(self.new)

    def _undo(self) -> None:
        self.net.set_counts(self.old)


class MakePatch(NetworkCommand):
    """Make a patch from corners in loop order.

    Missing sides are created, existing ones reused (so neighbouring patches
    share them); items given as points become new corners first. The whole
    thing is one undo entry.

    Parameters
    ----------
    doc : Document
    items : sequence
        Each an existing corner's model id (int) or a surface point (3,).
    """

    def __init__(self, doc: Document, items: Sequence) -> None:
        super().__init__(doc, "Make patch")
        self.items = [int(i) if np.ndim(i) == 0 else np.asarray(i, dtype=float).copy() for i in items]
        self.patch_id: int | None = None
        self._added: dict | None = None  # records of the new corners, sides and the patch
        self._old_counts: dict[int, int] = {}  # reused side -> count before
        self._new_counts: dict[int, int] = {}  # reused side -> count after (made even)

    def _do(self, first: bool) -> None:
        if first:
            self._first()
        else:
            self.net.set_counts(self._new_counts)
            try:
                self.net.restore(self._added)
            except NetworkError:
                self.net.set_counts(self._old_counts)
                raise

    def _first(self) -> None:
        net = self.net
        # What this command creates is told by the ids it leaves behind, not by what add_corner and
        # add_side return: with symmetry on they make mirrors, and a side across the plane is made as
        # two with a corner on the plane between them.
        before = (set(net.corners), set(net.sides))

        def created() -> tuple[list, list]:
            return sorted(set(net.corners) - before[0]), sorted(set(net.sides) - before[1])

        try:
            with net.batch():
                loop = []
                for item in self.items:
                    if np.ndim(item) == 0:
                        loop.append(item)
                    else:
                        loop.append(net.add_corner(item))
                if len(set(loop)) != len(loop):
                    raise NetworkError("a patch's corners must all be different")
                if len(loop) == 2 and not any(net.side(s).source.kind == "drawn"
                                              for s in self.doc.sides_between(*loop)):
                    raise NetworkError("a two-sided patch needs a drawn side between its two corners: the "
                                       "geodesic between them is one curve, not two")
                side_ids = []
                for a, b in zip(loop, loop[1:] + loop[:1]):
                    # The oldest side there that the loop does not use yet (a lens uses both).
                    reusable = [s for s in self.doc.sides_between(a, b) if s not in side_ids]
                    if reusable:
                        if reusable[0] in before[1]:  # not a mirror this command made a moment ago
                            self._old_counts[reusable[0]] = net.side(reusable[0]).count
                        side_ids.append(reusable[0])
                    else:
                        side_ids.append(net.add_side(a, b))
                self.patch_id = net.add_patch(side_ids)
        except Exception:
            # Roll back what this command added, so a refused patch leaves
            # the network exactly as it was.
            corners, sides = created()
            with net.batch():
                _remove(net, {"patches": [], "sides": [{"id": s} for s in sides],
                              "corners": [{"id": c} for c in corners]})
            raise
        corners, sides = created()
        self._new_counts = {s: net.side(s).count for s in self._old_counts}
        self._added = net.records(corners=corners, sides=sides, patches=[self.patch_id])

    def _undo(self) -> None:
        _remove(self.net, self._added)
        self.net.set_counts(self._old_counts)


class DeleteItems(NetworkCommand):
    """Delete corners, sides and patches, with everything that depends on them.

    Deleting a corner deletes its sides; deleting a side deletes the patches
    on it. Undo restores all of it as it was (counts, fills and quads).
    """

    def __init__(self, doc: Document, corners: Iterable[int] = (), sides: Iterable[int] = (),
                 patches: Iterable[int] = (), text: str = "Delete") -> None:
        super().__init__(doc, text)
        net = doc.network
        corners = set(corners)
        sides = set(sides) | {s for c in corners for s in net.corner_sides(c)}
        patches = set(patches) | {p for s in sides for p in net.side_patches(s)}
        self.removed = net.records(corners=sorted(corners), sides=sorted(sides), patches=sorted(patches))

    def _do(self, first: bool) -> None:
        _remove(self.net, self.removed)

    def _undo(self) -> None:
        self.net.restore(self.removed)

    @property
    def empty(self) -> bool:
        """Whether there is nothing to delete."""
        return not any(self.removed.values())


class Rewrite(NetworkCommand):
    """An edit whose outcome the model decides (a stroke, a bend, a strip step): undone by records.

    The records of every element the edit may remove or re-draw are taken
    before it (``sides``, and ``patches``: the subclass names a superset;
    the patches on those sides are added here). After it, the records of
    the same elements that are left and of those it added. Undo removes the
    second lot and restores the first, redo the other way round, so both
    are bit for bit (a side's curve, a patch's quads: nothing is traced or
    meshed again). Sides whose count alone the edit changed need no record:
    their counts (and whether each is a default) go back and forth with the
    model's density record; a patch on such a side that is not recorded is
    meshed again.

    Subclasses implement :meth:`_edit`, which changes the model once and
    returns its :class:`~quadcore.network.NetworkChange` (kept as
    :attr:`change`).
    """

    def __init__(self, doc: Document, text: str, sides: Iterable[int] = (), patches: Iterable[int] = (),
                 corners: Iterable[int] = (), before: dict | None = None) -> None:
        super().__init__(doc, text)
        net = doc.network
        #: Records of those elements taken earlier, when the editor has been changing them live since
        #: (a bend being dragged): the undo goes back to them.
        self._given_before = before
        self._corners = set(corners)
        self._sides = set(sides)
        # Removing a side removes the patches on it: those are recorded too.
        self._patches = set(patches) | {p for s in self._sides for p in net.side_patches(s)}
        self._density = net.density_record()  # every count, whether it is a default, the target length
        self.change = None
        self._before: dict | None = None
        self._after: dict | None = None
        self._density_before: dict | None = None
        self._density_after: dict | None = None

    def _edit(self):
        raise NotImplementedError

    def _swap(self, out: dict, density: dict, back: dict) -> None:
        """Remove the elements of ``out`` that are there, put back ``density`` (the target length
        and the counts of the sides off the records) and restore ``back``; if the model refuses,
        put ``out`` back and raise."""
        net = self.net
        out = {"patches": [r for r in out["patches"] if r["id"] in net.patches],
               "sides": [r for r in out["sides"] if r["id"] in net.sides],
               "corners": [r for r in out["corners"] if r["id"] in net.corners]}
        recounted = {entry[0] for entry in density["counts"]}
        now = _density_of(net.density_record(), recounted)
        _remove(net, out)
        try:
            net.restore_density(density)
            net.restore(back)
        except NetworkError:
            net.restore_density(now)
            net.restore(out)
            raise

    def _do(self, first: bool) -> None:
        net = self.net
        if not first:
            self._swap(self._before, self._density_after, self._after)
            return
        self._before = self._given_before or net.records(corners=sorted(self._corners), sides=sorted(self._sides),
                                                         patches=sorted(self._patches))
        change = self._edit()
        # The records list mirrors too (symmetry on): those are recorded as well.
        ids = {kind: {r["id"] for r in self._before[kind]} for kind in ("corners", "sides", "patches")}
        recorded_corners = self._corners | ids["corners"] | change.corners_added
        recorded_sides = self._sides | ids["sides"] | change.sides_added
        recorded_patches = self._patches | ids["patches"] | change.patches_added
        # Elsewhere the edit may only change counts (an opposite side matched), and so
        # regenerate the patches on those sides.
        recounted = {s for s in change.sides_changed - recorded_sides if s in net.sides}
        regenerated = {p for s in recounted for p in net.side_patches(s)}
        unrecorded = (change.corners_removed - recorded_corners) | \
            ((change.sides_removed | change.sides_changed) - recorded_sides - recounted) | \
            ((change.patches_removed | change.patches_changed) - recorded_patches - regenerated)
        if unrecorded:
            raise RuntimeError(f"{self.text()}: the model changed elements the editor did not record "
                               f"({sorted(unrecorded)}), so this edit cannot be undone")
        self._density_after_all = net.density_record()
        self._density_before = _density_of(self._density, recounted)
        self._density_after = _density_of(self._density_after_all, recounted)
        self._after = net.records(corners=sorted(recorded_corners & set(net.corners)),
                                  sides=sorted(recorded_sides & set(net.sides)),
                                  patches=sorted(recorded_patches & set(net.patches)))
        self.change = change

    def _undo(self) -> None:
        self._swap(self._after, self._density_before, self._before)


def _density_of(record: dict, sides) -> dict:
    """A :meth:`~quadcore.network.PatchNetwork.density_record` narrowed to some sides (its target
    length kept)."""
    return {"target_edge_length": record["target_edge_length"],
            "counts": [entry for entry in record["counts"] if entry[0] in sides]}


class AddStroke(Rewrite):
    """A stroke drawn on the surface (:meth:`~quadcore.network.PatchNetwork.add_stroke`): the
    corners at its crossings and ends, its sides, the sides it split and the patches it closed.

    The model plans the stroke first (:meth:`~quadcore.network.PatchNetwork.plan_stroke`),
    which names what it may remove: those are recorded for the undo.

    Parameters
    ----------
    doc : Document
    points : array_like of shape (n, 3)
        The stroke's samples on the surface, in drawing order.
    plan : StrokePlan or CrossingStroke, optional
        The model's plan of these points made on the network with its
        settings as they are (the sketch tool's preview); planned again if
        the network was edited since.

    Raises
    ------
    quadcore.network.NetworkError
        If the model refuses the stroke (too short, off the surface).
    """

    def __init__(self, doc: Document, points, plan=None) -> None:
        self.points = np.asarray(points, dtype=float).reshape(-1, 3).copy()
        self.plan = plan if plan is not None and plan.version == doc.network.graph.version else \
            doc.network.plan_stroke(self.points)
        super().__init__(doc, "Sketch stroke", self.plan.touched["sides"], self.plan.touched["patches"])

    def _edit(self):
        return self.net.add_stroke(self.plan)


class AddStrokes(NetworkCommand):
    """Strokes drawn in one drag, one after the other (the pieces of a drag the pointer took
    off the surface between): one undo step.

    Each piece is an :class:`AddStroke` planned on the network the pieces
    before it made. A piece the model refuses is left out (its error is in
    :attr:`refused`); if it refuses them all, nothing is changed and the
    first error is raised.

    Parameters
    ----------
    doc : Document
    pieces : sequence of array_like of shape (n, 3)
    first_plan : optional
        The model's plan of the first piece, if made already (see :class:`AddStroke`).
    """

    def __init__(self, doc: Document, pieces, first_plan=None) -> None:
        super().__init__(doc, "Sketch stroke")
        self.pieces = [np.asarray(piece, dtype=float).reshape(-1, 3).copy() for piece in pieces]
        self.strokes: list[AddStroke] = []
        self.refused: list[NetworkError] = []
        self.change = None  # every piece's change, merged
        self._first_plan = first_plan

    def execute(self) -> None:
        for k, piece in enumerate(self.pieces):
            try:
                stroke = AddStroke(self.doc, piece, self._first_plan if k == 0 else None)
                stroke.execute()
            except NetworkError as error:
                self.refused.append(error)
                continue
            self.strokes.append(stroke)
            self.change = stroke.change if self.change is None else self.change.merged(stroke.change)
        if not self.strokes:
            raise self.refused[0]
        self._skip_redo = True

    def _do(self, first: bool) -> None:
        for stroke in self.strokes:
            stroke._do(first=False)

    def _undo(self) -> None:
        for stroke in reversed(self.strokes):
            stroke._undo()


class SetSideCurve(Rewrite):
    """Re-draw (bend) a side between its corners; the patches on it regenerate.

    ``before``: :func:`bend_records` taken when a live bend began (the side
    has been bent live since), for the undo to go back to.
    """

    def __init__(self, doc: Document, side_id: int, points, before: dict | None = None) -> None:
        self.side_id = side_id
        self.points = np.asarray(points, dtype=float).reshape(-1, 3).copy()
        super().__init__(doc, f"Bend side {side_id}", [side_id], before=before)

    def _edit(self):
        return self.net.set_side_curve(self.side_id, self.points)


class EraseSides(Rewrite):
    """Delete sides (an erase stroke, Erase Open Sides) with the patches on them and the corners they
    leave with no side; a corner they leave with two sides is removed, its two sides joined into one
    (:meth:`~quadcore.network.PatchNetwork.join_sides`), as before the stroke that split them.

    Only where the two run on through the corner (turning less than
    :data:`~quadcore.network.strokes.STRAIGHT_THROUGH_DEGREES`): a patch's
    real corner, where they bend, stays. With symmetry on, a corner's
    mirror is joined with it (the model mirrors the join); one on the plane
    stays.
    """

    def __init__(self, doc: Document, sides: Iterable[int], text: str = "Erase") -> None:
        net = doc.network
        self.erased = sorted(set(sides))
        left = {c: set(net.corner_sides(c)) - set(self.erased) for s in self.erased for c in net.side(s).corners}
        self.lone = sorted(c for c, rest in left.items() if not rest)
        self.joins = sorted(c for c, rest in left.items() if len(rest) == 2 and _runs_through(net, c, rest)
                            and net.corner_mirror(c) != c)
        super().__init__(doc, text, sides=set(self.erased) | {s for c in self.joins for s in left[c]},
                         corners=self.lone + self.joins)

    def _edit(self):
        net = self.net
        with net.collecting() as got:
            # One already gone went with its mirror (symmetry on).
            for s in self.erased:
                if s in net.sides:
                    net.remove_side(s)
            for c in self.lone:
                if c in net.corners:
                    net.remove_corner(c)
            for c in self.joins:
                if c not in net.corners:
                    continue  # joined with its mirror (symmetry on)
                try:
                    net.join_sides(c)
                except NetworkError:
                    pass  # its two sides end at one corner: it stays
        return got[0]


def _runs_through(net, corner: int, sides: set) -> bool:
    """Whether two sides at a corner run on through it: it split one curve, it is no patch's bend."""
    return net.turn_at_corner(corner, sides) < STRAIGHT_THROUGH_DEGREES


def bend_records(net, side_id: int) -> dict:
    """What a live bend of a side changes, as it is now: the side and the patches on it."""
    return net.records(sides=[side_id], patches=sorted(net.side_patches(side_id)))


def put_back_bend(net, records: dict) -> None:
    """Undo a live bend without the stack (Esc, or a refused release): the side and its patches as
    :func:`bend_records` recorded them, quads and all (nothing meshed again), as one change."""
    with net.batch():
        for record in records["patches"]:
            if record["id"] in net.patches:
                net.remove_patch(record["id"])
        net.restore_sides(records)
        net.restore({"corners": [], "sides": [], "patches": records["patches"]})


class StepStrip(Rewrite):
    """One edge more or less on every side of a quad strip
    (:meth:`~quadcore.network.PatchNetwork.step_strip`)."""

    def __init__(self, doc: Document, side_id: int, delta: int) -> None:
        self.side_id, self.delta = side_id, int(delta)
        net = doc.network
        # Counts alone change: the patches along the strip are recorded for their quads, not its sides.
        super().__init__(doc, f"Strip through side {side_id}: {self.delta:+d} edge{'s' if abs(delta) != 1 else ''}",
                         patches={p for s in net.strip(side_id) for p in net.side_patches(s)})

    def _edit(self):
        return self.net.step_strip(self.side_id, self.delta)


class SetTargetEdgeLength(Rewrite):
    """The network's density: a new target edge length, and every default count from it
    (:meth:`~quadcore.network.PatchNetwork.set_target_edge_length`; counts the artist set stay).

    Every patch is recorded, so undo and redo put the quads back bit for bit.
    Consecutive changes merge into one undo entry (the field's arrows held).
    """

    MERGE_ID = 1002

    def __init__(self, doc: Document, length: float) -> None:
        self.new_length = float(length)
        super().__init__(doc, f"Edge length {self.new_length:.4g}", patches=doc.network.patches)
        self._undone_once = False  # an entry once undone takes no more changes (as SetCount)

    def id(self) -> int:  # noqa: D102 - Qt API
        return self.MERGE_ID

    def mergeWith(self, other: QUndoCommand) -> bool:  # noqa: N802, D102 - Qt API
        # Only over the same elements: every one is recorded before and after.
        if not isinstance(other, SetTargetEdgeLength) or self._undone_once \
                or other._sides != self._sides or other._patches != self._patches:
            return False
        # The sides either step recounted, from before the first to after the last.
        recounted = {e[0] for e in self._density_before["counts"]} | {e[0] for e in other._density_before["counts"]}
        self._density_before = _density_of(self._density, recounted)
        self._density_after = _density_of(other._density_after_all, recounted)
        self._density_after_all = other._density_after_all
        self.new_length, self._after = other.new_length, other._after
        self.setText(other.text())
        return True

    def _edit(self):
        return self.net.set_target_edge_length(self.new_length)

    def _undo(self) -> None:
        super()._undo()
        self._undone_once = True
