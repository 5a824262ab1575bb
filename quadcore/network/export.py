"""Writing quad meshes (OBJ, PLY) and files in general, atomically.

Every file is written to a temporary file in the destination's folder and
then moved over the destination with :func:`os.replace`, so a reader never
sees half a file and a failed write leaves the old file as it was.
"""

from __future__ import annotations

import errno
import io
import os
import secrets
import stat
from pathlib import Path

import numpy as np

from ..errors import QuadcoreError

__all__ = ["ExportError", "atomic_write_bytes", "write_obj", "write_ply", "write_mesh"]


class ExportError(QuadcoreError):
    """A mesh that cannot be written where or as asked; the file on disk is untouched."""


def atomic_write_bytes(path: str | os.PathLike, data: bytes) -> None:
    """Replace a file's content with ``data`` in one step.

    The file gets the permissions of the file it replaces, or those a new
    file gets under the process's umask (not the owner-only ones of a
    temporary file).

    Parameters
    ----------
    path : path-like
        Destination; its folder must exist.
    data : bytes

    Raises
    ------
    FileNotFoundError
        If the folder does not exist (naming the destination, not a temporary file).
    """
    path = Path(path)
    if not path.parent.is_dir():
        raise FileNotFoundError(errno.ENOENT, f"folder {str(path.parent)!r} does not exist", str(path))
    handle, temporary = _create_temporary(path)
    try:
        with os.fdopen(handle, "wb") as stream:
            try:
                os.fchmod(stream.fileno(), stat.S_IMODE(os.stat(path).st_mode) & 0o777)
            except OSError:
                pass  # no file to take the mode of (it keeps the umask's), or a filesystem without modes
            stream.write(data)
            stream.flush()
            os.fsync(stream.fileno())
        os.replace(temporary, path)
    except BaseException:
        _remove_if_present(temporary)
        raise


def _create_temporary(path: Path) -> tuple[int, str]:
    """A new hidden file beside ``path``, made with mode 0666 so that the kernel applies the umask.

    (``tempfile.mkstemp`` makes it 0600, and the mode stays with the file when it replaces ``path``.)
    """
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_BINARY", 0)
    for _ in range(100):
        name = str(path.parent / f".{path.name}.{secrets.token_hex(4)}.tmp")
        try:
            return os.open(name, flags, 0o666), name
        except FileExistsError:
            continue
    raise FileExistsError(errno.EEXIST, "no free temporary file name", str(path))


def _remove_if_present(path: str) -> None:
    """Remove a file if it is there (cleanup after a failed write)."""
    try:
        os.remove(path)
    except FileNotFoundError:
        pass


def _check(points, faces):
    points = np.asarray(points, dtype=np.float64)
    faces = np.asarray(faces, dtype=np.int64)
    if points.ndim != 2 or points.shape[1] != 3:
        raise ValueError(f"points must have shape (n, 3), got {points.shape}")
    if faces.ndim != 2 or (len(faces) and (faces.min() < 0 or faces.max() >= len(points))):
        raise ValueError("faces must be rows of vertex ids into points")
    return points, faces


def _write_rows(out: io.StringIO, line: str, rows: np.ndarray, block: int = 1 << 15) -> None:
    """Write each row of ``rows`` formatted by ``line`` (one ``%`` field per column, ending in a newline).

    One ``%`` operation per block of rows: ``np.savetxt`` formats row by row,
    three times slower on a large patch; blocks keep the Python numbers made
    for formatting to a few megabytes.
    """
    for start in range(0, len(rows), block):
        part = rows[start : start + block]
        out.write((line * len(part)) % tuple(part.ravel().tolist()))


def obj_bytes(points, faces) -> bytes:
    """The mesh as Wavefront OBJ text (1-based ids)."""
    points, faces = _check(points, faces)
    out = io.StringIO()
    out.write(f"# quadfill quad mesh: {len(points)} vertices, {len(faces)} faces\n")
    _write_rows(out, "v %.17g %.17g %.17g\n", points)
    if len(faces):
        _write_rows(out, "f" + " %d" * faces.shape[1] + "\n", faces + 1)
    return out.getvalue().encode("ascii")


def ply_bytes(points, faces, *, binary: bool = True) -> bytes:
    """The mesh as PLY (binary little-endian by default, or ASCII)."""
    points, faces = _check(points, faces)
    header = (
        "ply\n"
        f"format {'binary_little_endian' if binary else 'ascii'} 1.0\n"
        "comment quadfill quad mesh\n"
        f"element vertex {len(points)}\n"
        "property double x\nproperty double y\nproperty double z\n"
        f"element face {len(faces)}\n"
        "property list uchar int vertex_indices\n"
        "end_header\n"
    ).encode("ascii")
    if binary:
        vertex_block = points.astype("<f8").tobytes()
        record = np.dtype([("n", "u1"), ("ids", "<i4", (faces.shape[1],))])
        face_block = np.empty(len(faces), dtype=record)
        face_block["n"] = faces.shape[1]
        face_block["ids"] = faces
        return header + vertex_block + face_block.tobytes()
    out = io.StringIO()
    _write_rows(out, "%.17g %.17g %.17g\n", points)
    if len(faces):
        _write_rows(out, f"{faces.shape[1]}" + " %d" * faces.shape[1] + "\n", faces)
    return header + out.getvalue().encode("ascii")


def write_obj(path, points, faces) -> None:
    """Write a polygon mesh as OBJ, atomically."""
    atomic_write_bytes(path, obj_bytes(points, faces))


def write_ply(path, points, faces, *, binary: bool = True) -> None:
    """Write a polygon mesh as PLY, atomically."""
    atomic_write_bytes(path, ply_bytes(points, faces, binary=binary))


def write_mesh(path, points, faces, **options) -> None:
    """Write OBJ or PLY, chosen by the suffix of ``path``.

    Raises
    ------
    ExportError
        For any other suffix.
    OSError
        If the file cannot be written (:meth:`quadcore.QuadMesh.save` says
        it as an :class:`ExportError`).
    """
    suffix = Path(path).suffix.lower()
    if suffix == ".obj":
        write_obj(path, points, faces, **options)
    elif suffix == ".ply":
        write_ply(path, points, faces, **options)
    else:
        raise ExportError(f"cannot write {suffix!r} files; name the file with .obj or .ply")
