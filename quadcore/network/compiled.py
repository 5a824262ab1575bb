"""Loops compiled to machine code (numba), for the walks over a few thousand triangles that a live edit makes.

A corner drag on a fine surface re-cuts a few patches of some thousand
triangles each.  Written with numpy, such a walk costs a few dozen calls per
step of a frontier, and numpy's price per call (about a microsecond) is then
most of an edit.  The same walk as a plain loop compiled by numba costs a few
nanoseconds a triangle.

numba is imported on a kernel's first call, not when quadcore is imported:
``python -m quadcore`` (one patch, no surface) and the editor's start do not
pay for it.  Compiled code is cached on disk beside the module (or in the
user's cache folder where that is read-only), so only a machine's first call
of a kernel compiles it (about a second); later processes load it in
milliseconds.  Setting ``NUMBA_DISABLE_JIT=1`` runs every kernel as the
plain Python it is written in (slow, but debuggable).
"""

from __future__ import annotations

import functools
import threading

_LOCK = threading.Lock()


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
                    import numba

                    compiled = numba.njit(cache=True, nogil=True)(function)
        return compiled(*args)

    call.python = function
    return call
