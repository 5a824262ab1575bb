"""Screenshot regression: the editor's renders against stored baselines.

Baselines live in ``tests/app/baselines/``. After an intended visual change,
rewrite them with ``QUADFILL_UPDATE_BASELINES=1 scripts/test tests/app -k
screenshot`` and look at every PNG before committing it.

Renders on llvmpipe without anti-aliasing are deterministic, so the
tolerance only absorbs driver-level noise; it is calibrated so that one
step of one side's count (a handful of quads moving) fails.
"""

from __future__ import annotations

import numpy as np
import pyvista as pv

from app_helpers import BASELINES, grab, lower_middle_patch, update_baselines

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
    w.editor.set_count(side, net.side(side).count + 2)
    changed = pv.compare_images(grab(w), image)
    assert changed > 10 * TOLERANCE, f"a count step changed the render by only {changed:.1f}"


def test_screenshot_odd_and_selected_patches(make_window, demo_files):
    _, session = demo_files
    w = make_window(session=session)
    net = w.doc.network
    patches = sorted(net.patches)
    # Make a band rectangle odd (warning fill, red sides) and select another.
    boundary = next(s for s in net.patch(patches[0]).sides if len(net.side_patches(s)) == 1)
    w.editor.set_count(boundary, net.side(boundary).count + 1)
    assert net.odd_patches()
    w.editor.select(("patch", patches[-1]))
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


def test_screenshot_labelled_sides(make_window, demo_files):
    """A selected patch carries its sides' counts in the viewport (issue 10, item 8)."""
    _, session = demo_files
    w = make_window(session=session)
    net = w.doc.network
    w.editor.select(("patch", lower_middle_patch(net)))
    from app import scene

    scene.home_view(w.viewport, net, render=True)
    image = grab(w)
    check_baseline(image, "labelled_sides")
    w.editor.select(None)
    assert pv.compare_images(grab(w), image) > TOLERANCE, "the labels do not show"


def test_screenshot_folded_patch(make_window, demo_files):
    """Folded quads are drawn as a problem, distinct from an odd patch (issue 10, item 11); so are the
    patches beside them, left and right, which now lie over each other."""
    _, session = demo_files
    w = make_window(session=session)
    net = w.doc.network
    net.move_corner(1, net.surface.project(np.array([[-0.2, -1.0, -0.2]]))[0][0])
    assert net.patch_mesh(1).n_folded > 0
    from app import scene

    scene.home_view(w.viewport, net, render=True)
    w.navigation.frame_points(net.patch_mesh(1).points)
    check_baseline(grab(w), "folded_patch")


def test_screenshot_alternative_pictures(qtbot):
    """The pictures of the pattern alternatives (issue 10, item 7), one row per set of sides."""
    import quadcore
    from PySide6.QtGui import QImage

    from app.pattern_icons import ICON_SIZE, layout_image

    rows = [[6, 3, 3, 4], [10, 2, 2, 2], [10, 5, 3], [3, 8, 3], [3, 12, 4, 3], [22, 22, 22, 22]]
    pictures = [[layout_image(a.build(), ICON_SIZE) for a in quadcore.alternatives(sides)] for sides in rows]
    width = max(len(r) for r in pictures) * ICON_SIZE
    sheet = np.full((len(rows) * ICON_SIZE, width, 3), 245, dtype=np.uint8)
    for i, row in enumerate(pictures):
        for j, image in enumerate(row):
            rgba = image.convertToFormat(QImage.Format_RGBA8888_Premultiplied)
            pixels = np.frombuffer(rgba.constBits(), dtype=np.uint8).reshape(ICON_SIZE, rgba.bytesPerLine() // 4, 4)
            pixels = pixels[:, :ICON_SIZE].astype(float)
            alpha = pixels[..., 3:4] / 255.0
            cell = sheet[i * ICON_SIZE:(i + 1) * ICON_SIZE, j * ICON_SIZE:(j + 1) * ICON_SIZE]
            # Premultiplied RGBA over a light background, as in the light inspector.
            cell[:] = np.clip(pixels[..., :3] + cell * (1.0 - alpha), 0, 255).astype(np.uint8)
    check_baseline(sheet, "alternative_pictures")
