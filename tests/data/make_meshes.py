"""Generate the synthetic test meshes in ``tests/data/``: thin walls, a folded sheet, two fingers, a sheet with a hole.

Each is built to break a projection onto "the closest point anywhere": two
sheets of surface closer to each other than a patch is wide.  The geometry is
known exactly (cylinders, planes, capsules), so a test can check which sheet
every vertex lies on by its distance to the sheet's analytic shape.  Vertices
are jittered along the surface (never off it) so the triangulations are
irregular, as a scan's are; a fixed seed keeps the files the same from run to
run.

| file | shape |
| --- | --- |
| ``thin_cylinder.ply`` | a closed tube, outer radius 1, wall 0.02 (2%), height 2, rims flat |
| ``folded_sheet.ply`` | an open sheet folded flat on itself: two 2 x 2 layers 0.02 apart (1% of its size), joined by a half-cylinder bend |
| ``two_fingers.ply`` | two closed capsules (radius 0.5, length 3) side by side, 0.03 apart |
| ``holed_sheet.ply`` | an open, gently wavy 2 x 2 sheet with a round hole of radius 0.15 in its middle |
| ``symmetric_bunny.ply`` | the scanned bunny cut at x = -0.0267 and mirrored: exactly symmetric, with its holes and noise |

Run ``python tests/data/make_meshes.py`` to rewrite them.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent

#: Thin cylinder.
CYLINDER_RADIUS, CYLINDER_WALL, CYLINDER_HEIGHT = 1.0, 0.02, 2.0
#: Folded sheet: layers at z = 0 and z = FOLD_GAP, x in [0, FOLD_LENGTH], y in [0, FOLD_WIDTH]; bend at x = FOLD_LENGTH.
FOLD_GAP, FOLD_LENGTH, FOLD_WIDTH = 0.02, 2.0, 2.0
#: Two fingers: capsules along y, axes at x = +-(FINGER_RADIUS + FINGER_GAP / 2), z = 0.
FINGER_RADIUS, FINGER_LENGTH, FINGER_GAP = 0.5, 3.0, 0.03
#: Holed sheet: z = HOLE_WAVE * sin(x) * cos(y) over [-1, 1]^2 minus a disk of HOLE_RADIUS about the origin.
HOLE_WAVE, HOLE_RADIUS = 0.1, 0.15


def _grid_faces(rows: int, columns: int, wrap: bool, rng) -> np.ndarray:
    """Triangles of a (rows + 1) x (columns [+ 1]) vertex grid, each cell split along a random diagonal."""
    stride = columns if wrap else columns + 1
    faces = []
    for j in range(rows):
        for i in range(columns):
            a = j * stride + i
            b = j * stride + (i + 1) % stride if wrap else a + 1
            c, d = b + stride, a + stride
            if rng.random() < 0.5:
                faces += [[a, b, c], [a, c, d]]
            else:
                faces += [[a, b, d], [b, c, d]]
    return np.array(faces, dtype=np.int64)


def _jitter(n: int, amount: float, rng) -> np.ndarray:
    return (rng.random(n) - 0.5) * amount


def _tube(radius, z0, z1, around, up, outward, rng):
    """Points and faces of an open cylinder wall; normals outward (away from the axis) or inward."""
    angles = np.arange(around) * 2 * np.pi / around
    heights = np.linspace(z0, z1, up + 1)
    a = np.tile(angles, up + 1) + _jitter(around * (up + 1), 0.6 * 2 * np.pi / around, rng)
    h = np.repeat(heights, around)
    inner_rows = slice(around, around * up)
    h[inner_rows] += _jitter(around * (up - 1), 0.6 * (z1 - z0) / up, rng)
    points = np.column_stack([radius * np.cos(a), radius * np.sin(a), h])
    faces = _grid_faces(up, around, True, rng)
    return points, (faces if outward else faces[:, ::-1])


def _annulus(inner, outer, z, around, facing_up, rng):
    """A flat ring joining two circles of ``around`` points each (one row of cells)."""
    angles = np.arange(around) * 2 * np.pi / around
    points = np.vstack([np.column_stack([inner * np.cos(angles), inner * np.sin(angles), np.full(around, z)]),
                        np.column_stack([outer * np.cos(angles), outer * np.sin(angles), np.full(around, z)])])
    faces = _grid_faces(1, around, True, rng)  # around, then outwards: facing down
    return points, (faces[:, ::-1] if facing_up else faces)


def _merge(parts):
    points, faces, offset = [], [], 0
    for p, f in parts:
        points.append(p)
        faces.append(f + offset)
        offset += len(p)
    return np.vstack(points), np.vstack(faces)


def _weld_exact(points, faces, decimals=12):
    keys = np.round(points, decimals)
    unique, first, inverse = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    return points[first], inverse.ravel()[faces]


def thin_cylinder(rng):
    around, up = 120, 24
    outer = _tube(CYLINDER_RADIUS, 0.0, CYLINDER_HEIGHT, around, up, True, rng)
    inner = _tube(CYLINDER_RADIUS - CYLINDER_WALL, 0.0, CYLINDER_HEIGHT, around, up, False, rng)
    # The rims meet the walls' first and last rows: put those back on exact angles so they weld.
    angles = np.arange(around) * 2 * np.pi / around
    for points, radius in ((outer[0], CYLINDER_RADIUS), (inner[0], CYLINDER_RADIUS - CYLINDER_WALL)):
        for row in (0, up):
            points[row * around:(row + 1) * around, :2] = radius * np.column_stack([np.cos(angles), np.sin(angles)])
    top = _annulus(CYLINDER_RADIUS - CYLINDER_WALL, CYLINDER_RADIUS, CYLINDER_HEIGHT, around, True, rng)
    bottom = _annulus(CYLINDER_RADIUS - CYLINDER_WALL, CYLINDER_RADIUS, 0.0, around, False, rng)
    return _weld_exact(*_merge([outer, inner, top, bottom]))


def _sheet(nx, ny, x0, x1, y0, y1, rng, jitter=0.6):
    xs = np.linspace(x0, x1, nx + 1)
    ys = np.linspace(y0, y1, ny + 1)
    x, y = np.meshgrid(xs, ys)
    x, y = x.ravel().copy(), y.ravel().copy()
    inner = (x > x0) & (x < x1) & (y > y0) & (y < y1)
    x[inner] += _jitter(int(inner.sum()), jitter * (x1 - x0) / nx, rng)
    y[inner] += _jitter(int(inner.sum()), jitter * (y1 - y0) / ny, rng)
    return x, y, _grid_faces(ny, nx, False, rng)


def folded_sheet(rng):
    n = 40
    x, y, faces = _sheet(n, n, 0.0, FOLD_LENGTH, 0.0, FOLD_WIDTH, rng)
    lower = (np.column_stack([x, y, np.zeros_like(x)]), faces)
    upper = (np.column_stack([x, y, np.full_like(x, FOLD_GAP)]), faces[:, ::-1])
    # The bend: a half cylinder of radius FOLD_GAP / 2 about the line x = FOLD_LENGTH, z = FOLD_GAP / 2.
    steps = 6
    angles = np.linspace(-np.pi / 2, np.pi / 2, steps + 1)
    ys = np.linspace(0.0, FOLD_WIDTH, n + 1)
    a, yy = np.meshgrid(angles, ys, indexing="ij")
    bend_points = np.column_stack([FOLD_LENGTH + 0.5 * FOLD_GAP * np.cos(a.ravel()), yy.ravel(),
                                   0.5 * FOLD_GAP + 0.5 * FOLD_GAP * np.sin(a.ravel())])
    bend_faces = _grid_faces(steps, n, False, rng)
    bend = (bend_points, bend_faces[:, ::-1])
    return _weld_exact(*_merge([lower, upper, bend]))


def _capsule(center_x, rng, around=48, along=36, cap=12):
    """A closed capsule along y; returns points and outward faces."""
    half = 0.5 * FINGER_LENGTH - FINGER_RADIUS
    # Profile: (radius, y) from the bottom pole to the top pole.
    cap_angles = np.linspace(-np.pi / 2, 0, cap + 1)[1:]
    profile = [(FINGER_RADIUS * np.cos(t), -half + FINGER_RADIUS * np.sin(t)) for t in cap_angles]
    profile += [(FINGER_RADIUS, y) for y in np.linspace(-half, half, along + 1)[1:-1]]
    profile += [(FINGER_RADIUS * np.cos(t), half - FINGER_RADIUS * np.sin(t)) for t in cap_angles[::-1]]
    angles = np.arange(around) * 2 * np.pi / around
    rows = []
    for k, (r, y) in enumerate(profile):
        a = angles + (0.3 * (rng.random(around) - 0.5) * 2 * np.pi / around if 0 < k < len(profile) - 1 else 0)
        rows.append(np.column_stack([center_x + r * np.cos(a), np.full(around, y), r * np.sin(a)]))
    points = np.vstack(rows + [[[center_x, -0.5 * FINGER_LENGTH, 0.0]], [[center_x, 0.5 * FINGER_LENGTH, 0.0]]])
    faces = list(_grid_faces(len(profile) - 1, around, True, rng)[:, ::-1])
    bottom, top = len(points) - 2, len(points) - 1
    last = (len(profile) - 1) * around
    for i in range(around):
        j = (i + 1) % around
        faces.append([bottom, i, j])
        faces.append([top, last + j, last + i])
    return points, np.array(faces, dtype=np.int64)


def two_fingers(rng):
    offset = FINGER_RADIUS + 0.5 * FINGER_GAP
    return _merge([_capsule(-offset, rng), _capsule(offset, rng)])


def holed_sheet(rng):
    # Polar rings around the hole out to the square, mapped so the outer ring is the square's border.
    around, rings = 64, 24
    angles = np.arange(around) * 2 * np.pi / around
    points = []
    for k in range(rings + 1):
        s = k / rings
        direction = np.column_stack([np.cos(angles), np.sin(angles)])
        square = direction / np.abs(direction).max(axis=1, keepdims=True)
        ring = (1 - s) * HOLE_RADIUS * direction + s * square
        if 0 < k < rings:
            ring = ring * (1 + _jitter(around, 0.4 / rings, rng))[:, None]
        points.append(ring)
    xy = np.vstack(points)
    z = HOLE_WAVE * np.sin(xy[:, 0]) * np.cos(xy[:, 1])
    faces = _grid_faces(rings, around, True, rng)[:, ::-1]  # around, then outwards: reversed to face up
    return np.column_stack([xy, z]), faces


#: Symmetric bunny: the scanned bunny's half above x = SYMMETRY_X, and its mirror image.
SYMMETRY_X = -0.0267


def symmetric_bunny(rng):
    """A scan that is exactly mirror symmetric: the half of the Stanford bunny on one side of x = SYMMETRY_X,
    cut along the plane, and its reflection, welded on the plane (its holes and scan noise kept)."""
    import pyvista as pv

    bunny = pv.read(HERE / "stanford-bunny.obj").triangulate().clean()
    half = bunny.clip(normal=(-1.0, 0.0, 0.0), origin=(SYMMETRY_X, 0.0, 0.0)).extract_surface().triangulate()
    points = np.array(half.points, dtype=np.float64)
    faces = half.faces.reshape(-1, 4)[:, 1:].astype(np.int64)
    # The cut's vertices exactly on the plane, so that the two halves share them.
    points[np.abs(points[:, 0] - SYMMETRY_X) < 1e-7, 0] = SYMMETRY_X
    mirrored = points.copy()
    mirrored[:, 0] = 2.0 * SYMMETRY_X - mirrored[:, 0]
    points, faces = _merge([(points, faces), (mirrored, faces[:, ::-1])])
    return _weld_exact(points, faces)


MESHES = {
    "thin_cylinder.ply": thin_cylinder,
    "folded_sheet.ply": folded_sheet,
    "two_fingers.ply": two_fingers,
    "holed_sheet.ply": holed_sheet,
    "symmetric_bunny.ply": symmetric_bunny,
}


def main() -> None:
    import pyvista as pv

    for name, make in MESHES.items():
        points, faces = make(np.random.default_rng(11))
        cells = np.hstack([np.full((len(faces), 1), 3, dtype=np.int64), faces]).ravel()
        mesh = pv.PolyData(points.astype(np.float64), cells)
        mesh.save(HERE / name, binary=True)
        print(f"{name}: {len(points)} points, {len(faces)} triangles")


if __name__ == "__main__":
    main()
