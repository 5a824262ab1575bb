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
        corners, sides = [], []  # what this command creates
        try:
            with net.batch():
                loop = []
                for item in self.items:
                    if np.ndim(item) == 0:
                        loop.append(item)
                    else:
                        loop.append(net.add_corner(item))
                        corners.append(loop[-1])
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
                        self._old_counts[reusable[0]] = net.side(reusable[0]).count
                        side_ids.append(reusable[0])
                    else:
                        side_ids.append(net.add_side(a, b))
                        sides.append(side_ids[-1])
                self.patch_id = net.add_patch(side_ids)
        except Exception:
            # Roll back what this command added, so a refused patch leaves
            # the network exactly as it was.
            with net.batch():
                _remove(net, {"patches": [], "sides": [{"id": s} for s in sides if s in net.sides],
                              "corners": [{"id": c} for c in corners if c in net.corners]})
            raise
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
                 patches: Iterable[int] = ()) -> None:
        super().__init__(doc, "Delete")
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
