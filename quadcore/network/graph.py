"""The patch network's graph: corners, sides and patches, how they meet, their ids, and change events.

The graph knows no geometry beyond what its elements carry: it stores the
elements and their incidence (the sides at a corner, the patches on a side),
gives out ids (never twice), checks that an edit keeps the network a valid
graph (a patch's sides form a loop of distinct corners, a side borders at
most two patches, in opposite directions) and tells listeners what changed
with one :class:`NetworkChange` per edit or batch.  The surface, the curves
and the quads are the facade's and the mesher's (:mod:`quadcore.network`,
:mod:`quadcore.mesher`).
"""

from __future__ import annotations

import contextlib
from dataclasses import dataclass, field
from typing import Callable, Iterable, Sequence

import numpy as np

from ..errors import QuadcoreError
from ..patch.quad_patch import MAX_FACES, FillChoice
from ..patch.shapes import NETWORK_SIDES
from .side_boxes import SideBoxes
from .side_curves import TRACED, TracedCurve

__all__ = ["NetworkError", "NetworkChange", "Corner", "Side", "Patch", "NetworkGraph", "MAX_SIDE_COUNT"]

#: Most edges a side may have: quadcore.MAX_FACES, since a patch with a side
#: of n edges has at least n - 1 quads.  A count beyond any patch's reach
#: would otherwise allocate its samples (10**9 edges: 7.45 GiB per array).
MAX_SIDE_COUNT = MAX_FACES

#: The sides a patch may have, in words (for messages).
SIDES_ALLOWED = (f"{NETWORK_SIDES[0]} to {NETWORK_SIDES[-1]}"
                 if NETWORK_SIDES == tuple(range(NETWORK_SIDES[0], NETWORK_SIDES[-1] + 1))
                 else " or ".join(map(str, NETWORK_SIDES)))

_KINDS = ("corner", "side", "patch")


class NetworkError(QuadcoreError):
    """An edit that would make the network invalid; the network is unchanged."""


@dataclass(frozen=True)
class NetworkChange:
    """What one edit (or one batch of edits) changed.

    Each field is a frozenset of ids.  ``sides_changed`` lists sides whose
    count or curve changed; ``patches_changed`` lists patches whose quads must
    be fetched again (a view redraws exactly those).
    """

    corners_added: frozenset = frozenset()
    corners_removed: frozenset = frozenset()
    corners_moved: frozenset = frozenset()
    sides_added: frozenset = frozenset()
    sides_removed: frozenset = frozenset()
    sides_changed: frozenset = frozenset()
    patches_added: frozenset = frozenset()
    patches_removed: frozenset = frozenset()
    patches_changed: frozenset = frozenset()

    def merged(self, other: "NetworkChange") -> "NetworkChange":
        """Both changes as one, as if made in sequence.

        An element removed by the first and put back (under its id) by the
        second is changed, not removed: it is there after both, perhaps not
        as it was.  One the first added and the second removed is in neither:
        no listener has seen it.
        """
        corners = _merged_kind(self.corners_added, self.corners_removed, self.corners_moved,
                               other.corners_added, other.corners_removed, other.corners_moved)
        sides = _merged_kind(self.sides_added, self.sides_removed, self.sides_changed,
                             other.sides_added, other.sides_removed, other.sides_changed)
        patches = _merged_kind(self.patches_added, self.patches_removed, self.patches_changed,
                               other.patches_added, other.patches_removed, other.patches_changed)
        return NetworkChange(*corners, *sides, *patches)

    def __bool__(self) -> bool:
        return any(getattr(self, name) for name in self.__dataclass_fields__)


def _merged_kind(added, removed, changed, later_added, later_removed, later_changed) -> tuple:
    """One kind's added, removed and changed ids of two changes in sequence (see :meth:`NetworkChange.merged`;
    spelt out, since a stroke merges every change it makes into its batch and its collector)."""
    back = removed & later_added
    gone = added & later_removed
    return ((added | later_added) - back - gone, (removed | later_removed) - back - gone,
            ((changed - later_removed) | later_changed | back) - gone)


@dataclass
class Corner:
    """A point on the surface.

    Attributes
    ----------
    id : int
    position : ndarray of shape (3,)
    triangle : int
        Surface triangle the corner lies in.
    """

    id: int
    position: np.ndarray
    triangle: int
    #: The order of the sides leaving it, with what it was worked out from (quadcore.network.loops).
    _rotation: tuple | None = field(default=None, repr=False, compare=False)


@dataclass
class Side:
    """A curve on the surface between two corners, with an edge count.

    Attributes
    ----------
    id : int
    corners : tuple of int
        (start, end); the curve runs from start to end.
    count : int
        Number of quad edges along the side.
    curve : ndarray of shape (m, 3)
        The curve (see :mod:`quadcore.curves`), made by ``source``.
    length : float
        Arc length of the curve.
    source : TracedCurve
        What makes the curve (:mod:`quadcore.side_curves`).
    count_is_default : bool
        Whether the count is the default one (:mod:`quadcore.network.default_counts`),
        recounted when the target edge length changes, rather than one the
        user set.
    """

    id: int
    corners: tuple
    count: int
    curve: np.ndarray = field(repr=False)
    length: float = 0.0
    source: TracedCurve = field(default=TRACED, repr=False)
    count_is_default: bool = False
    _samples: tuple | None = field(default=None, repr=False)
    _path: object = field(default=None, repr=False)
    #: The directions it leaves its corners in, with the curve they were read from (quadcore.network.loops).
    _leaving: tuple | None = field(default=None, repr=False, compare=False)


@dataclass
class Patch:
    """A closed loop of sides, counter-clockwise about the surface normal.

    Attributes
    ----------
    id : int
    sides : tuple of int
        Side ids in loop order; side 0 is the bottom of the quad layout
        (the shape's sides in order, :data:`quadcore.SHAPES`).
    forward : tuple of bool
        Whether the loop runs along each side's curve from its start corner.
    fill : FillChoice
        How :func:`quadcore.quadrangulate` fills it.
    """

    id: int
    sides: tuple
    forward: tuple
    fill: FillChoice = field(default_factory=FillChoice)

    @property
    def n_sides(self) -> int:
        """One of :data:`quadcore.shapes.NETWORK_SIDES`."""
        return len(self.sides)

    @property
    def controls(self) -> dict:
        """Deprecated: :attr:`fill` as keywords of :func:`quadcore.quadrangulate`."""
        return self.fill.as_keywords()


def shown(value, limit: int = 60) -> str:
    """A short repr for an error message (a 400-digit count is named by its size)."""
    if isinstance(value, int) and not isinstance(value, bool) and abs(value) >= 10**15:
        return f"a number of {len(str(abs(value)))} digits"
    text = repr(value)
    return text if len(text) <= limit else text[:limit] + "..."


def check_count(count) -> int:
    """An edge count as an int, or NetworkError saying what a count must be."""
    if isinstance(count, (bool, np.bool_)) or not isinstance(count, (int, np.integer)) or count < 1:
        raise NetworkError(f"an edge count is a whole number of at least 1, got {shown(count)}")
    if count > MAX_SIDE_COUNT:
        raise NetworkError(
            f"an edge count is at most {MAX_SIDE_COUNT:,} (quadcore.network.MAX_SIDE_COUNT: a patch with a "
            f"longer side has more than quadcore.MAX_FACES quads), got {shown(count)}; use fewer edges")
    return int(count)


def loop_directions(sides: Sequence[Side]) -> list[bool]:
    """Direction of every side along the loop, or NetworkError if the sides are not a loop in that order."""
    for first_forward in (True, False):
        forward = [first_forward]
        at = sides[0].corners[1 if first_forward else 0]
        for side in sides[1:]:
            if side.corners[0] == at:
                forward.append(True)
                at = side.corners[1]
            elif side.corners[1] == at:
                forward.append(False)
                at = side.corners[0]
            else:
                break
        else:
            start = sides[0].corners[0 if first_forward else 1]
            if at == start:
                return forward
    raise NetworkError("the sides do not form a closed loop in the order given")


class NetworkGraph:
    """The elements of a patch network, their incidence and ids, and the listeners told of every change.

    Notes
    -----
    Ids are never reused within one network, so a listener can keep its own
    per-id state; a removed element may come back under its id
    (:meth:`insert`).
    """

    def __init__(self) -> None:
        self.corners: dict[int, Corner] = {}
        self.sides: dict[int, Side] = {}
        self.patches: dict[int, Patch] = {}
        self.corner_sides: dict[int, set] = {}
        self.side_patches: dict[int, list] = {}
        #: The sides' bounding boxes (a stroke asks for the sides near it; :meth:`curve_changed` keeps it up to date).
        self.side_boxes = SideBoxes(self.sides)
        self.next_id = dict.fromkeys(_KINDS, 0)
        self._listeners: list[Callable[[NetworkChange], None]] = []
        self._batch_depth = 0
        self._pending = NetworkChange()
        self._collectors: list[list] = []
        #: Counts the changes told (plans made against the network check it has not changed since).
        self.version = 0

    # ---------------------------------------------------------------- lookups
    def lookup(self, kind: str, key) -> Corner | Side | Patch:
        """The element of that kind and id, or NetworkError naming what is wrong with the id."""
        # A bool or a float would find the item of the equal whole number.
        if isinstance(key, (bool, np.bool_)) or not isinstance(key, (int, np.integer)):
            raise NetworkError(f"{kind} ids are whole numbers, got {shown(key)}")
        try:
            return self._table(kind)[key]
        except KeyError:
            raise NetworkError(f"there is no {kind} {shown(key)}") from None

    def _table(self, kind: str) -> dict:
        return {"corner": self.corners, "side": self.sides, "patch": self.patches}[kind]

    def users(self, side_id: int) -> list[tuple[int, bool]]:
        """(patch, whether it runs along the side's curve) for the patches on a side."""
        return [(p, self.patches[p].forward[self.patches[p].sides.index(side_id)])
                for p in self.side_patches.get(side_id, ())]

    def patch_corners(self, patch: Patch) -> list[int]:
        """Corner ids of a patch, corner i starting side i."""
        return [self.sides[s].corners[0 if f else 1] for s, f in zip(patch.sides, patch.forward)]

    def new_id(self, kind: str) -> int:
        value = self.next_id[kind]
        self.next_id[kind] = value + 1
        return value

    # ------------------------------------------------------------- listeners
    def subscribe(self, listener: Callable[[NetworkChange], None]) -> Callable[[], None]:
        if not callable(listener):
            raise NetworkError(f"a listener is a function taking a NetworkChange, got {shown(listener)}")
        self._listeners.append(listener)

        def unsubscribe() -> None:
            if listener in self._listeners:
                self._listeners.remove(listener)

        return unsubscribe

    @contextlib.contextmanager
    def batch(self):
        self._batch_depth += 1
        try:
            yield self
        finally:
            self._batch_depth -= 1
            if self._batch_depth == 0:
                change, self._pending = self._pending, NetworkChange()
                if change:
                    self._notify(change)

    @contextlib.contextmanager
    def collecting(self):
        """A batch that also hands back what it changed: ``with graph.collecting() as got: ...``, then
        ``got[0]`` is the merged :class:`NetworkChange` (for edits that return their change)."""
        got = [NetworkChange()]
        self._collectors.append(got)
        try:
            with self.batch():
                yield got
        finally:
            # By identity: two collectors that saw the same changes are equal lists.
            self._collectors = [g for g in self._collectors if g is not got]

    def emit(self, **fields) -> NetworkChange:
        """Tell the listeners (at the end of a batch: merged with the batch's other changes)."""
        change = NetworkChange(**{k: frozenset(v) for k, v in fields.items()})
        self.version += 1
        for got in self._collectors:
            got[0] = got[0].merged(change)
        if self._batch_depth:
            self._pending = self._pending.merged(change)
        else:
            self._notify(change)
        return change

    def _notify(self, change: NetworkChange) -> None:
        for listener in list(self._listeners):
            listener(change)

    # ------------------------------------------------------------ validation
    def check_join(self, start: int, end: int, source: TracedCurve, extra: Iterable[Side] = ()) -> None:
        """Refuse a side between corners that a side with the same kind of curve already joins.

        ``extra``: sides about to be added with it (a restore).
        """
        if start == end:
            raise NetworkError("a side joins two different corners")
        ends = {start, end}
        for side in [*(self.sides[s] for s in self.corner_sides.get(start, ()) if s in self.sides), *extra]:
            if set(side.corners) == ends and not _distinct_curves(side.source, source):
                raise NetworkError(f"corners {start} and {end} are already joined by side {side.id}")

    @staticmethod
    def check_loop_size(side_ids: Sequence[int]) -> None:
        """Refuse a loop of a size no network patch has, or with a side twice."""
        if len(side_ids) not in NETWORK_SIDES:
            raise NetworkError(f"a patch has {SIDES_ALLOWED} sides, got {len(side_ids)}")
        if len(set(side_ids)) != len(side_ids):
            raise NetworkError("a patch uses each side once")

    @staticmethod
    def check_corners(sides: Sequence[Side], forward: Sequence[bool]) -> None:
        """Refuse a loop that passes a corner twice."""
        corner_ids = [s.corners[0] if f else s.corners[1] for s, f in zip(sides, forward)]
        if len(set(corner_ids)) != len(corner_ids):
            raise NetworkError("a patch's corners must all be different")

    @staticmethod
    def check_neighbours(loop: Iterable[tuple[int, bool]], users: Callable) -> None:
        """Refuse a loop of (side, forward) that would be a third patch on a side or overlap a neighbour."""
        for s, f in loop:
            on_side = users(s)
            if len(on_side) >= 2:
                raise NetworkError(f"side {s} already borders two patches")
            for other, other_forward in on_side:
                if other_forward == f:
                    raise NetworkError(
                        f"the patch would overlap patch {other} along side {s}: neighbouring "
                        "patches must lie on opposite sides of a side")

    def check_insert(self, corners: Sequence[Corner], sides: Sequence[Side], patches: Sequence[Patch]) -> None:
        """Refuse elements that cannot be put back as they are: ids in use or never issued, a side joining
        joined corners, a patch that is not a loop or does not fit beside its neighbours."""
        for kind, items in zip(_KINDS, (corners, sides, patches)):
            table = self._table(kind)
            for item in items:
                if item.id in table:
                    raise NetworkError(f"{kind} {item.id} exists: only removed elements can be restored")
                if item.id >= self.next_id[kind]:
                    raise NetworkError(f"{kind} {item.id} was never made by this network (its ids so far are "
                                       f"below {self.next_id[kind]}): ids are never given to another element")
        for k, side in enumerate(sides):
            self.check_join(*side.corners, side.source, extra=sides[:k])
        every_side = {**self.sides, **{s.id: s for s in sides}}
        users = {}
        for patch in patches:
            if not all(s in every_side for s in patch.sides):
                raise NetworkError(f"patch {patch.id}: its sides must all exist, got {list(patch.sides)}")
            loop = [every_side[s] for s in patch.sides]
            ends = [s.corners if f else s.corners[::-1] for s, f in zip(loop, patch.forward)]
            if any(ends[i][1] != ends[(i + 1) % len(ends)][0] for i in range(len(ends))):
                raise NetworkError(f"patch {patch.id}: its sides do not form a closed loop in the directions given")
            self.check_loop_size(patch.sides)
            self.check_corners(loop, patch.forward)
            for s in patch.sides:
                users.setdefault(s, self.users(s))
            self.check_neighbours(zip(patch.sides, patch.forward), users.__getitem__)
            for s, f in zip(patch.sides, patch.forward):
                users[s].append((patch.id, f))

    # ------------------------------------------------------------- mutations
    def insert(self, corners: Sequence[Corner] = (), sides: Sequence[Side] = (), patches: Sequence[Patch] = ()) -> None:
        """Put checked elements in (new ones, or removed ones under their ids), keeping the tables in id order."""
        for corner in corners:
            self.corners[corner.id] = corner
            self.corner_sides[corner.id] = set()
        for side in sides:
            self.sides[side.id] = side
            self.side_boxes.mark(side.id)
            self.side_patches[side.id] = []
            for c in side.corners:
                self.corner_sides[c].add(side.id)
        for patch in patches:
            self.patches[patch.id] = patch
            for s in patch.sides:
                self.side_patches[s].append(patch.id)
        # As if never removed: an undone removal welds the mesh it welded before.
        for kind, items in zip(_KINDS, (corners, sides, patches)):
            table = self._table(kind)
            if items and min(item.id for item in items) < max(table):
                ordered = sorted(table.items())
                table.clear()
                table.update(ordered)
        for s in {s for p in patches for s in p.sides}:
            self.side_patches[s].sort()

    def delete_patch(self, patch_id: int) -> None:
        for s in self.patches.pop(patch_id).sides:
            self.side_patches[s].remove(patch_id)

    def delete_side(self, side_id: int) -> None:
        """Remove a side that borders no patch."""
        for c in self.sides.pop(side_id).corners:
            self.corner_sides[c].discard(side_id)
        del self.side_patches[side_id]
        self.side_boxes.mark(side_id)

    def curve_changed(self, side_id: int) -> None:
        """A side in the graph got a new curve (its box is out of date)."""
        self.side_boxes.mark(side_id)

    def delete_corner(self, corner_id: int) -> None:
        """Remove a corner that ends no side."""
        del self.corners[corner_id]
        del self.corner_sides[corner_id]


def _distinct_curves(a: TracedCurve, b: TracedCurve) -> bool:
    """Whether two sides with these sources between the same corners have different curves."""
    return not (a is TRACED and b is TRACED)
