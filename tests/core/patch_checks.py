"""What every quadrangulated patch must satisfy, checked independently of how it was built."""

from __future__ import annotations

import itertools

import numpy as np

import quadcore
from quadcore.topology import inspect_quad_mesh, signed_corner_areas, vertex_valences

def even_inputs(n: int, largest: int) -> list[tuple[int, ...]]:
    """Every ``n``-sided input with each side in 1..``largest`` and an even total."""
    return [s for s in itertools.product(range(1, largest + 1), repeat=n) if sum(s) % 2 == 0]


#: Irregular vertices of each pattern once every side is padded (pattern atlas, last table).
INTERIOR_IRREGULAR = {
    "rect-0": {},
    "rect-1": {3: 1, 5: 1},
    "rect-2": {3: 1, 5: 1},
    "rect-3": {3: 2, 5: 2},
    "rect-4": {3: 2, 5: 2},
    "tri-1": {3: 1},
    "tri-2": {3: 2, 5: 1},
    "tri-3": {3: 2, 5: 1},
}


def paper_pattern(sides) -> str:
    """The paper's selection rule, written out again from Section 2.2 for the tests."""
    n = len(sides)
    orders = [[sides[(j + r) % n] for j in range(n)] for r in range(n)]
    orders += [[sides[(r - j) % n] for j in range(n)] for r in range(n)]
    if n == 4:
        for b, r, t, l in orders:
            if b - t >= r - l >= 0:
                if b - t == r - l:
                    return "rect-0" if b == t else "rect-1"
                if b <= r + t + l:
                    return "rect-2"
                return "rect-3" if r == l else "rect-4"
    for b, r, l in orders:
        if b >= r >= l:
            if b <= r + l:
                return "tri-1"
            return "tri-2" if r == l else "tri-3"
    raise AssertionError("some order of the sides is always the paper's")


def padding_allows_all_interior(patch) -> bool:
    """Whether the counts leave room for a strip on every side that needs one.

    From the atlas: a side vertex goes inside with a strip along its side, a
    corner with strips along both of its sides.
    """
    p, name = patch.params, patch.pattern
    if name == "rect-0":
        return True
    if name == "rect-1":
        return p["pX"] >= 1 and p["pY"] >= 1  # corner T/L
    if name == "rect-2":
        return p["pX"] >= 1 and p["pY"] >= 2  # side vertex on B, corner R/T
    if name in ("rect-3", "rect-4"):
        return p["pX"] >= 2 and p["pY"] >= 1  # corners R/T and T/L
    b, r, l = patch.pattern_sides
    if name == "tri-1":
        return p["pB"] >= 1  # side vertex on B
    lo, hi = patch.control_ranges["alpha"]
    if name == "tri-2":
        return hi - lo >= 2  # alpha with pB >= 1 and pR, pL >= 1 (apex)
    return hi - lo >= 1  # tri-3: alpha with pR, pL >= 1 (apex)


def assert_valid_patch(patch, sides, *, default_controls: bool = True) -> None:
    """Quads only, manifold disk, exact side counts, no flipped face, pattern's irregular vertices.

    With ``default_controls``, also that the irregular vertices are all
    interior whenever the counts leave room for it.
    """
    n = len(sides)
    report = inspect_quad_mesh(patch.faces, patch.n_vertices)
    assert report.is_valid_disk, (sides, report.problems)
    loop = report.boundary_loops[0]
    start = int(np.flatnonzero(loop == patch.boundary[0])[0])
    assert np.array_equal(np.roll(loop, -start), patch.boundary), "boundary loop is not the mesh's CCW boundary"
    assert patch.boundary[0] == patch.corners[0]
    for side in range(n):
        run = patch.side_vertices(side)
        assert run.size - 1 == sides[side], (sides, side, run.size - 1)

    # Layout: every face counter-clockwise with positive area, no reflex corner;
    # corners on the reference corners, side vertices on their reference side.
    corners_cross = signed_corner_areas(patch.faces, patch.uv)
    assert corners_cross.min() > -1e-12, (sides, "flipped or reflex face corner in uv")
    q = patch.uv[patch.faces]
    area = 0.5 * (q[..., 0] * np.roll(q[..., 1], -1, 1) - np.roll(q[..., 0], -1, 1) * q[..., 1]).sum(1)
    assert area.min() > 0, (sides, "face with no area in uv")
    polygon = quadcore.reference_polygon(n)
    assert np.allclose(patch.uv[patch.corners], polygon)
    for side in range(n):
        a, b = polygon[side], polygon[(side + 1) % n]
        run = patch.uv[patch.side_vertices(side)]
        cross = (b - a)[0] * (run - a)[:, 1] - (b - a)[1] * (run - a)[:, 0]
        assert np.abs(cross).max() < 1e-9, (sides, side, "side vertex off its reference side")

    # Irregular vertices: the reported ones are exactly the mesh's.
    valence = vertex_valences(patch.faces, patch.n_vertices)
    regular = np.full(patch.n_vertices, 4)
    regular[patch.boundary] = 3
    regular[patch.corners] = 2
    actual = {int(v): int(valence[v]) for v in np.flatnonzero(valence != regular)}
    assert actual == {v.vertex: v.valence for v in patch.irregular}, sides

    expected = INTERIOR_IRREGULAR[patch.pattern]
    assert len(patch.irregular) == sum(expected.values()), (sides, patch.pattern, patch.irregular)
    if default_controls and padding_allows_all_interior(patch):
        assert all(v.location == "interior" for v in patch.irregular), (sides, patch.controls, patch.irregular)
        counts: dict[int, int] = {}
        for v in patch.irregular:
            counts[v.valence] = counts.get(v.valence, 0) + 1
        assert counts == expected, (sides, counts)
