"""Undoable edits of the network, as ``QUndoCommand`` objects.

Every change the editor makes to the model goes through one of these, so
Ctrl+Z / Ctrl+Shift+Z undo and redo all of them.

Two rules make them safe:

* **Execute first, then push.** Qt calls ``redo()`` from C++ when a command
  is pushed, and a Python exception raised there is printed and swallowed,
  leaving the stack out of step with the model. So :func:`run` calls the
  command's :meth:`NetworkCommand.execute` itself, where a
  :class:`~quadcore.network.NetworkError` reaches the caller (the window
  shows it in the status bar) with the model rolled back, and only a
  command that succeeded is pushed; its first ``redo()`` is then a no-op.
* **Handles, not ids.** Commands refer to elements by their stable handles
  (see :mod:`app.document`), because re-creating an element on undo gives it
  a new model id.
* **A refused undo changes nothing.** Re-creating a deleted patch can be
  refused by the model (a corner dragged since turned the patch inside out,
  so it would now overlap its neighbour). A command's ``undo``/``redo``
  leaves the model as it was when that happens and keeps the error;
  :func:`undo` and :func:`redo` then put the stack back where it was and
  return the error, so the stack never runs out of step with the model.
"""

from __future__ import annotations

from typing import Iterable, Sequence

import numpy as np
from PySide6.QtGui import QUndoCommand, QUndoStack
from quadcore.network import NetworkError

from .document import Document, PatchRecord, SideRecord

__all__ = [
    "NetworkCommand",
    "AddCorner",
    "MoveCorner",
    "SetCount",
    "SetControls",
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


class _Made:
    """What a re-creating undo/redo has made so far, to take back if a later step is refused."""

    def __init__(self) -> None:
        self.items: list[tuple[str, int]] = []  # (kind, model id), in the order made
        self.old_counts: dict[int, int] = {}

    def corner(self, doc: Document, handle: int, model_id: int) -> None:
        doc.rebind("corner", handle, model_id)
        self.items.append(("corner", model_id))

    def side(self, doc: Document, handle: int, model_id: int) -> None:
        doc.rebind("side", handle, model_id)
        self.items.append(("side", model_id))

    def patch(self, doc: Document, handle: int, model_id: int) -> None:
        doc.rebind("patch", handle, model_id)
        self.items.append(("patch", model_id))

    def counts(self, old: dict) -> None:
        self.old_counts = dict(old)

    def corners_and_sides(self, doc: Document, corners, sides) -> None:
        """Re-create corners ``(handle, point)`` and then sides (:class:`SideRecord`), rebinding handles."""
        net = doc.network
        for handle, point in corners:
            self.corner(doc, handle, net.add_corner(point))
        for rec in sides:
            self.side(doc, rec.handle,
                      net.add_side(doc.current("corner", rec.start), doc.current("corner", rec.end), rec.count))

    def patch_from(self, doc: Document, rec: PatchRecord) -> None:
        """Re-create a patch from its record, rebinding its handle."""
        pid = doc.network.add_patch([doc.current("side", h) for h in rec.sides], rec.controls, make_even=False)
        self.patch(doc, rec.handle, pid)


class _rolled_back_on_error:  # noqa: N801 - used as a context manager
    """Context manager: on a NetworkError, remove what was made (newest first) and restore counts.

    Handles keep pointing at the removed ids, which is harmless: the next
    successful re-creation rebinds them.
    """

    def __init__(self, net) -> None:
        self.net = net
        self.made = _Made()

    def __enter__(self) -> _Made:
        return self.made

    def __exit__(self, kind, error, tb) -> bool:
        if kind is None or not issubclass(kind, NetworkError):
            return False
        net = self.net
        for what, model_id in reversed(self.made.items):
            remove = {"corner": net.remove_corner, "side": net.remove_side, "patch": net.remove_patch}[what]
            table = {"corner": net.corners, "side": net.sides, "patch": net.patches}[what]
            if model_id in table:
                remove(model_id)
        counts = {s: c for s, c in self.made.old_counts.items() if s in net.sides}
        if counts:
            net.set_counts(counts)
        return False  # the error goes on to the command


class NetworkCommand(QUndoCommand):
    """Base of all network edits.

    Subclasses implement :meth:`_do` and :meth:`_undo`; :meth:`execute`
    performs the first ``_do`` (raising on error), after which Qt's first
    ``redo()`` call is skipped.
    """

    def __init__(self, doc: Document, text: str) -> None:
        super().__init__(text)
        self.doc = doc
        self._executed = False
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
        self._executed = True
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
        self.handle: int | None = None

    def _do(self, first: bool) -> None:
        cid = self.net.add_corner(self.point)
        if self.handle is None:
            self.handle = cid
        else:
            self.doc.rebind("corner", self.handle, cid)

    def _undo(self) -> None:
        self.net.remove_corner(self.corner_id)

    @property
    def corner_id(self) -> int:
        """Current model id of the corner this command placed."""
        return self.doc.current("corner", self.handle)


class MoveCorner(NetworkCommand):
    """Move a corner along the surface (one command per finished drag).

    Parameters
    ----------
    doc : Document
    corner_id : int
        Current model id of the corner.
    old, new : array_like (3,)
        Positions before and after. During a drag the window moves the corner
        live without the stack; ``execute`` then only makes sure it is at
        ``new``.
    """

    def __init__(self, doc: Document, corner_id: int, old, new) -> None:
        super().__init__(doc, "Move corner")
        self.handle = doc.handle("corner", corner_id)
        self.old = np.asarray(old, dtype=float).copy()
        self.new = np.asarray(new, dtype=float).copy()

    def _move(self, point) -> None:
        cid = self.doc.current("corner", self.handle)
        if not np.array_equal(self.net.corner(cid).position, point):
            self.net.move_corner(cid, point)

    def _do(self, first: bool) -> None:
        self._move(self.new)

    def _undo(self) -> None:
        self._move(self.old)


class SetCount(NetworkCommand):
    """Change one side's edge count.

    Consecutive spinbox steps of the same side merge into one undo entry, so
    holding a spinbox arrow is undone in one Ctrl+Z; with ``merge=False``
    (the viewport's +/- keys and Ctrl+wheel) every step is its own entry.
    """

    MERGE_ID = 1001

    def __init__(self, doc: Document, side_id: int, count: int, merge: bool = True) -> None:
        self.handle = doc.handle("side", side_id)
        super().__init__(doc, self._describe(int(count)))
        self.old = int(doc.network.side(side_id).count)
        self.new = int(count)
        self.merge = merge

    def _describe(self, count: int) -> str:
        return f"Side {self.handle}: {count} edge{'s' if count != 1 else ''}"

    def id(self) -> int:  # noqa: D102 - Qt API
        # -1: never merged (a key press or wheel notch in the viewport is one step each).
        return self.MERGE_ID if self.merge else -1

    def mergeWith(self, other: QUndoCommand) -> bool:  # noqa: N802, D102 - Qt API
        if not isinstance(other, SetCount) or other.handle != self.handle or not other.merge:
            return False
        self.new = other.new
        self.setText(self._describe(self.new))
        if self.new == self.old:
            self.setObsolete(True)
        return True

    def _do(self, first: bool) -> None:
        self.net.set_count(self.doc.current("side", self.handle), self.new)

    def _undo(self) -> None:
        self.net.set_count(self.doc.current("side", self.handle), self.old)


class SetControls(NetworkCommand):
    """Replace one patch's pattern controls."""

    def __init__(self, doc: Document, patch_id: int, controls: dict, text: str = "Change pattern") -> None:
        super().__init__(doc, text)
        self.handle = doc.handle("patch", patch_id)
        self.old = dict(doc.network.patch(patch_id).controls)
        self.new = dict(controls)

    def _do(self, first: bool) -> None:
        self.net.set_controls(self.doc.current("patch", self.handle), self.new)

    def _undo(self) -> None:
        self.net.set_controls(self.doc.current("patch", self.handle), self.old)


class FixParity(NetworkCommand):
    """Apply the model's minimal parity fix (fewest sides changed by one)."""

    def __init__(self, doc: Document) -> None:
        super().__init__(doc, "Fix parity")
        fix = doc.network.parity_fix()
        self.new = {doc.handle("side", s): c for s, c in fix.items()}
        self.old = {doc.handle("side", s): doc.network.side(s).count for s in fix}

    def _apply(self, counts: dict) -> None:
        self.net.set_counts({self.doc.current("side", h): c for h, c in counts.items()})

    def _do(self, first: bool) -> None:
        self._apply(self.new)

    def _undo(self) -> None:
        self._apply(self.old)


class MakePatch(NetworkCommand):
    """Make a patch from 3 or 4 corners in loop order.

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
        if len(items) not in (3, 4):
            raise NetworkError(f"a patch has 3 or 4 corners, got {len(items)}")
        self.items = [("corner", doc.handle("corner", int(i))) if np.ndim(i) == 0
                      else ("point", np.asarray(i, dtype=float).copy()) for i in items]
        self.new_corners: list[tuple[int, np.ndarray]] = []   # (handle, point)
        self.new_sides: list[SideRecord] = []
        self.old_counts: dict[int, int] = {}                  # reused side handle -> count
        self.final_counts: dict[int, int] = {}                # every side handle -> count after
        self.patch: PatchRecord | None = None

    def _do(self, first: bool) -> None:
        doc, net = self.doc, self.net
        if first:
            self._first()
            return
        with _rolled_back_on_error(net) as made:
            made.corners_and_sides(doc, self.new_corners, self.new_sides)
            old = {doc.current("side", h): net.side(doc.current("side", h)).count for h in self.final_counts
                   if doc.current("side", h) in net.sides}
            net.set_counts({doc.current("side", h): c for h, c in self.final_counts.items()})
            made.counts(old)
            made.patch_from(doc, self.patch)

    def _first(self) -> None:
        doc, net = self.doc, self.net
        created_corners, created_sides = [], []
        try:
            with net.batch():
                corner_ids = []
                for kind, value in self.items:
                    if kind == "corner":
                        corner_ids.append(doc.current("corner", value))
                    else:
                        cid = net.add_corner(value)
                        created_corners.append(cid)
                        corner_ids.append(cid)
                if len(set(corner_ids)) != len(corner_ids):
                    raise NetworkError("a patch's corners must all be different")
                side_ids = []
                for a, b in zip(corner_ids, corner_ids[1:] + corner_ids[:1]):
                    sid = doc.find_side(a, b)
                    if sid is None:
                        sid = net.add_side(a, b)
                        created_sides.append(sid)
                    else:
                        self.old_counts[doc.handle("side", sid)] = net.side(sid).count
                    side_ids.append(sid)
                pid = net.add_patch(side_ids)
        except Exception:
            # Roll back what this command added, so a refused patch leaves
            # the network exactly as it was.
            with net.batch():
                for sid in created_sides:
                    if sid in net.sides:
                        net.remove_side(sid)
                for cid in created_corners:
                    if cid in net.corners:
                        net.remove_corner(cid)
            raise
        self.new_corners = [(cid, net.corner(cid).position.copy()) for cid in created_corners]
        self.new_sides = [doc.side_record(s) for s in created_sides]
        self.patch = doc.patch_record(pid)
        self.final_counts = {doc.handle("side", s): net.side(s).count for s in net.patch(pid).sides}

    def _undo(self) -> None:
        doc, net = self.doc, self.net
        net.remove_patch(doc.current("patch", self.patch.handle))
        if self.old_counts:
            net.set_counts({doc.current("side", h): c for h, c in self.old_counts.items()})
        for rec in reversed(self.new_sides):
            net.remove_side(doc.current("side", rec.handle))
        for handle, _ in reversed(self.new_corners):
            net.remove_corner(doc.current("corner", handle))

    @property
    def patch_id(self) -> int:
        """Current model id of the patch this command made."""
        return self.doc.current("patch", self.patch.handle)


class DeleteItems(NetworkCommand):
    """Delete corners, sides and patches, with everything that depends on them.

    Deleting a corner deletes its sides; deleting a side deletes the patches
    on it. Undo re-creates all of it with the same counts and controls.
    """

    def __init__(self, doc: Document, corners: Iterable[int] = (), sides: Iterable[int] = (),
                 patches: Iterable[int] = ()) -> None:
        super().__init__(doc, "Delete")
        net = doc.network
        corners = set(corners)
        sides = set(sides) | {s for c in corners for s in net.corner_sides(c)}
        patches = set(patches) | {p for s in sides for p in net.side_patches(s)}
        self.corners = [(doc.handle("corner", c), net.corner(c).position.copy()) for c in sorted(corners)]
        self.sides = [doc.side_record(s) for s in sorted(sides)]
        self.patches = [doc.patch_record(p) for p in sorted(patches)]

    def _do(self, first: bool) -> None:
        doc, net = self.doc, self.net
        with net.batch():
            for rec in self.patches:
                net.remove_patch(doc.current("patch", rec.handle))
            for rec in self.sides:
                net.remove_side(doc.current("side", rec.handle))
            for handle, _ in self.corners:
                net.remove_corner(doc.current("corner", handle))

    def _undo(self) -> None:
        doc, net = self.doc, self.net
        with _rolled_back_on_error(net) as made:
            made.corners_and_sides(doc, self.corners, self.sides)
            for rec in self.patches:
                made.patch_from(doc, rec)

    @property
    def empty(self) -> bool:
        """Whether there is nothing to delete."""
        return not (self.corners or self.sides or self.patches)
