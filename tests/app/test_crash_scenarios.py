"""Keyboard sequences that once crashed the editor (see ``crash_scenarios.py``).

Each runs in a child process, so a segmentation fault is reported as a
failing test with the child's last words instead of killing pytest.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

SCRIPT = Path(__file__).resolve().parent / "crash_scenarios.py"


@pytest.mark.parametrize("scenario", ["alternative_by_keyboard", "control_spinbox_keys", "count_spinbox_keys"])
def test_keyboard_sequence_does_not_kill_the_editor(scenario, tmp_path):
    env = dict(os.environ)
    env.pop("QT_QPA_PLATFORM", None)  # the child uses the same Xvfb display as this process
    result = subprocess.run([sys.executable, str(SCRIPT), scenario, str(tmp_path)], capture_output=True,
                            text=True, timeout=240, env=env)
    tail = "\n".join((result.stdout + result.stderr).strip().splitlines()[-25:])
    assert result.returncode == 0, f"{scenario} ended with status {result.returncode}:\n{tail}"
    assert f"{scenario}: survived" in result.stdout
