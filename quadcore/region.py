"""The part of the surface a patch covers, and its map onto the patch's reference polygon.

A patch's sides form a closed loop of :class:`~quadcore.curves.SurfacePath`
curves on the surface.  :func:`patch_region` cuts the surface open along that
loop and keeps what lies on its left (the loop runs counter-clockwise about
the surface normal): the triangles the loop crosses are split along it, and
the triangles inside are found by a walk from the loop that never crosses it.
The work is proportional to the region, not to the surface.

The region is then mapped one-to-one onto the reference polygon: its boundary
by arc length (side i onto polygon side i, corner i onto polygon corner i),
its inside by Floater's mean-value coordinates.  Their weights are positive,
so for a convex polygon the map is a bijection (Floater 2003): a point of the
polygon has exactly one point of the region, and the patch's planar layout
carried through the inverse map cannot land on another sheet of the surface
(the other wall of a thin part, a neighbouring finger), wherever that sheet
is.  Nothing about the map depends on the number of sides.

Open boundaries of the surface inside the loop (holes of a scan) are closed
for the map by a fan of triangles around each hole's centroid, and the region
says so (:attr:`PatchRegion.holes`); points that the map puts over a hole
lie on that fan, off the surface.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse
import scipy.sparse.linalg

from .connectivity import EDGE_OPEN, connectivity
from .curves import SurfacePath, barycentric

__all__ = ["RegionError", "PatchRegion", "patch_region"]


class RegionError(ValueError):
    """The sides of a patch do not enclose a disk of the surface."""


@dataclass(eq=False)
class PatchRegion:
    """The surface under one patch, mapped onto its reference polygon.

    Attributes
    ----------
    points : ndarray of shape (n, 3)
        Vertices of the cut region (surface vertices and points of the loop).
    faces : ndarray of shape (f, 3)
        Counter-clockwise about the surface normal.
    parents : ndarray of shape (f,)
        The surface triangle each face lies in (for a face of a hole's fan,
        the surface triangle along the hole's edge).
    uv : ndarray of shape (n, 2)
        Every vertex's image in the reference polygon.
    holes : int
        Open boundaries of the surface inside the loop (closed by fans).
    n_surface_faces : int
        Faces ``0 .. n_surface_faces - 1`` lie on the surface; the rest are fans.
    """

    points: np.ndarray
    faces: np.ndarray
    parents: np.ndarray
    uv: np.ndarray
    holes: int
    n_surface_faces: int

    def __post_init__(self) -> None:
        corners = self.uv[self.faces]
        e1, e2 = corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]
        self.uv_areas = 0.5 * (e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])
        self._build_grid()
        # The linear map of each face from space to the plane (for moving a
        # point by a displacement in space): M with M @ [x1 - x0, x2 - x0] = [u1 - u0, u2 - u0].
        p = self.points[self.faces]
        edges = np.stack([p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]], axis=2)  # (f, 3, 2)
        images = np.stack([e1, e2], axis=2)  # (f, 2, 2)
        gram = np.einsum("fki,fkj->fij", edges, edges)
        det = gram[:, 0, 0] * gram[:, 1, 1] - gram[:, 0, 1] ** 2
        safe = np.where(np.abs(det) > 0, det, 1.0)
        inverse = np.stack([np.stack([gram[:, 1, 1], -gram[:, 0, 1]], axis=1),
                            np.stack([-gram[:, 1, 0], gram[:, 0, 0]], axis=1)], axis=1) / safe[:, None, None]
        inverse[np.abs(det) == 0] = 0.0
        self.space_to_plane = np.einsum("fij,fjk,flk->fil", images, inverse, edges)  # (f, 2, 3)

    @property
    def n_faces(self) -> int:
        return len(self.faces)

    def _build_grid(self) -> None:
        """Bucket the faces by a uniform grid over the polygon, for :meth:`locate`."""
        low = self.uv.min(axis=0)
        high = self.uv.max(axis=0)
        cells = max(1, int(np.sqrt(len(self.faces) / 2.0)))
        size = np.maximum((high - low) / cells, 1e-300)
        corners = self.uv[self.faces]
        first = np.clip(((corners.min(axis=1) - low) / size).astype(np.int64), 0, cells - 1)
        last = np.clip(((corners.max(axis=1) - low) / size).astype(np.int64), 0, cells - 1)
        spans = last - first + 1
        counts = spans[:, 0] * spans[:, 1]
        owner = np.repeat(np.arange(len(self.faces)), counts)
        offset = np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)
        width = spans[owner, 0]
        cx = first[owner, 0] + offset % width
        cy = first[owner, 1] + offset // width
        cell = cy * cells + cx
        order = np.argsort(cell, kind="stable")
        self._grid_faces = owner[order]
        self._grid_offsets = np.r_[0, np.cumsum(np.bincount(cell, minlength=cells * cells))]
        self._grid = (low, size, cells)

    def locate(self, uv: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The face of the region under each point of the polygon, and the point's barycentric coordinates there.

        Points outside the polygon get the face nearest to containing them
        (barycentric coordinates clipped onto it).

        Returns
        -------
        faces : ndarray of shape (n,)
        bary : ndarray of shape (n, 3)
        """
        uv = np.asarray(uv, dtype=np.float64)
        low, size, cells = self._grid
        cell = np.clip(((uv - low) / size).astype(np.int64), 0, cells - 1)
        index = cell[:, 1] * cells + cell[:, 0]
        starts = self._grid_offsets[index]
        counts = self._grid_offsets[index + 1] - starts
        owner = np.repeat(np.arange(len(uv)), counts)
        candidate = self._grid_faces[np.repeat(starts - np.cumsum(np.r_[0, counts[:-1]]), counts)
                                     + np.arange(counts.sum())]
        bary = _planar_barycentric(uv[owner], self.uv[self.faces[candidate]])
        score = bary.min(axis=1)
        score = np.where(np.isfinite(score), score, -np.inf)
        # Best candidate of each point: highest smallest coordinate.
        order = np.lexsort((-score, owner))
        first = order[np.r_[True, owner[order][1:] != owner[order][:-1]]] if len(order) else order
        faces = np.full(len(uv), -1, dtype=np.int64)
        result = np.zeros((len(uv), 3))
        faces[owner[first]] = candidate[first]
        result[owner[first]] = bary[first]
        missing = faces < 0
        if missing.any() or (score[first] < -1e-9).any():
            # Outside the polygon (or in an empty cell): the nearest face over all.
            far = np.flatnonzero(missing)
            far = np.union1d(far, owner[first][score[first] < -1e-9])
            for k in far:
                b = _planar_barycentric(np.repeat(uv[k:k + 1], len(self.faces), axis=0), self.uv[self.faces])
                s = np.where(np.isfinite(b.min(axis=1)), b.min(axis=1), -np.inf)
                best = int(np.argmax(s))
                faces[k], result[k] = best, b[best]
        result = np.clip(result, 0.0, None)
        result /= np.maximum(result.sum(axis=1, keepdims=True), 1e-300)
        return faces, result

    def evaluate(self, faces: np.ndarray, bary: np.ndarray) -> np.ndarray:
        """Points in space at barycentric coordinates of region faces."""
        return np.einsum("nk,nkd->nd", bary, self.points[self.faces[faces]])


def _planar_barycentric(points: np.ndarray, corners: np.ndarray) -> np.ndarray:
    a, b, c = corners[:, 0], corners[:, 1], corners[:, 2]
    v0, v1, v2 = b - a, c - a, points - a
    det = v0[:, 0] * v1[:, 1] - v0[:, 1] * v1[:, 0]
    with np.errstate(invalid="ignore", divide="ignore"):
        s = (v2[:, 0] * v1[:, 1] - v2[:, 1] * v1[:, 0]) / det
        t = (v0[:, 0] * v2[:, 1] - v0[:, 1] * v2[:, 0]) / det
    return np.stack([1.0 - s - t, s, t], axis=1)


# ------------------------------------------------------------ cutting the loop in
class _Loop:
    """The loop's points as vertices of the cut mesh, and its segments."""

    def __init__(self, surface, paths):
        self.surface = surface
        n_points = surface.n_points
        ids, supports, positions, sides, arcs, hosts = [], [], [], [], [], []
        self.extra_points = []  # positions of new vertices (ids n_points + k)
        self._coordinates = {}
        keys = {}
        for side, path in enumerate(paths):
            steps = np.linalg.norm(np.diff(path.points, axis=0), axis=1)
            arc = np.concatenate([[0.0], np.cumsum(steps)])
            total = arc[-1] if arc[-1] > 0 else 1.0
            for k in range(len(path.points) - 1):
                support = tuple(int(v) for v in path.supports[k] if v >= 0)
                point = path.points[k]
                if len(support) == 1:
                    vertex = support[0]
                else:
                    key = (support, point.tobytes())
                    vertex = keys.get(key)
                    if vertex is None:
                        vertex = keys[key] = n_points + len(self.extra_points)
                        self.extra_points.append(point)
                ids.append(vertex)
                hosts.append(int(path.segment_faces[k]))
                supports.append(support)
                positions.append(point)
                sides.append(side)
                arcs.append(arc[k] / total)
        self.ids = ids
        self.hosts = hosts  # a surface triangle holding each segment (from point k to k + 1)
        self.supports = supports
        self.positions = np.asarray(positions)
        self.sides = np.asarray(sides)
        self.arcs = np.asarray(arcs)
        if len(set(ids)) != len(ids):
            raise RegionError("the patch's sides touch or cross each other; move its corners so that its sides "
                              "only meet at its corners")

    def coordinates(self, vertex: int) -> tuple:
        """Position of a vertex of the cut mesh as three floats."""
        found = self._coordinates.get(vertex)
        if found is None:
            n = self.surface.n_points
            point = self.surface.points[vertex] if vertex < n else self.extra_points[vertex - n]
            found = self._coordinates[vertex] = tuple(point.tolist())
        return found


def _segment_host(a: tuple, b: tuple, face: int):
    """Where a loop segment between two supports runs: ('edge', (u, v)) along a mesh edge, or ('face', f)."""
    union = set(a) | set(b)
    if len(union) <= 2:
        return "edge", tuple(sorted(union))
    if len(union) > 3:
        raise RegionError("a side of the patch leaves the surface between two of its points; trace it again")
    return "face", face


def _area2(pa, pb, pc) -> float:
    return (pb[0] - pa[0]) * (pc[1] - pa[1]) - (pb[1] - pa[1]) * (pc[0] - pa[0])


def _ear_quality(pa, pb, pc) -> float:
    """Twice the area over the longest edge squared: 0 for a sliver, largest for an equilateral triangle."""
    longest = max((pb[0] - pa[0]) ** 2 + (pb[1] - pa[1]) ** 2, (pc[0] - pb[0]) ** 2 + (pc[1] - pb[1]) ** 2,
                  (pa[0] - pc[0]) ** 2 + (pa[1] - pc[1]) ** 2)
    return _area2(pa, pb, pc) / longest if longest > 0 else 0.0


def _triangulate(polygon: list, coords: dict) -> list:
    """Ear-clip a simple counter-clockwise polygon of vertex ids with 2D coordinates, best-shaped ears first.

    Plain Python arithmetic: the polygons are the few pieces of one triangle.
    """
    ring = list(polygon)
    if len(ring) == 4:
        # Two ways to split a quadrilateral: the valid one with the better worse triangle.
        options = []
        for first, second in (((0, 1, 2), (0, 2, 3)), ((1, 2, 3), (1, 3, 0))):
            p1, p2 = [coords[ring[i]] for i in first], [coords[ring[i]] for i in second]
            if _area2(*p1) > 0 and _area2(*p2) > 0:
                options.append((min(_ear_quality(*p1), _ear_quality(*p2)), first, second))
        if options:
            _, first, second = max(options)
            return [tuple(ring[i] for i in first), tuple(ring[i] for i in second)]
    out = []
    while len(ring) > 3:
        best, best_quality = -1, 0.0
        n = len(ring)
        for i in range(n):
            a, b, c = ring[i - 1], ring[i], ring[(i + 1) % n]
            pa, pb, pc = coords[a], coords[b], coords[c]
            quality = _ear_quality(pa, pb, pc)
            if quality <= best_quality:
                continue
            if any(p not in (a, b, c) and _area2(pa, pb, coords[p]) >= 0 and _area2(pb, pc, coords[p]) >= 0
                   and _area2(pc, pa, coords[p]) >= 0 for p in ring):
                continue
            best, best_quality = i, quality
        if best < 0:
            raise RegionError("the patch's sides cross inside one surface triangle; move its corners so that "
                              "its sides only meet at its corners")
        n = len(ring)
        out.append((ring[best - 1], ring[best], ring[(best + 1) % n]))
        ring.pop(best)
    out.append(tuple(ring))
    return out


def _cut_face(surface, face: int, edge_points: dict, face_points: list, chords: list, loop: _Loop):
    """Split one surface triangle along the loop's chords through it.

    Returns the sub-triangles as vertex-id triples (counter-clockwise like the face).
    """
    a, b, c = (int(v) for v in surface.triangles[face])
    ring = []
    for u, v in ((a, b), (b, c), (c, a)):
        ring.append(u)
        inner = edge_points.get((u, v) if u < v else (v, u))
        if inner:
            ordered = sorted(inner, key=lambda item: item[0] if u < v else -item[0])
            ring.extend(vertex for _, vertex in ordered)
    if len(ring) == 3 and not chords:
        return [(a, b, c)]
    # 2D coordinates in the face's plane, in plain floats.
    ax, ay, az = loop.coordinates(a)
    bx, by, bz = loop.coordinates(b)
    cx, cy, cz = loop.coordinates(c)
    ux, uy, uz = bx - ax, by - ay, bz - az
    vx, vy, vz = cx - ax, cy - ay, cz - az
    nx, ny, nz = uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx
    wx, wy, wz = ny * uz - nz * uy, nz * ux - nx * uz, nx * uy - ny * ux
    lu = (ux * ux + uy * uy + uz * uz) ** 0.5 or 1.0
    lw = (wx * wx + wy * wy + wz * wz) ** 0.5 or 1.0
    coords = {}
    for vertex in ring + face_points:
        px, py, pz = loop.coordinates(vertex)
        px, py, pz = px - ax, py - ay, pz - az
        coords[vertex] = ((px * ux + py * uy + pz * uz) / lu, (px * wx + py * wy + pz * wz) / lw)
    # Join the chords into chains from ring to ring through points inside the face.
    inside = set(face_points)
    chains = []
    remaining = list(chords)
    while remaining:
        chain = list(remaining.pop(0))
        grown = True
        while grown:
            grown = False
            for k, (u, v) in enumerate(remaining):
                if u == chain[-1] and chain[-1] in inside:
                    chain.append(v)
                    remaining.pop(k)
                    grown = True
                    break
                if v == chain[0] and chain[0] in inside:
                    chain.insert(0, u)
                    remaining.pop(k)
                    grown = True
                    break
        chains.append(chain)
    pieces = [ring]
    for chain in chains:
        if chain[0] == chain[-1] and chain[0] in inside:
            # The whole loop lies in this face.
            pieces = [chain[:-1]]
            break
        for index, piece in enumerate(pieces):
            if chain[0] in piece and chain[-1] in piece:
                p, q = piece.index(chain[0]), piece.index(chain[-1])
                n = len(piece)
                forward = [piece[(p + k) % n] for k in range((q - p) % n + 1)]
                backward = [piece[(q + k) % n] for k in range((p - q) % n + 1)]
                middle = chain[1:-1]
                pieces[index:index + 1] = [forward + middle[::-1], backward + middle]
                break
        else:
            raise RegionError("the patch's sides cross inside one surface triangle; move its corners so that "
                              "its sides only meet at its corners")
    out = []
    for piece in pieces:
        if len(piece) == 3:
            out.append(tuple(piece))
        elif len(piece) > 3:
            out.extend(_triangulate(piece, coords))
    return out


def patch_region(surface, paths: list, polygon: np.ndarray) -> PatchRegion:
    """Cut out the surface a patch covers and map it onto its reference polygon.

    Parameters
    ----------
    surface : quadcore.surface.Surface
    paths : list of SurfacePath
        The patch's sides in loop order, each running along the loop
        (counter-clockwise about the surface normal); each ends where the
        next begins.
    polygon : ndarray of shape (n_sides, 2)
        The reference polygon's corners, counter-clockwise, corner i starting side i.

    Raises
    ------
    RegionError
        If the sides touch or cross each other, or do not enclose a disk of
        the surface (a handle inside the loop).
    """
    topology = connectivity(surface)
    loop = _Loop(surface, paths)
    n_loop = len(loop.ids)
    n_points = surface.n_points

    # Where each loop point and segment lies.
    edge_points: dict = {}   # (u, v) -> [(t from min to max, vertex)]
    face_points: dict = {}   # face -> [vertex]
    chords: dict = {}        # face -> [(u, v)] loop segments through its inside
    constraints = set()      # undirected loop edges of the cut mesh
    touched = set()
    triangles = surface.triangles
    for k, (vertex, support) in enumerate(zip(loop.ids, loop.supports)):
        if len(support) == 2:
            u, v = support
            pu, pv, p = loop.coordinates(u), loop.coordinates(v), loop.coordinates(vertex)
            d = (pv[0] - pu[0], pv[1] - pu[1], pv[2] - pu[2])
            t = ((p[0] - pu[0]) * d[0] + (p[1] - pu[1]) * d[1] + (p[2] - pu[2]) * d[2]) / \
                max(d[0] * d[0] + d[1] * d[1] + d[2] * d[2], 1e-300)
            edge_points.setdefault((u, v), []).append((t, vertex))
            # Both triangles of the edge get the point (the one across through the face adjacency).
            face = loop.hosts[k]
            corners = triangles[face].tolist()
            touched.add(face)
            for j in range(3):
                if {corners[j], corners[(j + 1) % 3]} == {u, v}:
                    neighbour = int(topology.face_neighbours[face, j])
                    if neighbour >= 0:
                        touched.add(neighbour)
                    elif topology.edge_kinds[face, j] != EDGE_OPEN:
                        touched.update(int(f) for f in topology.faces_with_edge(u, v))
        elif len(support) == 3:
            face = topology.face_with(support)
            face_points.setdefault(face, []).append(vertex)
            touched.add(face)
    for k in range(n_loop):
        a, b = loop.ids[k], loop.ids[(k + 1) % n_loop]
        constraints.add((min(a, b), max(a, b)))
        kind, host = _segment_host(loop.supports[k], loop.supports[(k + 1) % n_loop], loop.hosts[k])
        if kind == "face":
            chords.setdefault(host, []).append((a, b))
            touched.add(host)
        else:
            touched.update(int(f) for f in topology.faces_with_edge(*host) if len(host) == 2)

    # Split every touched face.
    pieces, piece_parents = [], []
    for face in sorted(touched):
        for tri in _cut_face(surface, face, edge_points, face_points.get(face, []), chords.get(face, []), loop):
            pieces.append(tri)
            piece_parents.append(face)
    pieces = np.asarray(pieces, dtype=np.int64).reshape(-1, 3)
    piece_parents = np.asarray(piece_parents, dtype=np.int64)

    # Edges of the pieces: who is on either side.
    edge_owner: dict = {}
    for index, tri in enumerate(pieces.tolist()):
        for j in range(3):
            u, v = tri[j], tri[(j + 1) % 3]
            edge_owner.setdefault((min(u, v), max(u, v)), []).append((index, u, v))
    left_seeds, right_seeds = set(), set()
    for k in range(n_loop):
        a, b = loop.ids[k], loop.ids[(k + 1) % n_loop]
        for index, u, v in edge_owner.get((min(a, b), max(a, b)), []):
            (left_seeds if (u, v) == (a, b) else right_seeds).add(index)
    if not left_seeds:
        raise RegionError("the patch's sides enclose nothing on the surface")

    # Walk inside: across piece edges that are not the loop, and out into
    # whole surface triangles across full edges of touched faces.
    (marks, touched_marks), stamp = topology.new_marks()
    touched_array = np.fromiter(touched, dtype=np.int64, count=len(touched))
    marks[touched_array] = stamp
    touched_marks[touched_array] = stamp
    full_edge_pieces: dict = {}  # (u, v) of an original edge -> piece holding it (touched face side)
    for key, owners in edge_owner.items():
        if key[0] < n_points and key[1] < n_points and len(owners) == 1:
            full_edge_pieces[key] = owners[0][0]
    visited = np.zeros(len(pieces), dtype=bool)
    stack = sorted(left_seeds)
    region_faces = []
    while stack:
        entries = []
        while stack:
            index = stack.pop()
            if visited[index]:
                continue
            visited[index] = True
            tri = pieces[index].tolist()
            for j in range(3):
                u, v = tri[j], tri[(j + 1) % 3]
                key = (min(u, v), max(u, v))
                if key in constraints:
                    continue
                owners = edge_owner[key]
                if len(owners) == 2:
                    other = owners[0][0] if owners[0][0] != index else owners[1][0]
                    if not visited[other]:
                        stack.append(other)
                elif len(owners) == 1 and u < n_points and v < n_points:
                    face = int(piece_parents[index])
                    corners = surface.triangles[face].tolist()
                    local = next(i for i in range(3) if {corners[i], corners[(i + 1) % 3]} == {u, v})
                    neighbour = int(topology.face_neighbours[face, local])
                    if neighbour >= 0 and marks[neighbour] != stamp:
                        entries.append(neighbour)
        if not entries:
            break
        # Flood whole triangles, vectorised, until touched faces are reached.
        frontier = np.unique(np.asarray(entries, dtype=np.int64))
        frontier = frontier[marks[frontier] != stamp]
        marks[frontier] = stamp
        while len(frontier):
            region_faces.append(frontier)
            neighbours = topology.face_neighbours[frontier]
            into_touched = (neighbours >= 0) & (touched_marks[neighbours] == stamp)
            if into_touched.any():
                rows, cols = np.nonzero(into_touched)
                for face, local in zip(frontier[rows].tolist(), cols.tolist()):
                    corners = surface.triangles[face]
                    u, v = int(corners[local]), int(corners[(local + 1) % 3])
                    index = full_edge_pieces.get((min(u, v), max(u, v)))
                    if index is not None and not visited[index]:
                        stack.append(index)
            candidates = neighbours.ravel()
            candidates = candidates[candidates >= 0]
            candidates = np.unique(candidates[marks[candidates] != stamp])
            marks[candidates] = stamp
            frontier = candidates
    if visited[sorted(right_seeds)].any() if right_seeds else False:
        raise RegionError("the patch's sides cross each other, so they enclose no single region; move its "
                          "corners so that its sides only meet at its corners")
    whole = np.concatenate(region_faces) if region_faces else np.empty(0, dtype=np.int64)
    inside_pieces = np.flatnonzero(visited)
    faces = np.vstack([pieces[inside_pieces], surface.triangles[whole]])
    parents = np.concatenate([piece_parents[inside_pieces], whole])
    return _mapped_region(surface, loop, faces, parents, polygon)


def _mapped_region(surface, loop: _Loop, faces: np.ndarray, parents: np.ndarray, polygon: np.ndarray) -> PatchRegion:
    n_points = surface.n_points
    vertex_ids, local = np.unique(faces, return_inverse=True)
    local = local.reshape(-1, 3)
    points = np.empty((len(vertex_ids), 3))
    original = vertex_ids < n_points
    points[original] = surface.points[vertex_ids[original]]
    if (~original).any():
        extra = np.asarray(loop.extra_points)
        points[~original] = extra[vertex_ids[~original] - n_points]
    # Boundary: directed edges with no opposite.
    directed = np.concatenate([local[:, [0, 1]], local[:, [1, 2]], local[:, [2, 0]]])
    n = len(vertex_ids)
    forward_keys = directed[:, 0] * n + directed[:, 1]
    backward_keys = directed[:, 1] * n + directed[:, 0]
    open_edges = directed[~np.isin(forward_keys, backward_keys)]
    loop_local = np.searchsorted(vertex_ids, loop.ids)
    loop_keys = set(zip(loop_local.tolist(), np.roll(loop_local, -1).tolist()))
    other = [tuple(e) for e in open_edges.tolist() if tuple(e) not in loop_keys]
    crossing = RegionError("the patch's sides cross an open boundary of the surface (a hole or its rim); move its "
                           "corners so that the hole lies wholly inside the patch or outside it")
    if len(open_edges) - len(other) != len(loop_keys):
        raise crossing if other else RegionError("the patch's sides do not enclose a region of the surface")
    n_surface_faces = len(local)
    holes = 0
    if other:
        following = {}
        for u, v in other:
            if u in following:
                raise RegionError("the surface is pinched inside the patch (a non-manifold vertex)")
            following[u] = v
        seen = set()
        new_points, new_faces, new_parents = [], [], []
        edge_face = {}
        for f, tri in enumerate(local.tolist()):
            for j in range(3):
                edge_face[(tri[j], tri[(j + 1) % 3])] = f
        for start in list(following):
            if start in seen:
                continue
            cycle = [start]
            seen.add(start)
            while following.get(cycle[-1], start) != start:
                nxt = following.get(cycle[-1])
                if nxt is None or nxt in seen:
                    raise crossing
                cycle.append(nxt)
                seen.add(nxt)
            centre = len(points) + len(new_points)
            new_points.append(points[cycle].mean(axis=0))
            for i, u in enumerate(cycle):
                v = cycle[(i + 1) % len(cycle)]
                new_faces.append((v, u, centre))
                new_parents.append(parents[edge_face[(u, v)]])
            holes += 1
        points = np.vstack([points, np.asarray(new_points)])
        local = np.vstack([local, np.asarray(new_faces, dtype=np.int64)])
        parents = np.concatenate([parents, np.asarray(new_parents, dtype=np.int64)])
    n = len(points)
    n_edges = len(np.unique(np.sort(np.concatenate([local[:, [0, 1]], local[:, [1, 2]], local[:, [2, 0]]]), axis=1),
                            axis=0))
    if n - n_edges + len(local) != 1:
        raise RegionError("the patch's sides enclose a part of the surface that is not a disk (a handle or a "
                          "tunnel inside it); add sides across it")
    uv = _mean_value_map(points, local, loop_local, loop, polygon)
    return PatchRegion(points, local, parents, uv, holes, n_surface_faces)


def _mean_value_map(points: np.ndarray, faces: np.ndarray, boundary: np.ndarray, loop: _Loop,
                    polygon: np.ndarray) -> np.ndarray:
    """Floater's mean-value map of a disk onto a convex polygon, boundary by arc length along each side."""
    n = len(points)
    n_sides = len(polygon)
    uv = np.zeros((n, 2))
    start = polygon[loop.sides]
    end = polygon[(loop.sides + 1) % n_sides]
    uv[boundary] = start + loop.arcs[:, None] * (end - start)
    is_boundary = np.zeros(n, dtype=bool)
    is_boundary[boundary] = True
    rows, cols, weights = [], [], []
    corners = points[faces]
    for j in range(3):
        i, k, m = faces[:, j], faces[:, (j + 1) % 3], faces[:, (j + 2) % 3]
        a = corners[:, (j + 1) % 3] - corners[:, j]
        b = corners[:, (j + 2) % 3] - corners[:, j]
        la = np.linalg.norm(a, axis=1)
        lb = np.linalg.norm(b, axis=1)
        cross = np.linalg.norm(np.cross(a, b), axis=1)
        dot = (a * b).sum(axis=1)
        # tan(angle / 2) = |a x b| / (|a||b| + a.b), bounded for degenerate corners.
        half = cross / np.maximum(la * lb + dot, 1e-30 * np.maximum(la * lb, 1e-300))
        half = np.minimum(half, 1e12)
        rows += [i, i]
        cols += [k, m]
        weights += [half / np.maximum(la, 1e-300), half / np.maximum(lb, 1e-300)]
    rows, cols, weights = np.concatenate(rows), np.concatenate(cols), np.concatenate(weights)
    weights = np.where(np.isfinite(weights), weights, 0.0)
    matrix = scipy.sparse.coo_matrix((weights, (rows, cols)), shape=(n, n)).tocsr()
    totals = np.asarray(matrix.sum(axis=1)).ravel()
    interior = np.flatnonzero(~is_boundary)
    if len(interior):
        inner = matrix[interior]
        system = (scipy.sparse.diags(totals[interior]) - inner[:, interior]).tocsc()
        rhs = inner[:, boundary] @ uv[boundary]
        solve = scipy.sparse.linalg.factorized(system)
        uv[interior] = np.column_stack([solve(np.ascontiguousarray(rhs[:, 0])), solve(np.ascontiguousarray(rhs[:, 1]))])
    return uv
