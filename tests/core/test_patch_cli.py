"""``python -m quadcore``: summary, OBJ and PNG output, one-line errors."""

import json
import subprocess
import sys

import numpy as np
import pytest

import quadcore


def run(*args):
    return subprocess.run([sys.executable, "-m", "quadcore", *map(str, args)], capture_output=True, text=True)


def test_summary_names_pattern_params_faces_and_irregular_vertices():
    result = run(10, 2, 2, 2)
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    assert "pattern: rect-3" in lines
    assert "params: alpha=3 pX=1 pY=1" in lines
    assert "faces: 16" in lines
    assert "irregular vertices: 4" in lines
    assert sum("valence" in line for line in lines) == 4


def test_json_output_matches_the_api():
    result = run(10, 5, 3, "--json")
    summary = json.loads(result.stdout)
    patch = quadcore.quadrangulate([10, 5, 3])
    assert summary["pattern"] == "tri-3" and summary["faces"] == patch.n_faces
    assert summary["params"] == patch.params
    assert sorted(v["valence"] for v in summary["irregular"]) == sorted(v.valence for v in patch.irregular)


def test_obj_holds_the_patch_with_uv_as_xy(tmp_path):
    path = tmp_path / "patch.obj"
    assert run(6, 2, 1, 1, "-o", path).returncode == 0
    vertices, faces = [], []
    for line in path.read_text().splitlines():
        if line.startswith("v "):
            vertices.append([float(x) for x in line.split()[1:]])
        elif line.startswith("f "):
            faces.append([int(x.split("/")[0]) - 1 for x in line.split()[1:]])
    patch = quadcore.quadrangulate([6, 2, 1, 1])
    assert np.allclose(np.array(vertices)[:, :2], patch.uv) and np.allclose(np.array(vertices)[:, 2], 0)
    assert np.array_equal(np.array(faces), patch.faces)


def test_ply_output_is_chosen_by_the_suffix(tmp_path):
    import pyvista

    path = tmp_path / "patch.ply"
    assert run(6, 2, 1, 1, "-o", path).returncode == 0
    assert path.read_bytes().startswith(b"ply\n")
    mesh, patch = pyvista.read(path), quadcore.quadrangulate([6, 2, 1, 1])
    assert np.allclose(mesh.points[:, :2], patch.uv) and mesh.n_cells == patch.n_faces


def test_no_mirrored_forces_the_unmirrored_placement():
    # The paper's rule mirrors [3, 5, 12]; unmirrored, another pattern fills it.
    default = json.loads(run(3, 5, 12, "--json").stdout)
    forced = json.loads(run(3, 5, 12, "--no-mirrored", "--json").stdout)
    assert default["mirrored"] is True and forced["mirrored"] is False
    assert forced == json.loads(run(3, 5, 12, "--json", "--pattern", forced["pattern"], "--no-mirrored").stdout)


def test_selection_quality_picks_the_fill_with_every_irregular_vertex_inside():
    paper = json.loads(run(30, 20, 10, "--json").stdout)
    quality = json.loads(run(30, 20, 10, "--selection", "quality", "--json").stdout)
    assert paper["pattern"] == "tri-1" and any(v["location"] != "interior" for v in paper["irregular"])
    assert quality["pattern"] == quadcore.quadrangulate([30, 20, 10], selection="quality").pattern
    assert all(v["location"] == "interior" for v in quality["irregular"])


def test_png_drawing_is_written(tmp_path):
    matplotlib = pytest.importorskip("matplotlib")  # noqa: F841 - a project dependency
    from matplotlib.image import imread

    path = tmp_path / "patch.png"
    assert run(13, 4, 4, 3, "--png", path).returncode == 0
    image = imread(path)
    assert image.shape[0] > 300 and image.shape[1] > 300
    # The paper's colours are there: blue valence-5 and orange valence-3 markers.
    rgb = image[..., :3]
    orange = (rgb[..., 0] > 0.9) & (np.abs(rgb[..., 1] - 0.5) < 0.1) & (rgb[..., 2] < 0.2)
    blue = (rgb[..., 2] > 0.7) & (rgb[..., 0] < 0.25) & (np.abs(rgb[..., 1] - 0.37) < 0.1)
    assert orange.sum() > 50 and blue.sum() > 50


def test_the_issues_pentagon_has_an_odd_total_and_says_so():
    result = run(5, 1, 1, 1, 1)  # 9 edges: no quad mesh has an odd boundary
    assert result.returncode == 2 and len(result.stderr.strip().splitlines()) == 1
    assert "add up to 9 edges, an odd number" in result.stderr
    lines = run(6, 1, 1, 1, 1).stdout.splitlines()
    assert "pattern: pent-2" in lines and "sides: 6 1 1 1 1" in lines and "irregular vertices: 5" in lines


def _marker_pixels(path):
    from matplotlib.image import imread

    rgb = imread(path)[..., :3]
    orange = (rgb[..., 0] > 0.9) & (np.abs(rgb[..., 1] - 0.5) < 0.1) & (rgb[..., 2] < 0.2)
    blue = (rgb[..., 2] > 0.7) & (rgb[..., 0] < 0.25) & (np.abs(rgb[..., 1] - 0.37) < 0.1)
    return int(orange.sum()), int(blue.sum())


@pytest.mark.parametrize(
    "sides, deficit, excess",
    [((12, 8), True, False), ((5, 4, 3), True, False), ((13, 4, 4, 3), True, True),
     ((10, 8, 6, 7, 9), False, True), ((8, 5, 3, 5, 3), True, True), ((9, 3, 2, 5, 7, 4), False, True)],
    ids=["two", "three", "four", "five", "five-3", "six"],
)
def test_every_shape_prints_its_summary_and_draws_its_png(tmp_path, sides, deficit, excess):
    path = tmp_path / "patch.png"
    result = run(*sides, "--png", path, "--json")
    assert result.returncode == 0, result.stderr
    summary, patch = json.loads(result.stdout), quadcore.quadrangulate(list(sides))
    assert (summary["pattern"], summary["faces"], summary["params"]) == (patch.pattern, patch.n_faces, patch.params)
    assert summary["control_steps"] == patch.control_steps
    # The paper's colours: orange for valence 3 (inside), blue for valence 5.
    orange, blue = _marker_pixels(path)
    assert (orange > 50) == deficit and (blue > 50) == excess, (orange, blue)


@pytest.mark.parametrize(
    "args, message",
    [
        ((10, 2, 2, 1), "odd number"),
        ((10, 2, "x", 2), "whole number"),
        ((4, 0, 2, 2), "at least 1"),
        ((2,), "2 to 6 sides"),
        ((2, 2, 2, 2, 2, 2, 2), "2 to 6 sides"),
        ((1, 1), "no quad mesh fills sides [1, 1]"),
        ((10, 4, 4, "--control", "alpha=9"), "valid values for these sides are 0..3"),
        ((10, 4, 4, "--control", "alpha"), "NAME=VALUE"),
        ((10, 2, 2, 2, "-o", "/nonexistent-dir/p.obj"), "cannot write /nonexistent-dir/p.obj"),
        ((4, -2, 2, 2), "side 1 has -2 edges"),
        ((10, 2, 2, 2, "-o", "p.stl"), "-o writes .obj or .ply files, got 'p.stl'"),
        ((10, 2, 2, 2, "--png", "p.jpg"), "ends in .png, got 'p.jpg'"),
        ((10, 4, 4, "--control", "alpha=1", "--control", "alpha=2"), "'alpha' is given twice"),
        # the command's own syntax too: argparse would print its usage text before the error
        ((), "the following arguments are required: sides"),
        ((10, 2, 2, 2, "--rotation", "x"), "invalid int value: 'x'"),
        ((10, 2, 2, 2, "--bogus"), "unrecognized arguments: --bogus"),
        ((10, 2, 2, 2, "--selection", "best"), "argument --selection: invalid choice: 'best'"),
        # huge counts and controls: were an OverflowError's traceback and exit 1
        ((10**24, 10**24), "at least a quarter as many quads as boundary edges"),
        ((10**16,) * 4 + (10**16 + 2,), "(quadcore.MAX_FACES)"),
        ((12, 8, "--control", f"y={10**23}"), "digon-0: y=a 24-digit number is out of range"),
        (("1" * 5000, 1), "an edge count has 5000 digits"),
        # an empty file name was taken as no file: nothing written, exit 0
        ((12, 8, "-o", ""), "-o writes .obj or .ply files, got ''"),
        ((12, 8, "--png", ""), "ends in .png, got ''"),
    ],
)
def test_bad_input_gives_one_line_and_a_non_zero_exit(args, message):
    result = run(*args)
    assert result.returncode == 2
    assert "Traceback" not in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1
    assert message in result.stderr and result.stderr.startswith("error: ")


@pytest.mark.parametrize("sides", [(3, 1), (1, 15), (12, 8), (5, 4, 3), (30, 20, 10), (13, 4, 4, 3), (10, 2, 2, 2),
                                   (10, 8, 6, 7, 9), (3, 2, 1, 1, 1), (9, 3, 2, 5, 7, 4)])
def test_every_side_label_sits_outside_the_patch_clear_of_its_outline(sides):
    from matplotlib.path import Path

    from quadcore.draw import label_anchors

    patch = quadcore.quadrangulate(list(sides))
    outline = patch.uv[np.append(patch.boundary, patch.boundary[0])]
    anchors = label_anchors(patch)
    # A 1-edge side of a two-sided patch had its label on the line (python -m quadcore 3 1 --png).
    assert not Path(outline).contains_points(anchors).any()
    start, run = outline[:-1], np.diff(outline, axis=0)
    for anchor in anchors:
        along = np.clip(((anchor - start) * run).sum(axis=1) / (run * run).sum(axis=1), 0.0, 1.0)
        assert np.linalg.norm(start + along[:, None] * run - anchor, axis=1).min() > 0.05, (sides, anchor)
