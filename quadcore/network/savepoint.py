"""All or nothing: an edit that fails part way leaves the network exactly as it was, and tells no listener.

An edit such as a stroke (:meth:`PatchNetwork.add_stroke`) makes many small
changes (corners, split sides, patches removed and made), and one of its
later steps can still fail (a curve that cannot be followed on the surface).
:func:`all_or_nothing` takes a :class:`Savepoint` before it and, on failure,
puts everything back.

Why a snapshot and not records: putting removed elements back from their
records (the undo) works out their overlaps and mirror pairs again, which
need not give back the last bit of what was there, and a stroke across the
symmetry plane plans its parts only as it makes them, so what it may remove
is not known before it runs.  The snapshot is shallow (the tables, and each
element's attributes, by reference): it costs a pass over the elements, not
a copy of their curves or quads, and it works because the edits replace
arrays rather than write into them.
"""

from __future__ import annotations

import contextlib

import numpy as np

from ..errors import QuadcoreError
from .graph import NetworkError

__all__ = ["Savepoint", "all_or_nothing"]


def _tables(owner, names) -> dict:
    """Shallow copies of some dict and set attributes of ``owner`` (nested dicts, sets and lists copied one level)."""
    saved = {}
    for name in names:
        table = getattr(owner, name)
        if isinstance(table, dict):
            saved[name] = {k: (type(v)(v) if isinstance(v, (dict, set, list)) else v) for k, v in table.items()}
        else:
            saved[name] = type(table)(table)
    return saved


def _put_tables(owner, saved: dict) -> None:
    """Put saved tables back into the very objects (other objects hold references to them)."""
    for name, table in saved.items():
        here = getattr(owner, name)
        here.clear()
        here.update(table)


class Savepoint:
    """What an edit of the network may change, as it is now, to :meth:`put_back` exactly.

    The graph (elements, incidence, next ids, version, the change not told
    yet), every element's attributes, the mesher's quads, problems, regions
    and overlaps, and the symmetry pairs.
    """

    _GRAPH = ("corners", "sides", "patches", "corner_sides", "side_patches", "next_id")
    _MESHER = ("meshes", "problems", "regions", "coverages", "stale")
    _OVERLAPS = ("coverages", "extents", "partners", "dirty")

    def __init__(self, network) -> None:
        self.network = network
        graph, mesher = network.graph, network.mesher
        self.graph = _tables(graph, self._GRAPH)
        self.version, self.pending = graph.version, graph._pending
        self.collected = [(got, got[0]) for got in graph._collectors]
        self.attributes = [(element, vars(element).copy())
                           for table in (graph.corners, graph.sides, graph.patches) for element in table.values()]
        self.mesher = _tables(mesher, self._MESHER)
        self.overlaps = _tables(mesher.overlaps, self._OVERLAPS)
        self.boxes = (mesher.overlaps._lows.copy(), mesher.overlaps._highs.copy())
        self.mirror = network._mirror
        self.pairs = None if self.mirror is None else _tables(self.mirror, ("partner", "derived", "splits"))

    def put_back(self) -> None:
        """Make the network what it was when the savepoint was taken (nothing is told to listeners)."""
        network = self.network
        graph, mesher = network.graph, network.mesher
        # Every side there now or then: its box is worked out again at the next query (cheap, and only on failure).
        every_side = set(graph.sides) | set(self.graph["sides"])
        _put_tables(graph, self.graph)
        for element, attributes in self.attributes:
            vars(element).clear()
            vars(element).update(attributes)
        for s in every_side:
            graph.side_boxes.mark(s)
        graph.version, graph._pending = self.version, self.pending
        for got, change in self.collected:
            got[0] = change
        _put_tables(mesher, self.mesher)
        _put_tables(mesher.overlaps, self.overlaps)
        mesher.overlaps._lows, mesher.overlaps._highs = (np.copy(a) for a in self.boxes)
        network._mirror = mesher.mirror = self.mirror
        if self.mirror is not None:
            _put_tables(self.mirror, self.pairs)


@contextlib.contextmanager
def all_or_nothing(network, refused: str, advice: str):
    """Run an edit of ``network`` so that, if it raises, nothing of it stays and no listener hears of it.

    Input the library refuses part way with another
    :class:`~quadcore.QuadcoreError` than a :class:`NetworkError` (a
    ``CurveError``) comes out as a NetworkError: ``refused`` (what could not
    be done), the error, that nothing was changed, and ``advice`` (what to
    do).  Any other exception (a bug) is raised as it is, the network put
    back all the same.
    """
    graph = network.graph
    savepoint = Savepoint(network)
    # One batch around it all: the edit's own batches end inside it, so nothing is told before it is known to hold.
    with graph.batch():
        try:
            yield savepoint
        except NetworkError:
            savepoint.put_back()
            raise
        except QuadcoreError as error:
            savepoint.put_back()
            raise NetworkError(f"{refused} ({str(error).split(';')[0]}); nothing was changed: {advice}") from error
        except BaseException:
            savepoint.put_back()
            raise
