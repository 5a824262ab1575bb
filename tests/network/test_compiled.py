"""The compiled kernels: loaded only when an edit needs them, made ready by the warm-up for every edit, and
working where they cannot be cached."""

import os
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

from quadcore.network.compiled import kernel

DEMO_SESSION = Path(__file__).resolve().parents[2] / "assets" / "demo_session.json"


def _run(code: str, **environment) -> str:
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=600,
                          env={**os.environ, **environment}).stdout.strip()


def test_importing_quadcore_does_not_load_numba():
    # One-patch fills and the editor's start do not pay for the compiler.
    assert _run("import sys, quadcore; print('numba' in sys.modules)") == "False"


def test_the_warm_up_makes_every_kernel_ready():
    # A kernel the warm-up does not reach would compile on the editor's first drag instead.
    missing = _run("import quadcore\n"
                   "from quadcore.network import compiled\n"
                   "compiled.warm_up()\n"
                   "print([k.__name__ for k in compiled.KERNELS if not k.is_ready()], len(compiled.KERNELS))")
    assert missing.startswith("[] ") and int(missing.split()[-1]) >= 2


def test_after_the_warm_up_no_edit_of_a_real_session_compiles_anything():
    # Argument types the warm-up did not meet (read-only stored points, other integer widths) would be
    # compiled in the GUI thread, in the middle of a drag or an undo.
    new = _run("import numpy as np, quadcore\n"
               "from quadcore.network import compiled\n"
               "compiled.warm_up()\n"
               "before = {k.__name__: len(k.signatures()) for k in compiled.KERNELS}\n"
               f"net = quadcore.load_session({str(DEMO_SESSION)!r})\n"
               "net.update()\n"
               "for corner in list(net.corners)[:3]:\n"
               "    here = net.corner(corner).position\n"
               "    net.move_corner(corner, net.surface.project((here + 0.02 * net.surface.diagonal)[None])[0][0])\n"
               "    net.update()\n"
               "side = next(s for s in net.sides if len(net.side_patches(s)) == 2)\n"
               "net.set_count(side, net.side(side).count + 2)\n"
               "net.update()\n"
               "again = type(net).from_dict(net.to_dict(), net.surface)\n"
               "again.update()\n"
               "again.problems()\n"
               "print([k.__name__ for k in compiled.KERNELS if len(k.signatures()) != before[k.__name__]])")
    assert new == "[]"


def test_with_compiling_off_the_kernels_run_as_plain_python():
    # NUMBA_DISABLE_JIT, for a debugger: the same edits, every kernel counted ready.
    missing = _run("import quadcore\n"
                   "from quadcore.network import compiled\n"
                   "compiled.warm_up()\n"
                   "print([k.__name__ for k in compiled.KERNELS if not k.is_ready()])", NUMBA_DISABLE_JIT="1")
    assert missing == "[]"


def test_a_kernel_that_cannot_be_cached_is_compiled_anyway_with_a_warning():
    # Code from no file stands for a read-only install with no writable home: numba has nowhere to cache.
    namespace = {"kernel": kernel, "np": np}
    exec(compile("@kernel\ndef doubled(values):\n    return values * 2.0\n", "<no file>", "exec"), namespace)
    with pytest.warns(RuntimeWarning, match="cannot be cached.*NUMBA_CACHE_DIR"):
        result = namespace["doubled"](np.arange(3.0))
    np.testing.assert_array_equal(result, [0.0, 2.0, 4.0])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        np.testing.assert_array_equal(namespace["doubled"](np.ones(2)), [2.0, 2.0])  # warned once, not per call
