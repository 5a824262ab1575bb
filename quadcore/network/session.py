"""Saving and loading a whole patch network as versioned JSON.

A session file is an envelope (the format's name, its version, the surface's
path, relative to the session file when possible, and the SHA-256 of its
bytes) around the network's own data, :meth:`PatchNetwork.to_dict`: its
settings and every corner, side and patch with its id, count and fill (see
:mod:`quadcore.records` for the records and how they are checked).  The file
holds one record per line, so that it stays readable.

Version 2 (written since) stores every side's curve, and every patch whose
quads are up to date its quads, so opening a session neither traces the
sides again nor cuts and embeds the patches (together nearly all of building
a network); JSON floats round-trip exactly, so a loaded network produces bit
for bit the quads of the saved one, and edits it as the saved one would.
Version 1 files (no curves, no quads) still open: their sides are traced
from the corners, as when they were written.

Writing is atomic (:func:`quadcore.export.atomic_write_bytes`).  Loading
validates everything before building anything: a malformed, truncated,
wrong-version or mismatched-surface file raises :class:`SessionError` and
changes nothing, in memory or on disk.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

from ..errors import QuadcoreError
from .export import atomic_write_bytes
from .patch_network import NetworkError, PatchNetwork
from .records import ON_SURFACE_TOLERANCE
from .records import _field as record_field
from .surface import Surface, SurfaceError, file_sha256

__all__ = ["SessionError", "save_session", "load_session", "SESSION_FORMAT", "SESSION_VERSION",
           "READABLE_VERSIONS", "ON_SURFACE_TOLERANCE"]

SESSION_FORMAT = "quadfill-session"
#: The version written: 2 stores side curves and up-to-date quads.
SESSION_VERSION = 2
#: The versions read: 1 (sides traced again on opening) and 2.
READABLE_VERSIONS = (1, 2)


class SessionError(QuadcoreError):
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
    return {"format": SESSION_FORMAT, "version": SESSION_VERSION,
            "surface": {"path": surface_path, "sha256": surface.content_hash}, **network.to_dict()}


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
    try:
        return record_field(table, key, kind, where)
    except NetworkError as error:
        _fail(str(error))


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
    if data["version"] == 1:
        # Curves and quads were not stored yet (a field of that name is not
        # this quadfill's): the sides are traced from their corners.
        def without(key, records):
            return [{k: v for k, v in r.items() if k != key} if isinstance(r, dict) else r for r in records]
        data = {**data, "sides": without("curve", _field(data, "sides", list, "the session")),
                "patches": without("quads", _field(data, "patches", list, "the session"))}
    else:
        # With symmetry on, the mirror half's sides are stored without curves: they are their sources' reflections.
        mirrored = data.get("symmetry") is not None
        for k, side in enumerate(_field(data, "sides", list, "the session")):
            if not (mirrored and isinstance(side, dict) and "curve" not in side):
                _field(side, "curve", list, f"side #{k}")
    try:
        return PatchNetwork.from_dict(data, surface)
    except NetworkError as error:
        _fail(f"the session's network cannot be used: {error}")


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
