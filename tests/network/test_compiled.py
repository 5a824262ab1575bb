"""The compiled kernels: loaded only when an edit needs them, and all of them made ready by the warm-up."""

import subprocess
import sys


def _run(code: str) -> str:
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                          timeout=600).stdout.strip()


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
