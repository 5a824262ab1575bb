"""Screenshot regression: the editor's renders against stored baselines.

Baselines live in ``tests/app/baselines/``. After an intended visual change,
rewrite them with ``QUADFILL_UPDATE_BASELINES=1 scripts/test tests/app -k
screenshot`` and look at every PNG before committing it.

Renders on llvmpipe without anti-aliasing are deterministic, so the
tolerance only absorbs driver-level noise; it is calibrated so that one
step of one side's count (a handful of quads moving) fails.
"""

from __future__ import annotations

import shutil

import numpy as np
import pytest
import pyvista as pv

from app_helpers import BASELINES, grab, update_baselines

#: vtkImageDifference error (pyvista.compare_images) allowed against a baseline.
#: A single count step on the demo gives well over 10x this (checked below).
TOLERANCE = 20.0


def check_baseline(image: np.ndarray, name: str) -> float:
    """Compare an RGB image with ``baselines/<name>.png`` and return the error."""
    path = BASELINES / f"{name}.png"
    if update_baselines():
        BASELINES.mkdir(parents=True, exist_ok=True)
        from PIL import Image  # pillow comes with matplotlib

        Image.fromarray(image).save(path)
        return 0.0
    assert path.is_file(), (f"no baseline {path.name}; create it with QUADFILL_UPDATE_BASELINES=1 "
                            "and look at it before committing")
    from PIL import Image

    expected = np.asarray(Image.open(path).convert("RGB"))
    assert expected.shape == image.shape, f"{name}: size {image.shape} != baseline {expected.shape}"
    error = pv.compare_images(image, expected)
    assert error <= TOLERANCE, f"{name}: image differs from its baseline (error {error:.1f} > {TOLERANCE})"
    return error


def test_screenshot_demo_session(make_window, demo_files):
    _, session = demo_files
    w = make_window(session=session)
    from app import scene

    scene.home_view(w.viewport, w.doc.network, render=True)
    image = grab(w)
    check_baseline(image, "demo_session")
    # The tolerance is meaningful: one count step is a real visual change.
    net = w.doc.network
    side = max(net.sides, key=lambda s: len(net.side_patches(s)))
    w.set_count(side, net.side(side).count + 2)
    changed = pv.compare_images(grab(w), image)
    assert changed > 10 * TOLERANCE, f"a count step changed the render by only {changed:.1f}"


def test_screenshot_odd_and_selected_patches(make_window, demo_files):
    _, session = demo_files
    w = make_window(session=session)
    net = w.doc.network
    patches = sorted(net.patches)
    # Make a band rectangle odd (warning fill, red sides) and select another.
    boundary = next(s for s in net.patch(patches[0]).sides if len(net.side_patches(s)) == 1)
    w.set_count(boundary, net.side(boundary).count + 1)
    assert net.odd_patches()
    w.select(("patch", patches[-1]))
    from app import scene

    scene.home_view(w.viewport, net, render=True)
    check_baseline(grab(w), "odd_and_selected")


def test_headless_render_matches_its_baseline(tmp_path, demo_files):
    from app.__main__ import main

    _, session = demo_files
    out = tmp_path / "shot.png"
    assert main(["render", str(session), "-o", str(out), "--size", "640x400"]) == 0
    from PIL import Image

    image = np.asarray(Image.open(out).convert("RGB"))
    assert image.shape == (400, 640, 3)
    check_baseline(image, "render_cli_demo")
