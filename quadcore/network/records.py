"""The patch network as records: JSON-ready dictionaries of its corners, sides and patches.

One format serves a session file (:mod:`quadcore.session` adds the envelope)
and undo (:meth:`PatchNetwork.records` and :meth:`PatchNetwork.restore`):

* ``{"id", "position", "triangle"}`` per corner;
* ``{"id", "corners", "count", "curve"}`` per side, plus the fields of its
  curve source when that is not the default traced geodesic (a record
  without a curve has it traced again from its corners), and
  ``"count_is_default": true`` when the count is a default one (recounted
  when the target edge length changes; a record without it, as every one
  written before, has a count the user set); a drawn side adds ``"source":
  "drawn"``, ``"through"`` (its drawn points) and ``"rest_ends"`` (where its
  corners were when it was drawn; without it, where they are);
* ``{"id", "sides", "forward", "controls"}`` per patch (``controls``: its
  :class:`~quadcore.FillChoice` as keywords of ``quadrangulate``), and
  ``"quads"`` when its quads were up to date: its interior vertices, the
  surface triangle under every vertex, and its problem.

JSON floats round-trip exactly, so restored elements are bit for bit the
recorded ones.  Reading checks everything a file could get wrong (types,
numbers, sizes, and that points lie on the surface, within
:data:`ON_SURFACE_TOLERANCE` of its diagonal) and raises
:class:`~quadcore.network.NetworkError` naming the record and the field.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import InvalidSides
from ..patch.quad_patch import FillChoice
from .curves import CurveError, locate_path
from .graph import MAX_SIDE_COUNT, Corner, NetworkError, Patch, Side
from .side_curves import CURVE_SOURCES, TRACED
from .surface import MAX_COORDINATE

__all__ = ["ON_SURFACE_TOLERANCE", "MAX_CURVE_SAMPLES", "MAX_ID", "corner_record", "side_record",
           "patch_record", "read_settings", "read_records", "Records"]

#: How far a recorded corner or curve sample may lie from the surface (and a
#: curve's ends from its corners), relative to the surface's diagonal.
ON_SURFACE_TOLERANCE = 1e-6

#: Most points a recorded side curve may have (a geodesic has one per mesh edge it crosses).
MAX_CURVE_SAMPLES = 1 << 20

#: Ids are kept below this, so that they fit the int64 arrays meshes carry them in.
MAX_ID = 2**63


# ------------------------------------------------------------------ writing
def corner_record(corner: Corner) -> dict:
    return {"id": corner.id, "position": [float(x) for x in corner.position], "triangle": int(corner.triangle)}


def side_record(side: Side) -> dict:
    return {"id": side.id, "corners": [int(c) for c in side.corners], "count": int(side.count),
            "curve": np.asarray(side.curve, dtype=np.float64).tolist(), **side.source.record(),
            **({"count_is_default": True} if side.count_is_default else {})}


def patch_record(patch: Patch, mesh=None, problem: str | None = None) -> dict:
    """A patch's record; with its quads when ``mesh`` (up to date) is given."""
    record = {"id": patch.id, "sides": [int(x) for x in patch.sides], "forward": [bool(f) for f in patch.forward],
              "controls": patch.fill.as_keywords()}
    if mesh is not None:
        record["quads"] = {"interior": np.asarray(mesh.points[mesh.embedded.topology.interior],
                                                  dtype=np.float64).tolist(),
                           "triangles": [int(t) for t in mesh.embedded.triangles], "problem": problem}
    return record


# ------------------------------------------------------------------ reading
def _fail(message: str):
    raise NetworkError(message)


def _field(table: dict, key: str, kind, where: str):
    if not isinstance(table, dict) or key not in table:
        _fail(f"{where} has no {key!r}")
    value = table[key]
    kinds = kind if isinstance(kind, tuple) else (kind,)
    if isinstance(value, bool) and bool not in kinds:
        _fail(f"{where}: {key!r} must be {_describe(kinds)}, got {value!r}")
    if not isinstance(value, kinds):
        _fail(f"{where}: {key!r} must be {_describe(kinds)}, got {type(value).__name__}")
    return value


def _describe(kinds) -> str:
    if set(kinds) == {int, float}:
        return "a number"
    names = {int: "a whole number", float: "a number", str: "text", list: "a list", dict: "an object",
             bool: "true or false"}
    return " or ".join(names.get(k, k.__name__) for k in kinds)


def _whole(table, key, where, minimum=None, maximum=None, limit_name=None) -> int:
    value = _field(table, key, int, where)
    if minimum is not None and value < minimum:
        _fail(f"{where}: {key!r} must be at least {minimum}, got {value}")
    if maximum is not None and value > maximum:
        shown = value if value < 10**15 else f"a number of {len(str(value))} digits"
        _fail(f"{where}: {key!r} must be at most {limit_name or maximum}, got {shown}")
    return value


def _id(table, key, where) -> int:
    return _whole(table, key, where, minimum=0, maximum=MAX_ID - 1, limit_name="2**63 - 1 (below 2**63)")


def _listed(data: dict, key: str, label: str):
    """``(where, id, record)`` for each record of a list, ids unique."""
    seen = set()
    for k, record in enumerate(_field(data, key, list, "the records")):
        where = f"{label} #{k}"
        record_id = _id(record, "id", where)
        if record_id in seen:
            _fail(f"{where}: id {record_id} appears twice")
        seen.add(record_id)
        yield where, record_id, record


def _points(values: list, what: str, minimum: int) -> np.ndarray:
    """Recorded points as an ``(m, 3)`` float array: a list of ``minimum`` to :data:`MAX_CURVE_SAMPLES` points."""
    if not minimum <= len(values) <= MAX_CURVE_SAMPLES:
        _fail(f"{what} must have {minimum} to {MAX_CURVE_SAMPLES:,} points, got {len(values)}")
    if not values:
        return np.empty((0, 3))
    try:
        array = np.array(values)
    except (ValueError, OverflowError):  # ragged, or an integer beyond any float
        array = None
    if array is None or array.shape != (len(values), 3) or array.dtype.kind not in "if":
        _fail(f"{what} must be a list of points of three numbers each")
    if array.dtype.kind == "i" or not all(type(x) is float for point in values for x in point):
        # true/false and whole numbers pass numpy's conversion; written records hold floats only.
        _fail(f"{what} must hold decimal numbers only (the file was edited or damaged)")
    array = array.astype(np.float64)
    if not np.isfinite(array).all() or np.abs(array).max() > MAX_COORDINATE:
        _fail(f"{what} must be finite, within {MAX_COORDINATE:g}")
    return array


def read_settings(data) -> tuple[dict, dict]:
    """A network dictionary's settings (keywords of :class:`PatchNetwork`) and next ids, their types checked.

    A dictionary without a selection, as every session written before the
    setting existed, chose its fills by the paper's rule and keeps it.
    """
    if not isinstance(data, dict):
        _fail(f"a network is read from a dictionary (PatchNetwork.to_dict), got {type(data).__name__}")
    settings = {"target_edge_length": _field(data, "target_edge_length", (int, float), "the network"),
                "smoothing_rounds": _whole(data, "smoothing_rounds", "the network"),
                "selection": _field(data, "selection", str, "the network") if "selection" in data else "paper"}
    next_ids = _field(data, "next_ids", dict, "the network")
    return settings, {kind: _id(next_ids, kind, "'next_ids'") for kind in ("corner", "side", "patch")}


@dataclass
class Records:
    """Records read and checked: new elements (a side's curve ``None`` until traced) and stored quads."""

    corners: list = field(default_factory=list)
    sides: list = field(default_factory=list)
    patches: list = field(default_factory=list)
    #: Patch id to (interior points, triangle per vertex, problem).
    quads: dict = field(default_factory=dict)


def read_records(data, surface, corners) -> Records:
    """Read and check the records of ``data`` against the surface and the corners they may end at.

    Parameters
    ----------
    data : dict
        With ``corners``, ``sides`` and ``patches`` lists.
    surface : Surface
    corners : mapping of int to Corner
        Corners already in the network, which recorded sides may join.

    Raises
    ------
    NetworkError
        Naming the record and what is wrong with it.
    """
    if not isinstance(data, dict):
        _fail(f"records are a dictionary of corner, side and patch lists (PatchNetwork.records), "
              f"got {type(data).__name__}")
    read = Records()
    tolerance = ON_SURFACE_TOLERANCE * surface.diagonal
    wheres = {}
    for where, corner_id, record in _listed(data, "corners", "corner"):
        position = _field(record, "position", list, where)
        if len(position) != 3 or not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in position):
            _fail(f"{where}: 'position' must be three numbers")
        try:
            position = np.array(position, dtype=np.float64)
        except OverflowError:
            _fail(f"{where}: 'position' must be finite")
        if not np.isfinite(position).all():
            _fail(f"{where}: 'position' must be finite")
        if np.abs(position).max() > MAX_COORDINATE:
            _fail(f"{where}: 'position' must be within {MAX_COORDINATE:g} (quadcore.surface.MAX_COORDINATE)")
        triangle = _whole(record, "triangle", where, minimum=0)
        if triangle >= surface.n_triangles:
            _fail(f"{where}: triangle {triangle} does not exist on the surface")
        read.corners.append(Corner(corner_id, position, triangle))
        wheres[corner_id] = where
    if read.corners:
        off = np.flatnonzero(surface.closest_points(np.array([c.position for c in read.corners])).distances > tolerance)
        if len(off):
            _fail(f"{wheres[read.corners[off[0]].id]} is not on the surface: the records do not belong to this surface")
    ends = {**corners, **{c.id: c for c in read.corners}}

    for where, side_id, record in _listed(data, "sides", "side"):
        pair = _field(record, "corners", list, where)
        if len(pair) != 2 or not all(isinstance(c, int) and not isinstance(c, bool) for c in pair):
            _fail(f"{where}: 'corners' must be two corner ids")
        if pair[0] == pair[1] or any(c not in ends for c in pair):
            _fail(f"{where}: 'corners' must name two different existing corners, got {pair}")
        count = _whole(record, "count", where, minimum=1, maximum=MAX_SIDE_COUNT,
                       limit_name=f"{MAX_SIDE_COUNT:,} (quadcore.network.MAX_SIDE_COUNT)")
        kind = record.get("source", TRACED.kind)
        if not isinstance(kind, str) or kind not in CURVE_SOURCES:
            _fail(f"{where}: 'source' must be one of {sorted(CURVE_SOURCES)}, got {kind!r}")
        try:
            source = CURVE_SOURCES[kind].from_record(record, surface, where)
        except CurveError as error:
            _fail(f"{where}: {error}")
        curve = None
        if "curve" in record:
            curve = _points(_field(record, "curve", list, where), f"{where}: 'curve'", minimum=2)
            if any(np.linalg.norm(curve[k] - ends[pair[k]].position) > tolerance for k in (0, -1)):
                _fail(f"side {side_id}: its curve does not run from corner {pair[0]} to corner {pair[1]}")
        is_default = record.get("count_is_default", False)
        if not isinstance(is_default, bool):
            _fail(f"{where}: 'count_is_default' must be true or false, got {is_default!r}")
        read.sides.append(Side(side_id, tuple(pair), count, curve, source=source, count_is_default=is_default))
    _check_curves([s for s in read.sides if s.curve is not None], surface, tolerance)
    for side in read.sides:
        if side.source.kind == "drawn":
            start, end = ends[side.corners[0]], ends[side.corners[1]]
            if side.source.rest_ends is None:  # written before drawn sides deformed: drawn where the corners are
                side.source.rest_ends = np.stack([start.position, end.position])
            if side._path is not None:
                side.source.known(start, end, side._path)

    for where, patch_id, record in _listed(data, "patches", "patch"):
        loop = _field(record, "sides", list, where)
        forward = _field(record, "forward", list, where)
        if not all(isinstance(s, int) and not isinstance(s, bool) for s in loop):
            _fail(f"{where}: 'sides' must be side ids, got {loop}")
        if len(forward) != len(loop) or not all(isinstance(f, bool) for f in forward):
            _fail(f"{where}: 'forward' must be true or false for every side")
        try:
            fill = FillChoice.from_keywords(_field(record, "controls", dict, where))
        except InvalidSides as error:
            _fail(f"{where}: 'controls': {error}")
        read.patches.append(Patch(patch_id, tuple(loop), tuple(forward), fill))
        if "quads" in record:
            read.quads[patch_id] = _quads(record, where, surface)
    return read


def _check_curves(sides: list, surface, tolerance: float) -> None:
    """Refuse recorded curves that leave the surface, and find the mesh elements under them."""
    if not sides:
        return
    samples = np.concatenate([s.curve for s in sides])
    off = surface.closest_points(samples).distances > tolerance
    if off.any():
        owner = np.repeat([s.id for s in sides], [len(s.curve) for s in sides])
        _fail(f"side {int(owner[off][0])}: its curve leaves the surface (by "
              f"{surface.closest_points(samples[off][:1]).distances[0]:.3g}, more than {tolerance:.3g}): "
              "the records do not belong to this surface")
    for side in sides:
        # Once, here: a curve that jumps between triangles is refused now, not at the first edit.
        try:
            side._path = locate_path(surface, side.curve)
        except CurveError as error:
            _fail(f"side {side.id}: {error}")
        side.length = side._path.length


def _quads(record: dict, where: str, surface) -> tuple:
    """A patch record's quads: interior points, triangles and problem, their shapes and numbers checked."""
    quads = _field(record, "quads", dict, where)
    interior = _points(_field(quads, "interior", list, f"{where}'s quads"), f"{where}'s quads: 'interior'",
                       minimum=0)
    triangles = _field(quads, "triangles", list, f"{where}'s quads")
    if not all(type(t) is int for t in triangles) or not all(0 <= t < surface.n_triangles for t in triangles):
        _fail(f"{where}'s quads: 'triangles' must be triangle ids of the surface (0 to {surface.n_triangles - 1})")
    if "problem" not in quads:
        _fail(f"{where}'s quads have no 'problem' (null when there is none)")
    problem = quads["problem"]
    if problem is not None and not isinstance(problem, str):
        _fail(f"{where}'s quads: 'problem' must be text or null")
    return interior, np.array(triangles, dtype=np.int64).reshape(-1), problem
