"""Saving and loading a whole patch network as versioned JSON.

A session file records the surface (its path, relative to the session file
when possible, and the SHA-256 of its bytes), the network settings, and every
corner, side and patch with its id, count and pattern controls.  Side curves
are not stored: they are traced again from the corners, deterministically, so
a loaded network produces exactly the quads of the saved one.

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
from .network import Corner, NetworkError, Patch, PatchNetwork, Side, _freeze_controls
from .surface import Surface, SurfaceError, file_sha256

__all__ = ["SessionError", "save_session", "load_session", "SESSION_FORMAT", "SESSION_VERSION"]

SESSION_FORMAT = "quadfill-session"
SESSION_VERSION = 1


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
        "sides": [{"id": s.id, "corners": [int(c) for c in s.corners], "count": int(s.count)}
                  for s in network._sides.values()],
        "patches": [{"id": p.id, "sides": [int(x) for x in p.sides], "forward": [bool(f) for f in p.forward], "controls": p.controls}
                    for p in network._patches.values()],
    }


def save_session(network: PatchNetwork, path: str | os.PathLike) -> None:
    """Write the network to a session file, atomically.

    Raises
    ------
    SessionError
        If the network cannot be written (its surface has no file, or a
        pattern control is not JSON data); the file on disk is untouched.
    """
    data = session_dict(network, path)
    try:
        text = json.dumps(data, indent=1, allow_nan=False)
    except (TypeError, ValueError) as error:
        raise SessionError(f"the network cannot be saved as JSON: {error}") from error
    atomic_write_bytes(path, text.encode("utf-8"))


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


def _whole(table, key, where, minimum=None) -> int:
    value = _field(table, key, int, where)
    if minimum is not None and value < minimum:
        _fail(f"{where}: {key!r} must be at least {minimum}, got {value}")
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
    if version != SESSION_VERSION or isinstance(version, bool):
        _fail(f"{source} has session version {version!r}; this quadfill reads version {SESSION_VERSION}")
    return data


def _records(data: dict, key: str, label: str):
    """``(where, id, record)`` for each record of a list, ids whole, at least 0 and unique."""
    seen = set()
    for k, record in enumerate(_field(data, key, list, "the session")):
        where = f"{label} #{k}"
        record_id = _whole(record, "id", where, minimum=0)
        if record_id in seen:
            _fail(f"{where}: id {record_id} appears twice")
        seen.add(record_id)
        yield where, record_id, record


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
    # Types here, for messages that name the field; values are PatchNetwork's to check.
    target = _field(data, "target_edge_length", (int, float), "the session")
    rounds = _whole(data, "smoothing_rounds", "the session")
    # Files from before quality-first fills chose by the paper's rule: they keep their quads.
    selection = _field(data, "selection", str, "the session") if "selection" in data else "paper"
    try:
        network = PatchNetwork(surface, target_edge_length=target, smoothing_rounds=rounds, selection=selection)
    except NetworkError as error:
        _fail(f"the session's settings cannot be used: {error}")
    tolerance = 1e-6 * surface.diagonal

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
        triangle = _whole(record, "triangle", where, minimum=0)
        if triangle >= surface.n_triangles:
            _fail(f"{where}: triangle {triangle} does not exist on the surface")
        if surface.closest_points(position).distances[0] > tolerance:
            _fail(f"{where} is not on the surface: the session does not belong to this surface")
        corners[corner_id] = Corner(corner_id, position, triangle)

    sides = {}
    for where, side_id, record in _records(data, "sides", "side"):
        ends = _field(record, "corners", list, where)
        if len(ends) != 2 or not all(isinstance(c, int) and not isinstance(c, bool) for c in ends):
            _fail(f"{where}: 'corners' must be two corner ids")
        if ends[0] == ends[1] or any(c not in corners for c in ends):
            _fail(f"{where}: 'corners' must name two different existing corners, got {ends}")
        if any(set(other_ends) == set(ends) for other_ends, _ in sides.values()):
            _fail(f"{where}: corners {ends} are joined twice")
        sides[side_id] = (tuple(ends), _whole(record, "count", where, minimum=1))

    patches = {}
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

    next_ids = _field(data, "next_ids", dict, "the session")
    for kind, table in (("corner", corners), ("side", sides), ("patch", patches)):
        value = _whole(next_ids, kind, "'next_ids'", minimum=0)
        if table and value <= max(table):
            _fail(f"'next_ids': {kind} {value} would reuse an existing id")
        network._next_id[kind] = value

    # Everything is consistent: build the network (curves traced anew).
    try:
        for corner in corners.values():
            network._corners[corner.id] = corner
            network._corner_sides[corner.id] = set()
        for side_id, (ends, count) in sides.items():
            curve = network._trace(corners[ends[0]].position, corners[ends[1]].position)
            network._sides[side_id] = Side(side_id, ends, count, curve, curve_length(curve))
            network._corner_sides[ends[0]].add(side_id)
            network._corner_sides[ends[1]].add(side_id)
            network._side_patches[side_id] = [p for p, _ in users[side_id]]
        for patch in patches.values():
            _freeze_controls(patch.controls)
            network._patches[patch.id] = patch
            network._stale.add(patch.id)
    except NetworkError as error:
        _fail(f"the session's network cannot be rebuilt: {error}")
    return network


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
    path = Path(path)
    try:
        text = path.read_bytes()
    except OSError as error:
        _fail(f"cannot read session file {str(path)!r}: {error}")
    data = _parse(text, f"session file {str(path)!r}")
    return network_from_session_dict(data, _resolve_surface(data, path, surface))
