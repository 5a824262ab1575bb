"""Loops compiled to machine code (numba), for the walks over a few thousand triangles that a live edit makes.

A corner drag on a fine surface re-cuts a few patches of some thousand
triangles each.  Written with numpy, such a walk costs a few dozen calls per
step of a frontier, and numpy's price per call (about a microsecond) is then
most of an edit.  The same walk as a plain loop compiled by numba costs a few
nanoseconds a triangle.

numba is imported on a kernel's first call, not when quadcore is imported:
``python -m quadcore`` (one patch, no surface) and the editor's start do not
pay for it.  Compiled code is cached on disk beside the module (or in the
user's cache folder where that is read-only; where neither can be written,
each process compiles again, with a warning), so only a machine's first call
of a kernel compiles it (a fraction of a second to a few seconds); later
processes load it in milliseconds, after numba's own import (about 0.3 s).
:func:`warm_up` does all of that ahead of the first edit.  Setting
``NUMBA_DISABLE_JIT=1`` runs every kernel as the plain Python it is written
in (slow, but debuggable).
"""

from __future__ import annotations

import functools
import threading
import warnings

_LOCK = threading.Lock()
#: Every kernel defined, in the order their modules made them (see :func:`warm_up`).
KERNELS: list = []
_WARM = threading.Event()
_WARM_LOCK = threading.Lock()


def kernel(function):
    """Compile ``function`` in numba's nopython mode on its first call.

    The function is written in the subset of Python and numpy that numba
    compiles (loops over arrays, no Python objects).  The plain function
    stays reachable as ``.python``, so tests can check the compiled code
    against it.

    Parameters
    ----------
    function : callable

    Returns
    -------
    callable
        Called as ``function`` is; compiled and cached on its first call.
    """
    compiled = None

    @functools.wraps(function)
    def call(*args):
        nonlocal compiled
        if compiled is None:
            with _LOCK:
                if compiled is None:
                    compiled = _compile(function)
        return compiled(*args)

    def signatures() -> list:
        """The argument types the kernel has been compiled (or loaded from the cache) for so far."""
        # (With NUMBA_DISABLE_JIT the "compiled" function is the plain one, ready for any types.)
        return [] if compiled is None else list(getattr(compiled, "signatures", ["any"]))

    call.python = function
    call.signatures = signatures
    call.is_ready = lambda: bool(signatures())
    KERNELS.append(call)
    return call


def _compile(function):
    import numba

    try:
        return numba.njit(cache=True, nogil=True)(function)
    except RuntimeError as error:
        # No folder to cache in (a read-only install with no writable home, or code from no file):
        # compiled in every process instead, which costs its start seconds, not correctness.
        warnings.warn(f"quadfill's compiled loops cannot be cached ({error}); they are compiled anew in "
                      "every process: set NUMBA_CACHE_DIR to a writable folder to keep them", RuntimeWarning,
                      stacklevel=3)
        return numba.njit(nogil=True)(function)


def warm_up() -> None:
    """Compile (or load from the disk cache) the kernels a network's edits use, by building and editing a
    small network once per process.

    The editor calls it in the thread that loads a surface, so that the first drag does not wait for it:
    about 0.5 s when the cache holds the kernels, some 20 s on a machine's first run.
    """
    if _WARM.is_set():
        return
    with _WARM_LOCK:
        if _WARM.is_set():
            return
        import numpy as np

        from .builders import grid_network
        from .surface import Surface

        # A gently curved sheet of 2 x 24 x 24 triangles, a 2 x 2 grid on it, and its middle corner moved:
        # sides traced, regions cut and mapped, quads embedded, and the four patches around the moved
        # corner checked for overlaps (their pieces clipped against each other).
        n = 24
        x, y = np.meshgrid(np.linspace(-1.0, 1.0, n + 1), np.linspace(-1.0, 1.0, n + 1))
        points = np.column_stack([x.ravel(), y.ravel(), 0.1 * (x * x - y * y).ravel()])
        ids = np.arange((n + 1) * (n + 1)).reshape(n + 1, n + 1)
        a, b, c, d = ids[:-1, :-1].ravel(), ids[:-1, 1:].ravel(), ids[1:, 1:].ravel(), ids[1:, :-1].ravel()
        triangles = np.concatenate([np.column_stack([a, b, c]), np.column_stack([a, c, d])])
        network = grid_network(Surface(points, triangles), columns=2, rows=2, count=4, center=[0.0, 0.0, 0.0],
                               view=[0.0, 0.0, -1.0], up=[0.0, 1.0, 0.0], width=1.2, height=1.2)
        network.update()
        middle = min(network.corners, key=lambda c: float(np.linalg.norm(network.corner(c).position[:2])))
        target, _ = network.surface.project(network.corner(middle).position[None] + [0.07, 0.05, 0.0])
        network.move_corner(middle, target[0])
        network.update()
        # Restored from its records (a session opened, an undo): patches installed with their stored,
        # read-only points, which numba compiles for apart.
        type(network).from_dict(network.to_dict(), network.surface).update()
        _WARM.set()
