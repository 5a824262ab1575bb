"""What every quadrangulated patch must satisfy, checked independently of how it was built."""

from __future__ import annotations

import itertools

import numpy as np

import quadcore
from quadcore.topology import inspect_quad_mesh, signed_corner_areas, vertex_valences

def even_inputs(n: int, largest: int) -> list[tuple[int, ...]]:
    """Every ``n``-sided input with each side in 1..``largest`` and an even total."""
    return [s for s in itertools.product(range(1, largest + 1), repeat=n) if sum(s) % 2 == 0]


#: Irregular vertices of each pattern once every side is padded (pattern atlas, last table, and the
#: N-sided facts' "irregular once padded" column).
INTERIOR_IRREGULAR = {
    "rect-0": {},
    "rect-1": {3: 1, 5: 1},
    "rect-2": {3: 1, 5: 1},
    "rect-3": {3: 2, 5: 2},
    "rect-4": {3: 2, 5: 2},
    "tri-1": {3: 1},
    "tri-2": {3: 2, 5: 1},
    "tri-3": {3: 2, 5: 1},
    "digon-0": {3: 2},
    "digon-1": {3: 2},
    "pent-0": {5: 1},
    "pent-1": {5: 2, 3: 1},
    "pent-2": {5: 3, 3: 2},
    "pent-3": {5: 3, 3: 2},
    "hex-0": {5: 2},
    "hex-1": {5: 3, 3: 1},
    "hex-2": {5: 4, 3: 2},
    "hex-3": {5: 5, 3: 3},
}


def min_scaled_jacobian(patch) -> float:
    """Smallest scaled Jacobian over every corner of every quad of the planar layout."""
    z = patch.uv[:, 0] + 1j * patch.uv[:, 1]
    q = z[patch.faces]
    ahead, behind = q[:, (1, 2, 3, 0)] - q, q[:, (3, 0, 1, 2)] - q
    return float(((ahead.conj() * behind).imag / (np.abs(ahead) * np.abs(behind))).min())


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
    runs = [patch.side_vertices(side) for side in range(n)]
    for side, run in enumerate(runs):
        assert run.size - 1 == sides[side], (sides, side, run.size - 1)

    # Layout: every face counter-clockwise with positive area, no reflex corner;
    # corners on the reference corners, side vertices on their reference side.
    corners_cross = signed_corner_areas(patch.faces, patch.uv)
    assert corners_cross.min() > -1e-12, (sides, "flipped or reflex face corner in uv")
    q = patch.uv[patch.faces]
    following = q[:, (1, 2, 3, 0)]
    area = 0.5 * (q[..., 0] * following[..., 1] - following[..., 0] * q[..., 1]).sum(1)
    assert area.min() > 0, (sides, "face with no area in uv")
    polygon = quadcore.reference_polygon(n)
    assert np.abs(patch.uv[patch.corners] - polygon).max() < 1e-9
    bent = n not in (3, 4)  # a lens's sides, and a five- or six-sided patch's side with a flat vertex
    for side in range(n):
        a, b = polygon[side], polygon[(side + 1) % n]
        run = patch.uv[runs[side]]
        # Left of the line from a to b is inside; a bent side bulges out of it, never in.
        cross = (b - a)[0] * (run - a)[:, 1] - (b - a)[1] * (run - a)[:, 0]
        if bent:
            assert cross.max() < 1e-9, (sides, side, "side vertex inside its reference side's line")
        else:
            assert np.abs(cross).max() < 1e-9, (sides, side, "side vertex off its reference side")
    if bent:
        # The outline stays convex (the lens and a bent side are arcs through the coarse vertices).
        loop = patch.uv[patch.boundary]
        before, after = loop - np.roll(loop, 1, axis=0), np.roll(loop, -1, axis=0) - loop
        turn = before[:, 0] * after[:, 1] - before[:, 1] * after[:, 0]
        assert turn.min() > -1e-12, (sides, "the outline turns the wrong way")
        # No degenerate quad: a flat vertex (valence 2 on a side) sits where its side bends.
        assert min_scaled_jacobian(patch) > 1e-6, (sides, patch.pattern, "a quad with a straight angle")

    # Irregular vertices: the reported ones are exactly the mesh's.
    valence = vertex_valences(patch.faces, patch.n_vertices)
    regular = np.full(patch.n_vertices, 4)
    regular[patch.boundary] = 3
    regular[patch.corners] = 2
    actual = {int(v): int(valence[v]) for v in np.flatnonzero(valence != regular)}
    assert actual == {v.vertex: v.valence for v in patch.irregular}, sides

    expected = INTERIOR_IRREGULAR[patch.pattern]
    assert len(patch.irregular) == sum(expected.values()), (sides, patch.pattern, patch.irregular)
    if all(v.location == "interior" for v in patch.irregular):
        counts: dict[int, int] = {}
        for v in patch.irregular:
            counts[v.valence] = counts.get(v.valence, 0) + 1
        assert counts == expected, (sides, patch.pattern, counts)
    if default_controls and n in (3, 4) and padding_allows_all_interior(patch):
        assert all(v.location == "interior" for v in patch.irregular), (sides, patch.controls, patch.irregular)
