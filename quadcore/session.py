"""Saving and loading a whole patch network as versioned JSON.

A session file records the surface (its path, relative to the session file
when possible, and the SHA-256 of its bytes), the network settings, and every
corner, side and patch with its id, count and pattern controls.

Version 2 (written since) also stores every side's curve, and every patch
whose quads are up to date its quads (interior vertices, the surface
triangle under each vertex, and its problem, if any), so opening a session
neither traces the sides again nor cuts and embeds the patches (together
nearly all of building a network); JSON floats round-trip exactly, so a
loaded network produces bit for bit the quads of the saved one, and edits
it as the saved one would.  Stored data is checked before use: curves
finite, on the surface and ending at their corners, each within
:data:`ON_SURFACE_TOLERANCE` of the surface's diagonal, and located on the
mesh.  Stored quads are used where they fit their patch's layout and lie
on the surface in their triangles; elsewhere (counts edited, a patch that
spans a hole) the patch is meshed again from its sides.  Version 1 files (no curves, no quads) still open: their sides
are traced from the corners, as when they were written.  The file holds one
record per line (corners, sides, patches), so that it stays readable.

Writing is atomic (:func:`quadcore.export.atomic_write_bytes`).  Loading
validates everything before building anything: a malformed, truncated,
wrong-version or mismatched-surface file raises :class:`SessionError` and
changes nothing, in memory or on disk.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

from .curves import curve_length
from .export import atomic_write_bytes
from .network import MAX_SIDE_COUNT, Corner, NetworkError, Patch, PatchMesh, PatchNetwork, Side, _freeze_controls
from .surface import MAX_COORDINATE, Surface, SurfaceError, file_sha256

__all__ = ["SessionError", "save_session", "load_session", "SESSION_FORMAT", "SESSION_VERSION",
           "READABLE_VERSIONS"]

SESSION_FORMAT = "quadfill-session"
#: The version written: 2 stores side curves.
SESSION_VERSION = 2
#: The versions read: 1 (sides traced again on opening) and 2.
READABLE_VERSIONS = (1, 2)

#: How far a stored corner or curve sample may lie from the surface (and a
#: curve's ends from its corners), relative to the surface's diagonal.
ON_SURFACE_TOLERANCE = 1e-6

#: Most points a stored side curve may have (a geodesic has one per mesh edge it crosses).
MAX_CURVE_SAMPLES = 1 << 20

#: Ids are kept below this, so that they fit the int64 arrays meshes carry them in.
MAX_ID = 2**63


class SessionError(ValueError):
    """A session file that cannot be loaded (or a network that cannot be saved)."""


def session_dict(network: PatchNetwork, session_path: str | os.PathLike | None = None) -> dict:
    """The network as the JSON-ready dictionary a session file holds.

    Parameters
    ----------
    network : PatchNetwork
        Its surface must have been loaded from a file.
    session_path : path-like, optional
        Where the session will be written; the surface path is stored
        relative to its folder when it can be.
    """
    if not isinstance(network, PatchNetwork):
        raise SessionError(f"a session saves a PatchNetwork, got {type(network).__name__}")
    surface = network.surface
    if surface.path is None or surface.content_hash is None:
        raise SessionError("the network's surface was not loaded from a file, so a session cannot refer to it")
    surface_path = str(surface.path)
    if session_path is not None:
        try:
            surface_path = os.path.relpath(surface.path, Path(session_path).resolve().parent)
        except ValueError:  # another drive on Windows
            pass
    return {
        "format": SESSION_FORMAT,
        "version": SESSION_VERSION,
        "surface": {"path": surface_path, "sha256": surface.content_hash},
        "target_edge_length": network.target_edge_length,
        "smoothing_rounds": network.smoothing_rounds,
        "selection": network.selection,
        "next_ids": dict(network._next_id),
        "corners": [{"id": c.id, "position": [float(x) for x in c.position], "triangle": int(c.triangle)}
                    for c in network._corners.values()],
        "sides": [{"id": s.id, "corners": [int(c) for c in s.corners], "count": int(s.count),
                   "curve": np.asarray(s.curve, dtype=np.float64).tolist()}
                  for s in network._sides.values()],
        "patches": [_patch_record(network, p) for p in network._patches.values()],
    }


def _patch_record(network: PatchNetwork, patch: Patch) -> dict:
    """A patch as a session record; with its quads when they are up to date.

    The quads are the interior vertices and the surface triangle under every
    vertex (the boundary ones are the side samples, made again from the
    stored curves), with the patch's problem, so that opening needs no
    region cut or embedding for it.
    """
    record = {"id": patch.id, "sides": [int(x) for x in patch.sides], "forward": [bool(f) for f in patch.forward],
              "controls": patch.controls}
    mesh = network._meshes.get(patch.id)
    if mesh is not None and patch.id not in network._stale:
        record["quads"] = {"interior": np.asarray(mesh.points[mesh.embedded.topology.interior], dtype=np.float64).tolist(),
                           "triangles": [int(t) for t in mesh.embedded.triangles],
                           "problem": network._problems.get(patch.id)}
    return record


def session_text(data: dict) -> str:
    """A session dictionary as the text of a session file: one line per setting and per record.

    Floats are written as Python's shortest repr, which reads back to the
    same bits.

    Raises
    ------
    SessionError
        If a value is not JSON data (a pattern control, say) or not finite.
    """
    def dump(value) -> str:
        return json.dumps(value, separators=(",", ":"), allow_nan=False)

    try:
        lines = []
        for key, value in data.items():
            if isinstance(value, list) and value:
                records = ",\n  ".join(dump(record) for record in value)
                lines.append(f" {dump(key)}: [\n  {records}\n ]")
            else:
                lines.append(f" {dump(key)}: {dump(value)}")
    except (TypeError, ValueError) as error:
        raise SessionError(f"the network cannot be saved as JSON: {error}") from error
    return "{\n" + ",\n".join(lines) + "\n}\n"


def save_session(network: PatchNetwork, path: str | os.PathLike) -> None:
    """Write the network to a session file (version :data:`SESSION_VERSION`), atomically.

    Raises
    ------
    SessionError
        If the network cannot be written (its surface has no file, a
        pattern control is not JSON data, the folder does not exist or the
        file cannot be written); the file on disk is untouched.
    """
    try:
        path = Path(path)
    except TypeError:
        raise SessionError(f"a session file is named by a path, got {path!r}") from None
    text = session_text(session_dict(network, path))
    if not path.parent.is_dir():
        raise SessionError(f"cannot save the session to {str(path)!r}: the folder {str(path.parent)!r} does not "
                           "exist; create it or choose another folder")
    try:
        atomic_write_bytes(path, text.encode("utf-8"))
    except OSError as error:
        raise SessionError(f"cannot write the session {str(path)!r}: {error.strerror or error}") from error


# ------------------------------------------------------------------ loading
def _fail(message: str):
    raise SessionError(message)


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


def _parse(text: bytes, source: str) -> dict:
    try:
        data = json.loads(text.decode("utf-8"))
    except UnicodeDecodeError as error:
        _fail(f"{source} is not a text file: {error}")
    except json.JSONDecodeError as error:
        _fail(f"{source} is not valid JSON (truncated or damaged?): {error}")
    except ValueError as error:  # e.g. a number longer than Python reads
        _fail(f"{source} holds a value this quadfill cannot read: {error}")
    except RecursionError:
        _fail(f"{source} is nested too deeply to be a session")
    if not isinstance(data, dict):
        _fail(f"{source} does not hold a session object")
    if data.get("format") != SESSION_FORMAT:
        _fail(f"{source} is not a quadfill session (format is {data.get('format')!r})")
    version = data.get("version")
    if version not in READABLE_VERSIONS or isinstance(version, bool):
        readable = " and ".join(str(v) for v in READABLE_VERSIONS)
        _fail(f"{source} has session version {version!r}; this quadfill reads versions {readable}")
    return data


def _records(data: dict, key: str, label: str):
    """``(where, id, record)`` for each record of a list, ids whole, at least 0 and unique."""
    seen = set()
    for k, record in enumerate(_field(data, key, list, "the session")):
        where = f"{label} #{k}"
        record_id = _whole(record, "id", where, minimum=0, maximum=MAX_ID - 1, limit_name="2**63 - 1 (below 2**63)")
        if record_id in seen:
            _fail(f"{where}: id {record_id} appears twice")
        seen.add(record_id)
        yield where, record_id, record


def _curve(record: dict, where: str) -> np.ndarray:
    """A side record's stored curve as an ``(m, 3)`` array: its shape and numbers checked, not its geometry."""
    return _points(_field(record, "curve", list, where), f"{where}: 'curve'", minimum=2)


def _points(values: list, what: str, minimum: int) -> np.ndarray:
    """Stored points as an ``(m, 3)`` float array: a list of ``minimum`` to :data:`MAX_CURVE_SAMPLES` points."""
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
        # true/false and whole numbers pass numpy's conversion; a written file holds floats only.
        _fail(f"{what} must hold decimal numbers only (the file was edited or damaged)")
    array = array.astype(np.float64)
    if not np.isfinite(array).all() or np.abs(array).max() > MAX_COORDINATE:
        _fail(f"{what} must be finite, within {MAX_COORDINATE:g}")
    return array


def _check_curves(sides: dict, corners: dict, surface: Surface, tolerance: float) -> None:
    """Refuse stored curves that leave the surface or do not end at their corners."""
    if not sides:
        return
    wheres = {}
    for side_id, (ends, _, curve) in sides.items():
        start, end = corners[ends[0]].position, corners[ends[1]].position
        if np.linalg.norm(curve[0] - start) > tolerance or np.linalg.norm(curve[-1] - end) > tolerance:
            _fail(f"side {side_id}: its curve does not run from corner {ends[0]} to corner {ends[1]}")
        wheres[side_id] = len(curve)
    samples = np.concatenate([curve for _, _, curve in sides.values()])
    off = surface.closest_points(samples).distances > tolerance
    if off.any():
        owner = np.repeat(list(sides), list(wheres.values()))
        _fail(f"side {int(owner[off][0])}: its curve leaves the surface (by "
              f"{surface.closest_points(samples[off][:1]).distances[0]:.3g}, more than {tolerance:.3g}): "
              "the session does not belong to this surface")


def _resolve_surface(data: dict, session_path: Path, surface: Surface | None) -> Surface:
    record = _field(data, "surface", dict, "the session")
    stored_path = _field(record, "path", str, "the surface record")
    digest = _field(record, "sha256", str, "the surface record")
    if surface is not None:
        if surface.content_hash != digest:
            _fail(f"the given surface is not the session's surface (content hash {surface.content_hash!r}, "
                  f"the session expects {digest!r})")
        return surface
    candidate = Path(stored_path)
    if not candidate.is_absolute():
        candidate = session_path.resolve().parent / candidate
    if not candidate.is_file():
        _fail(f"the session's surface {stored_path!r} is not there (looked for {str(candidate)!r})")
    if file_sha256(candidate) != digest:
        _fail(f"the surface file {str(candidate)!r} has changed since the session was saved "
              "(its content hash differs)")
    try:
        return Surface.load(candidate)
    except SurfaceError as error:
        _fail(f"the session's surface cannot be read: {error}")


def network_from_session_dict(data: dict, surface: Surface) -> PatchNetwork:
    """Build a network from a session dictionary (already checked for format and version).

    Raises
    ------
    SessionError
        On any inconsistency; nothing outside the new network is touched.
    """
    version = _field(data, "version", int, "the session")
    if version not in READABLE_VERSIONS:
        _fail(f"the session has version {version}; this quadfill reads versions "
              + " and ".join(str(v) for v in READABLE_VERSIONS))
    # Types here, for messages that name the field; values are PatchNetwork's to check.
    # (Settings a later version adds are read here too, with the value a
    # version-1 file means when it has none.)
    target = _field(data, "target_edge_length", (int, float), "the session")
    rounds = _whole(data, "smoothing_rounds", "the session")
    # Files from before quality-first fills chose by the paper's rule: they keep their quads.
    selection = _field(data, "selection", str, "the session") if "selection" in data else "paper"
    try:
        network = PatchNetwork(surface, target_edge_length=target, smoothing_rounds=rounds, selection=selection)
    except NetworkError as error:
        _fail(f"the session's settings cannot be used: {error}")
    tolerance = ON_SURFACE_TOLERANCE * surface.diagonal

    corners = {}
    for where, corner_id, record in _records(data, "corners", "corner"):
        position = _field(record, "position", list, where)
        if len(position) != 3 or not all(isinstance(x, (int, float)) and not isinstance(x, bool)
                                         for x in position):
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
        corners[corner_id] = (where, Corner(corner_id, position, triangle))
    if corners:
        positions = np.array([corner.position for _, corner in corners.values()])
        off = np.flatnonzero(surface.closest_points(positions).distances > tolerance)
        if len(off):
            where = list(corners.values())[off[0]][0]
            _fail(f"{where} is not on the surface: the session does not belong to this surface")
    corners = {corner_id: corner for corner_id, (_, corner) in corners.items()}

    sides = {}
    joined = set()
    for where, side_id, record in _records(data, "sides", "side"):
        ends = _field(record, "corners", list, where)
        if len(ends) != 2 or not all(isinstance(c, int) and not isinstance(c, bool) for c in ends):
            _fail(f"{where}: 'corners' must be two corner ids")
        if ends[0] == ends[1] or any(c not in corners for c in ends):
            _fail(f"{where}: 'corners' must name two different existing corners, got {ends}")
        if frozenset(ends) in joined:
            _fail(f"{where}: corners {ends} are joined twice")
        joined.add(frozenset(ends))
        count = _whole(record, "count", where, minimum=1, maximum=MAX_SIDE_COUNT,
                       limit_name=f"{MAX_SIDE_COUNT:,} (quadcore.network.MAX_SIDE_COUNT)")
        curve = _curve(record, where) if version >= 2 else None
        sides[side_id] = (tuple(ends), count, curve)
    if version >= 2:
        _check_curves(sides, corners, surface, tolerance)

    patches = {}
    stored_quads = {}
    users = {s: [] for s in sides}
    for where, patch_id, record in _records(data, "patches", "patch"):
        loop = _field(record, "sides", list, where)
        forward = _field(record, "forward", list, where)
        controls = _field(record, "controls", dict, where)
        if not all(isinstance(s, int) and not isinstance(s, bool) and s in sides for s in loop):
            _fail(f"{where}: 'sides' must name existing sides, got {loop}")
        if len(loop) not in (3, 4) or len(forward) != len(loop) or len(set(loop)) != len(loop):
            _fail(f"{where}: a patch has 3 or 4 different sides, each with a direction")
        if not all(isinstance(f, bool) for f in forward):
            _fail(f"{where}: 'forward' must be true or false for every side")
        ends = [sides[s][0] if f else sides[s][0][::-1] for s, f in zip(loop, forward)]
        if any(ends[i][1] != ends[(i + 1) % len(ends)][0] for i in range(len(ends))) \
                or len({e[0] for e in ends}) != len(ends):
            _fail(f"{where}: its sides do not form a closed loop of distinct corners")
        for s, f in zip(loop, forward):
            if len(users[s]) >= 2 or any(other_forward == f for _, other_forward in users[s]):
                _fail(f"{where}: side {s} would border more than two patches, or two patches on the same side")
            users[s].append((patch_id, f))
        patches[patch_id] = Patch(patch_id, tuple(loop), tuple(forward), dict(controls))
        if version >= 2 and "quads" in record:
            stored_quads[patch_id] = _quads(record, where, surface)

    next_ids = _field(data, "next_ids", dict, "the session")
    for kind, table in (("corner", corners), ("side", sides), ("patch", patches)):
        value = _whole(next_ids, kind, "'next_ids'", minimum=0, maximum=MAX_ID - 1,
                       limit_name="2**63 - 1 (below 2**63)")
        if table and value <= max(table):
            _fail(f"'next_ids': {kind} {value} would reuse an existing id")
        network._next_id[kind] = value

    # Everything is consistent: build the network (version 1: curves traced anew).
    try:
        for corner in corners.values():
            network._corners[corner.id] = corner
            network._corner_sides[corner.id] = set()
        for side_id, (ends, count, curve) in sides.items():
            if curve is None:
                path = network._trace_path(corners[ends[0]].position, corners[ends[1]].position)
                network._sides[side_id] = Side(side_id, ends, count, path.points, path.length, _path=path)
            else:
                side = network._sides[side_id] = Side(side_id, ends, count, curve, curve_length(curve))
                # The mesh elements under a stored curve, found once: a curve
                # that jumps between triangles is refused here, not at the first edit.
                network._side_path(side)
            network._corner_sides[ends[0]].add(side_id)
            network._corner_sides[ends[1]].add(side_id)
            network._side_patches[side_id] = [p for p, _ in users[side_id]]
        for patch in patches.values():
            _freeze_controls(patch.controls)
            network._patches[patch.id] = patch
            network._stale.add(patch.id)
    except NetworkError as error:
        _fail(f"the session's network cannot be rebuilt: {error}")
    _install_quads(network, stored_quads, surface, tolerance)
    return network


def _quads(record: dict, where: str, surface: Surface) -> tuple:
    """A patch record's stored quads: interior points, triangles and problem, their shapes and numbers checked."""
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


def _install_quads(network: PatchNetwork, stored: dict, surface: Surface, tolerance: float) -> None:
    """Give the patches their stored quads where those fit their layout and lie on the surface in their triangles.

    Stored quads are derived data: where they do not fit (counts edited,
    another surface, a patch spanning a hole whose quads leave the surface
    by design), the patch is left out of date and is meshed again from its
    sides, which are checked already.
    """
    from .curves import barycentric
    from .embed import _embedded
    from .errors import InvalidSides

    fitting = []
    for patch_id, (interior, triangles, problem) in stored.items():
        patch = network._patches[patch_id]
        counts = [network._sides[s].count for s in patch.sides]
        try:
            topology = None if sum(counts) % 2 else network._topology(counts, patch.controls)
        except (InvalidSides, TypeError):
            topology = None
        if topology is None or len(interior) != len(topology.interior) or len(triangles) != topology.n_vertices:
            continue
        points = np.empty((topology.n_vertices, 3))
        try:
            for ids, s, f in zip(topology.side_vertices, patch.sides, patch.forward):
                side_points = network._side_samples(network._sides[s])[0]
                points[ids] = side_points if f else side_points[::-1]
        except NetworkError as error:
            _fail(f"the session's network cannot be rebuilt: {error}")
        points[topology.interior] = interior
        fitting.append((patch_id, topology, points, triangles, problem))
    if not fitting:
        return
    # Every vertex on the surface, and in (the closure of) the triangle stored for it.
    points = np.concatenate([f[2] for f in fitting])
    triangles = np.concatenate([f[3] for f in fitting])
    on = surface.closest_points(points).distances <= tolerance
    with np.errstate(invalid="ignore"):
        on &= (barycentric(points, surface.points[surface.triangles[triangles]]) >= -1e-6).all(axis=1)
    ends = np.cumsum([len(f[2]) for f in fitting])
    for (patch_id, topology, points, triangles, problem), end in zip(fitting, ends):
        if not on[end - len(points):end].all():
            continue
        points.setflags(write=False)
        network._meshes[patch_id] = PatchMesh(patch_id, _embedded(topology, points, triangles, surface))
        if problem is not None:
            network._problems[patch_id] = problem
        network._stale.discard(patch_id)


def load_session(path: str | os.PathLike, surface: Surface | None = None) -> PatchNetwork:
    """Read a session file into a new :class:`PatchNetwork`.

    Parameters
    ----------
    path : path-like
    surface : Surface, optional
        The surface, if already loaded; it must have the content hash the
        session records.  By default the session's surface file is loaded
        (and must still have that hash).

    Returns
    -------
    PatchNetwork
        A new network; no existing object is changed.

    Raises
    ------
    SessionError
        For an unreadable, malformed, truncated, wrong-version or
        mismatched-surface file.
    """
    try:
        path = Path(path)
    except TypeError:
        _fail(f"a session file is named by a path, got {path!r}")
    if surface is not None and not isinstance(surface, Surface):
        _fail(f"the surface given must be a quadcore.Surface (Surface.load(path)), got {type(surface).__name__}")
    try:
        text = path.read_bytes()
    except OSError as error:
        _fail(f"cannot read session file {str(path)!r}: {error}")
    data = _parse(text, f"session file {str(path)!r}")
    return network_from_session_dict(data, _resolve_surface(data, path, surface))
