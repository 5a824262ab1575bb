"""Strokes: a curve drawn on the surface becomes sides, its crossings corners, the loops it closes patches.

:func:`plan_stroke` works out what a stroke does without changing the
network; :func:`apply_stroke` does it.  Between the two, a caller (the
editor's undo) takes the records of what the stroke may remove
(:attr:`StrokePlan.touched`).

Planning:

1. The points are moved onto the surface (:meth:`DrawnCurve.through`, the
   closest points, refused beyond :data:`~quadcore.network.MAX_CORNER_DISTANCE`),
   smoothed (:data:`SMOOTHING_ROUNDS` rounds, ends kept) and put back on the
   sheet they were on along their triangles' normals (``Surface.project_along``),
   resampled every half target edge length and walked on the surface
   (:func:`quadcore.network.surface_walk.walk_path`): never through it.
2. Where the walk crosses a side (both in one triangle), or itself, a corner
   is made; within half the snap distance of a corner of the crossed side
   (:data:`CORNER_CROSSING`), that corner is used instead.  An end within the snap distance of a corner
   joins it; an end within it of a side splits that side there (an end just
   past a side is cut back to the crossing); an end near the stroke's own
   start closes the stroke on itself; any other end is a new corner with
   one side, open until another stroke closes it.

Applying:

* a crossed side is replaced by its pieces between the crossings, each
  keeping its part of the curve (a traced side's pieces are traced, a drawn
  side's are drawn through its points on them) and a count that keeps the
  parity of every patch on it: the pieces of a default count get their own
  even default counts, a user's count is shared out by length (adding up to
  it, or to it plus 2 for a side of one edge);
* the stroke's pieces between consecutive corners become drawn sides with
  default counts;
* a patch on a crossed side comes back with the pieces in its loop (a new
  id) if it still bounds a face of the drawing with at most 6 sides; a patch
  with a stroke side now inside it is removed;
* every face of the drawing next to a new side that is a simple loop of 2
  to 6 sides, faces the surface's normal (the smaller region of a loop on a
  closed surface) and is not a patch becomes one, when ``auto_patches`` is
  on.  Larger loops are left for :meth:`PatchNetwork.unfilled_loops`.

Nothing but the crossed sides, the patches on them and patches at corners
the stroke joins is removed, and no count of a side the stroke did not make
changes, so ``records(**plan.touched)`` before and ``records`` of what the
change added after are all an undo needs (:func:`removed_records`).
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass, field

import numpy as np

from .curves import SurfacePath, locate_path
from .default_counts import even_count
from .graph import NetworkChange, NetworkError, Patch, Side
from .loops import Rotation, drawing_parts, face_loops
from .side_curves import MAX_DRAWN_POINTS, TRACED, DrawnCurve
from .surface_walk import inside_faces, walk_path

__all__ = ["StrokePlan", "plan_stroke", "apply_stroke", "join_at_corner", "turn_at_corner", "STRAIGHT_THROUGH_DEGREES", "removed_records", "SMOOTHING_ROUNDS",
           "SNAP_EDGES", "RESAMPLE_EDGES", "MAX_LOOP_SIDES"]

#: Laplacian smoothing rounds of a stroke's points (a hand's jitter, not its shape).
SMOOTHING_ROUNDS = 2
#: The default snap distance, in target edge lengths.
SNAP_EDGES = 0.5
#: A stroke is resampled every this many target edge lengths.
RESAMPLE_EDGES = 0.5
#: Most sides of a loop a stroke fills with a patch (the shapes a network fills).
MAX_LOOP_SIDES = 6
#: A crossing this near a corner of the crossed side (in snap distances) takes that corner: nearer than an
#: end's snap, since the stroke's sides bend to reach the corner.
CORNER_CROSSING = 0.5
#: Crossings closer than this along the stroke (relative to the surface's diagonal) are one.
MIN_NODE_GAP = 1e-7
#: An end that snaps onto a side (or corner) the stroke then crosses, within this many snap distances along
#: the stroke and never farther than the snap distance from that side (or the corner's sides) on the way,
#: overshot the crossing: it is cut back to the crossing (the piece would be a sliver of a patch).
OVERSHOOT_SNAPS = 4.0
#: A stroke closes on itself, or crosses itself, only round a loop longer than this many snap distances.
MIN_LOOP_SNAPS = 3.0
#: How far a smoothed point may move back onto its sheet, in units of how far smoothing moved it.
ON_SHEET_REACH = 3.0
#: A stretch of a stroke between two corners never farther than this many snap distances from a side already
#: joining them retraces it: it is not made (a patch between the two would have no width).
RETRACE_SNAPS = 0.1


@dataclass
class _Node:
    """A corner along the stroke: where (arc length along the walk), what it is, and its corner id once made."""

    arc: float
    point: np.ndarray
    face: int
    corner: int | None = None          # an existing corner
    side: int | None = None            # a side split here ...
    side_arc: float = 0.0              # ... this far along its curve
    side_segment: int = 0
    same_as: int | None = None         # a self-crossing: the node made at the earlier pass
    walk_segment: int | None = None    # the segment of the walk it lies on (None: an end snapped off the walk)
    passed: tuple = ()                 # for a corner the stroke passes: the stretch of it (arcs) near the corner


@dataclass
class StrokePlan:
    """What a stroke will do (:func:`plan_stroke`), for :func:`apply_stroke`.

    Attributes
    ----------
    touched : dict
        ``{"corners": [...], "sides": [...], "patches": [...]}``: every
        element the stroke may remove (the sides it crosses, the patches on
        them and at corners it joins), for ``records(**plan.touched)``.
    walk : SurfacePath
        The stroke on the surface (its ``points`` are a preview to draw).

    Also :attr:`corner_points` and :attr:`end_snaps`, what an editor shows
    while the stroke is drawn.
    """

    version: int
    walk: SurfacePath
    arc: np.ndarray
    through: np.ndarray                   # resampled points (on the walk), in order
    through_arc: np.ndarray
    through_faces: np.ndarray
    snap: float = 0.0
    nodes: list = field(default_factory=list)
    touched: dict = field(default_factory=dict)
    auto_patches: bool = True

    @property
    def corner_points(self) -> np.ndarray:
        """Where the stroke's corners will be, in order along it (existing corners it joins included), ``(k, 3)``."""
        return np.array([n.point for n in self.nodes]).reshape(-1, 3)

    @property
    def end_snaps(self) -> tuple:
        """How each end (start, then end) meets the network: ``("corner", id)`` joins a corner,
        ``("side", id)`` splits a side, ``("closed", None)`` closes the stroke on its own start (for the
        end), ``("open", None)`` is a new corner with one side."""
        def kind(node, first):
            if node.corner is not None:
                return ("corner", node.corner)
            if node.side is not None:
                return ("side", node.side)
            if node.same_as is not None and node.same_as == id(first):
                return ("closed", None)
            return ("open", None)

        if not self.nodes:
            return (("open", None), ("open", None))
        return (kind(self.nodes[0], None), kind(self.nodes[-1], self.nodes[0]))


# ---------------------------------------------------------------- geometry
def _on_sheet(surface, points, faces, moved, *, keep_unmoved: bool = True):
    """Moved points back onto the sheet their unmoved points were on, along those triangles' normals.

    Where no facing triangle lies along the normal (a line that grazes a mesh edge can miss), the unmoved
    point is kept when it stands for the moved one (smoothing), or else the moved point's closest surface
    point is taken: a resampled point replaced by the stroke point it was near would step back along the
    stroke, and the walk through it would double back over itself.
    """
    shift = np.linalg.norm(moved - points, axis=1)
    reach = ON_SHEET_REACH * shift + 1e-9 * surface.diagonal
    back, triangles, found = surface.project_along(moved, surface.face_normals[faces], reach)
    if keep_unmoved:
        back[~found], triangles[~found] = points[~found], faces[~found]
    elif not found.all():
        closest = surface.closest_points(moved[~found])
        back[~found], triangles[~found] = closest.points, closest.triangles
    return back, triangles


def _smoothed(surface, points, faces):
    for _ in range(SMOOTHING_ROUNDS):
        if len(points) < 3:
            break
        moved = points.copy()
        moved[1:-1] = 0.5 * points[1:-1] + 0.25 * (points[:-2] + points[2:])
        points, faces = _on_sheet(surface, points, faces, moved)
    return points, faces


def _resampled(surface, points, faces, spacing):
    """Points every ``spacing`` of arc length along the polyline, back on the surface (ends kept)."""
    steps = np.linalg.norm(np.diff(points, axis=0), axis=1)
    arc = np.r_[0.0, np.cumsum(steps)]
    count = max(1, int(math.ceil(arc[-1] / spacing)))
    targets = np.linspace(0.0, arc[-1], count + 1)[1:-1]
    segment = np.clip(np.searchsorted(arc, targets, side="right") - 1, 0, len(steps) - 1)
    with np.errstate(invalid="ignore", divide="ignore"):
        fraction = np.clip((targets - arc[segment]) / steps[segment], 0.0, 1.0)
    fraction = np.nan_to_num(fraction)
    chords = points[segment] + fraction[:, None] * (points[segment + 1] - points[segment])
    near = np.where(fraction < 0.5, segment, segment + 1)
    inner, inner_faces = _on_sheet(surface, points[near], faces[near], chords, keep_unmoved=False)
    return np.vstack([points[:1], inner, points[-1:]]), np.r_[faces[:1], inner_faces, faces[-1:]]


def _plane_axes(surface, faces):
    """Two unit axes of each face's plane."""
    corners = surface.points[surface.triangles[faces]]
    first = corners[:, 1] - corners[:, 0]
    first /= np.linalg.norm(first, axis=1, keepdims=True)
    second = np.cross(surface.face_normals[faces], first)
    return first, second


def _crossings(surface, a0, a1, b0, b1, faces):
    """Where segment pairs in one face cross: (pair index, fraction along a, fraction along b)."""
    if not len(faces):
        return np.empty(0, dtype=np.int64), np.empty(0), np.empty(0)
    u, v = _plane_axes(surface, faces)

    def flat(p):
        return np.stack([np.einsum("ij,ij->i", p, u), np.einsum("ij,ij->i", p, v)], axis=1)

    p, r = flat(a0), flat(a1) - flat(a0)
    q, t = flat(b0), flat(b1) - flat(b0)
    denominator = r[:, 0] * t[:, 1] - r[:, 1] * t[:, 0]
    qp = q - p
    with np.errstate(invalid="ignore", divide="ignore"):
        along_a = (qp[:, 0] * t[:, 1] - qp[:, 1] * t[:, 0]) / denominator
        along_b = (qp[:, 0] * r[:, 1] - qp[:, 1] * r[:, 0]) / denominator
    slack = 1e-9
    hit = np.isfinite(along_a) & np.isfinite(along_b) & (along_a >= -slack) & (along_a <= 1 + slack) & \
        (along_b >= -slack) & (along_b <= 1 + slack)
    pairs = np.flatnonzero(hit)
    return pairs, np.clip(along_a[pairs], 0.0, 1.0), np.clip(along_b[pairs], 0.0, 1.0)


def _pairs_in_same_face(faces_a, faces_b):
    """Index pairs (i, j) with faces_a[i] == faces_b[j]."""
    order = np.argsort(faces_b, kind="stable")
    sorted_b = faces_b[order]
    lo = np.searchsorted(sorted_b, faces_a, side="left")
    hi = np.searchsorted(sorted_b, faces_a, side="right")
    counts = hi - lo
    i = np.repeat(np.arange(len(faces_a)), counts)
    starts = np.repeat(lo, counts)
    within = np.arange(len(i)) - np.repeat(np.cumsum(counts) - counts, counts)
    return i, order[starts + within]


# ---------------------------------------------------------------- planning
def plan_stroke(network, points, *, snap: float | None = None, auto_patches: bool = True) -> StrokePlan:
    """Work out what a stroke through ``points`` does (nothing is changed); see the module notes."""
    surface, graph = network.surface, network.graph
    source = network.drawn_curve(points)
    raw, raw_faces = np.array(source.points), np.array(source.triangles)
    if len(raw) < 2:
        raise NetworkError("a stroke needs at least two different points on the surface, in drawing order")
    if snap is None:
        snap = SNAP_EDGES * network.target_edge_length
    try:
        snap = float(snap)
    except (TypeError, ValueError):
        snap = math.nan
    if not (math.isfinite(snap) and snap >= 0):
        raise NetworkError(f"a stroke's snap distance is a length of at least 0, got {snap!r}")
    smooth, smooth_faces = _smoothed(surface, raw, raw_faces)
    # Never more points than a drawn side may have (a session must read them back).
    length = float(np.linalg.norm(np.diff(smooth, axis=0), axis=1).sum())
    spacing = max(RESAMPLE_EDGES * network.target_edge_length, length / (MAX_DRAWN_POINTS - 2))
    through, through_faces = _resampled(surface, smooth, smooth_faces, spacing)
    through = inside_faces(surface, through, through_faces)
    keep = np.r_[True, (np.diff(through, axis=0) != 0).any(axis=1)]
    through, through_faces = through[keep], through_faces[keep]
    if len(through) < 2:
        raise NetworkError("a stroke needs at least two different points on the surface, in drawing order")
    walk = walk_path(surface, through, through_faces)
    steps = np.linalg.norm(np.diff(walk.points, axis=0), axis=1)
    arc = np.r_[0.0, np.cumsum(steps)]
    shortest = max(snap, MIN_NODE_GAP * surface.diagonal)
    if arc[-1] <= shortest:
        raise NetworkError(f"the stroke is {arc[-1]:.3g} long on the surface, not longer than the snap distance "
                           f"{shortest:.3g}: its corners would be one point; drag further")
    through_index = _indices_in_walk(walk.points, through)
    plan = StrokePlan(graph.version, walk, arc, through, arc[through_index], through_faces, snap,
                      auto_patches=bool(auto_patches))
    crossings = _at_corners(graph, _self_crossings(surface, walk, arc, snap), CORNER_CROSSING * snap)
    nodes = _recrossings([n for n in _side_crossings(network, walk, arc, snap)
                          if not _runs_along(network, walk, arc, n, snap)], CORNER_CROSSING * snap)
    nodes += crossings
    nodes = _ends(network, plan, nodes, snap)
    plan.nodes = nodes
    split = sorted({n.side for n in nodes if n.side is not None})
    joined = sorted({n.corner for n in nodes if n.corner is not None})
    patches = {p for s in split for p in graph.side_patches.get(s, ())}
    patches |= {p for c in joined for s in graph.corner_sides.get(c, ()) for p in graph.side_patches.get(s, ())}
    plan.touched = {"corners": [], "sides": split, "patches": sorted(patches)}
    return plan


def _indices_in_walk(walk_points: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Where each of ``points`` lies among the walk's points: the first place equal to it at or after the place
    of the point before it (the walk passes through every point it was given, in order).

    Rows are matched by their bytes (``+ 0.0`` makes -0.0 and 0.0 one), one dictionary look-up a point, not
    a comparison of every walk point with every given point.
    """
    width = 3 * 8
    walk_bytes = np.ascontiguousarray(walk_points + 0.0, dtype=np.float64).tobytes()
    places: dict[bytes, list] = {}
    for k in range(len(walk_points)):
        places.setdefault(walk_bytes[k * width:(k + 1) * width], []).append(k)
    point_bytes = np.ascontiguousarray(points + 0.0, dtype=np.float64).tobytes()
    out = np.empty(len(points), dtype=np.int64)
    k = 0
    for j in range(len(points)):
        at = places.get(point_bytes[j * width:(j + 1) * width], ())
        i = bisect.bisect_left(at, k)
        if i == len(at):  # pragma: no cover - the walk keeps every point it is given
            raise NetworkError("the stroke's walk on the surface lost one of its points; draw it again")
        k = out[j] = at[i]
    return out


def _side_crossings(network, walk, arc, snap) -> list:
    """Nodes where the walk crosses existing sides (or passes their corners within ``snap``)."""
    graph, surface = network.graph, network.surface
    if not graph.sides:
        return []
    low, high = walk.points.min(axis=0) - snap, walk.points.max(axis=0) + snap
    paths = {s: network.mesher.side_path(graph.sides[s]) for s in graph.side_boxes.meeting(low, high)}
    if not paths:
        return []
    owners = np.concatenate([np.full(len(p.segment_faces), s) for s, p in paths.items()])
    segments = np.concatenate([np.arange(len(p.segment_faces)) for p in paths.values()])
    faces = np.concatenate([p.segment_faces for p in paths.values()])
    starts = np.concatenate([p.points[:-1] for p in paths.values()])
    ends = np.concatenate([p.points[1:] for p in paths.values()])
    i, j = _pairs_in_same_face(walk.segment_faces, faces)
    pairs, along_walk, along_side = _crossings(surface, walk.points[i], walk.points[i + 1], starts[j], ends[j],
                                               walk.segment_faces[i])
    nodes = []
    for pair, fa, fb in zip(pairs, along_walk, along_side):
        w, o = i[pair], j[pair]
        s = int(owners[o])
        side = graph.sides[s]
        path = paths[s]
        point = starts[o] + fb * (ends[o] - starts[o])
        node_arc = arc[w] + fa * (arc[w + 1] - arc[w])
        side_steps = np.linalg.norm(np.diff(path.points, axis=0), axis=1)
        side_arc = float(side_steps[:segments[o]].sum() + fb * side_steps[segments[o]])
        near = [(np.linalg.norm(graph.corners[c].position - point), c) for c in side.corners]
        distance, corner = min(near)
        if distance <= CORNER_CROSSING * snap or side_arc <= 0.0 or side_arc >= side.length:
            nodes.append(_Node(node_arc, graph.corners[corner].position, graph.corners[corner].triangle,
                               corner=corner))
        else:
            nodes.append(_Node(node_arc, point, int(faces[o]), side=s, side_arc=side_arc,
                               side_segment=int(segments[o]), walk_segment=int(w)))
    return nodes


def _recrossings(nodes: list, within: float) -> list:
    """A side crossed again within ``within`` (along it) of where the stroke crossed it before takes the corner
    made there (a stroke going back over its own way: two corners a hair apart on the side otherwise)."""
    earlier: dict = {}
    for node in sorted(nodes, key=lambda n: n.arc):
        if node.side is None:
            continue
        first = next((n for n in earlier.get(node.side, ()) if abs(n.side_arc - node.side_arc) <= within), None)
        if first is None:
            earlier.setdefault(node.side, []).append(node)
            continue
        node.same_as, node.point, node.face, node.side, node.walk_segment = id(first), first.point, first.face, \
            None, None
    return nodes


def _runs_along(network, walk, arc, node: _Node, snap: float) -> bool:
    """Whether the walk, within the snap distance along it either way of where it crosses a side, never leaves
    that side by more than :data:`RETRACE_SNAPS` snap distances: it runs along the side (retraces it), and the
    crossing is where two nearly equal curves wind about each other, not a corner."""
    if node.side is None:
        return False
    stretch = walk.points[np.abs(arc - node.arc) <= snap]
    if not len(stretch):
        return False
    path = network.mesher.side_path(network.graph.sides[node.side])
    return bool(_distance_to_path(stretch, path).max() <= RETRACE_SNAPS * snap)


def _self_crossings(surface, walk, arc, snap: float) -> list:
    """Pairs of nodes where the walk crosses itself (the later one made the same corner as the earlier).

    A loop of at most :data:`MIN_LOOP_SNAPS` snap distances is a hand's jitter (or a walk doubling back),
    not a loop: the corner it would make would share its point with the corner that splits the loop.
    """
    faces = walk.segment_faces
    i, j = _pairs_in_same_face(faces, faces)
    keep = j > i + 1
    i, j = i[keep], j[keep]
    pairs, fa, fb = _crossings(surface, walk.points[i], walk.points[i + 1], walk.points[j], walk.points[j + 1],
                               faces[i])
    nodes = []
    for pair, a, b in zip(pairs, fa, fb):
        w, v = i[pair], j[pair]
        point = walk.points[w] + a * (walk.points[w + 1] - walk.points[w])
        first = _Node(arc[w] + a * (arc[w + 1] - arc[w]), point, int(faces[w]), walk_segment=int(w))
        second = _Node(arc[v] + b * (arc[v + 1] - arc[v]), point, int(faces[w]), walk_segment=int(v))
        if second.arc - first.arc <= max(1e-9 * surface.diagonal, MIN_LOOP_SNAPS * snap):
            continue  # two neighbouring pieces touching at their shared point, or a loop too small to be one
        near_first = walk.points[np.abs(arc - first.arc) <= snap]
        near_second = walk.points[np.abs(arc - second.arc) <= snap]
        if len(near_second) > 1 and _distance_to_polyline(near_first, near_second).max() <= RETRACE_SNAPS * snap:
            continue  # the stroke runs back along itself there: winding about its own way, not crossing it
        nodes.append(first)
        nodes.append(second)
        second.same_as = id(first)
    return nodes


def _at_corners(graph, nodes: list, within: float) -> list:
    """Self-crossings within ``within`` of a corner take that corner (a loop drawn from a corner back to it
    crosses itself there: a new corner a hair from the old one would be a side of no length)."""
    if not graph.corners or not nodes:
        return nodes
    ids = list(graph.corners)
    positions = np.array([graph.corners[c].position for c in ids])
    for first, second in zip(nodes[::2], nodes[1::2]):  # _self_crossings gives each pass pair in turn
        gaps = np.linalg.norm(positions - first.point, axis=1)
        if gaps.min() > within:
            continue
        corner = graph.corners[ids[int(gaps.argmin())]]
        for at in (first, second):
            at.corner, at.point, at.face, at.walk_segment, at.same_as = corner.id, corner.position, corner.triangle, \
                None, None
    return nodes


def _nearest_on_sides(network, point, within: float):
    """The nearest side point to ``point`` within ``within``: (distance, side, arc along it, segment, point,
    face), or None."""
    best = None
    graph = network.graph
    for s in graph.side_boxes.meeting(point - within, point + within):
        path = network.mesher.side_path(graph.sides[s])
        a, b = path.points[:-1], path.points[1:]
        d = b - a
        lengths2 = np.einsum("ij,ij->i", d, d)
        with np.errstate(invalid="ignore", divide="ignore"):
            t = np.clip(np.nan_to_num(np.einsum("ij,ij->i", point - a, d) / lengths2), 0.0, 1.0)
        nearest = a + t[:, None] * d
        distances = np.linalg.norm(nearest - point, axis=1)
        k = int(distances.argmin())
        if best is None or distances[k] < best[0]:
            steps = np.sqrt(lengths2)
            best = (float(distances[k]), s, float(steps[:k].sum() + t[k] * steps[k]), k, nearest[k],
                    int(path.segment_faces[k]))
    return best


def _on_element(graph, node: _Node, side: int | None, corner: int | None) -> bool:
    """Whether a crossing is on the given side (or at one of its corners), or at the given corner (or on one of
    its sides)."""
    if side is not None:
        return node.side == side or (node.corner is not None and node.corner in graph.sides[side].corners)
    if corner is not None:
        return node.corner == corner or (node.side is not None and node.side in graph.corner_sides.get(corner, ()))
    return False


def _distance_to_path(points: np.ndarray, path: SurfacePath) -> np.ndarray:
    """Each point's distance to a side's polyline."""
    return _distance_to_polyline(points, path.points)


def _distance_to_polyline(points: np.ndarray, polyline: np.ndarray) -> np.ndarray:
    """Each point's distance to a polyline."""
    a, b = polyline[:-1], polyline[1:]
    d = b - a
    lengths2 = np.einsum("ij,ij->i", d, d)
    with np.errstate(invalid="ignore", divide="ignore"):
        t = np.nan_to_num(np.einsum("pij,ij->pi", points[:, None] - a[None], d) / lengths2)
    nearest = a[None] + np.clip(t, 0.0, 1.0)[..., None] * d[None]
    return np.linalg.norm(nearest - points[:, None], axis=2).min(axis=1)


def _overshot(network, plan: StrokePlan, crossing: _Node, end_arc: float, snap: float, side: int | None,
              corner: int | None) -> bool:
    """Whether the stroke from its end (at ``end_arc``, snapped onto ``side`` or ``corner``) to ``crossing``
    overshot that crossing of the same side (or of a side of the corner): see :data:`OVERSHOOT_SNAPS`."""
    graph = network.graph
    if not _on_element(graph, crossing, side, corner) or abs(crossing.arc - end_arc) > OVERSHOOT_SNAPS * snap:
        return False
    sides = [side] if side is not None else sorted(graph.corner_sides.get(corner, ()))
    low, high = sorted((end_arc, crossing.arc))
    piece = plan.walk.points[(plan.arc >= low) & (plan.arc <= high)]
    if not len(piece) or not sides:
        return True
    distance = np.min([_distance_to_path(piece, network.mesher.side_path(graph.sides[s])) for s in sides], axis=0)
    return bool((distance <= snap).all())


def _ends(network, plan: StrokePlan, nodes: list, snap: float) -> list:
    """The stroke's two end nodes added to its crossings, which are cut back to the ends; sorted along the walk."""
    graph = network.graph
    total = float(plan.arc[-1])
    nodes = sorted(nodes, key=lambda n: n.arc)
    ends = []
    for at_start in (True, False):
        point = plan.walk.points[0 if at_start else -1]
        face = int(plan.walk.segment_faces[0 if at_start else -1])
        arc = 0.0 if at_start else total
        # A crossing (or a corner passed) within the snap distance of the end along the stroke: the end is
        # there (the nearest such crossing to the end; the stroke before it is dropped, later crossings kept).
        # So is the nearest crossing of the side (or corner) an end snaps onto, where the end overshot it
        # (OVERSHOOT_SNAPS): the end piece would be a sliver between the snap and the crossing.
        close = [n for n in nodes if (n.arc <= snap if at_start else total - n.arc <= snap)]
        if close:
            ends.append(None)
            nearest_crossing = nodes[0 if at_start else -1]
            following = nodes[1 if at_start else -2] if len(nodes) > 1 else None
            if following is not None and _overshot(network, plan, following, arc, snap, nearest_crossing.side,
                                                   nearest_crossing.corner):
                nodes.remove(nearest_crossing)  # an overshoot: the end is at the following crossing
            continue
        distance, corner = math.inf, None
        if graph.corners:
            ids = list(graph.corners)
            gaps = np.linalg.norm(np.array([graph.corners[c].position for c in ids]) - point, axis=1)
            distance, corner = float(gaps.min()), ids[int(gaps.argmin())]
        first_crossing = (nodes[0] if at_start else nodes[-1]) if nodes else None
        if distance <= snap:
            if first_crossing is not None and _overshot(network, plan, first_crossing, arc, snap, None, corner):
                ends.append(None)  # an overshoot: the end is at the crossing
                continue
            ends.append(_Node(arc, graph.corners[corner].position, graph.corners[corner].triangle, corner=corner))
            continue
        nearest = _nearest_on_sides(network, point, snap) if graph.sides else None
        if nearest is not None and nearest[0] <= snap:
            _, s, side_arc, segment, on_side, side_face = nearest
            side = graph.sides[s]
            if first_crossing is not None and _overshot(network, plan, first_crossing, arc, snap, s, None):
                ends.append(None)  # an overshoot: the end is at the crossing
                continue
            if 0.0 < side_arc < side.length:
                ends.append(_Node(arc, on_side, side_face, side=s, side_arc=side_arc, side_segment=segment))
                continue
        ends.append(_Node(arc, point, face, walk_segment=0 if at_start else len(plan.walk.segment_faces) - 1))
    nodes = _merged(nodes, network.surface.diagonal, snap)
    start, end = ends
    if end is not None and start is not None and end.corner is None and end.side is None and \
            start.corner is None and start.side is None and total > MIN_LOOP_SNAPS * snap and \
            np.linalg.norm(end.point - start.point) <= snap:
        end.same_as = id(start)  # the stroke closes on itself
    return [n for n in [start, *nodes, end] if n is not None]


def _merged(nodes: list, diagonal: float, snap: float) -> list:
    """Crossings found twice (at a point two segments share) or passing one corner, once."""
    out = []
    for node in nodes:
        if node.corner is not None and not node.passed:
            node.passed = (node.arc, node.arc)
        if out and node.same_as is None and out[-1].same_as is None and (
                node.arc - out[-1].arc <= MIN_NODE_GAP * diagonal
                or (node.corner is not None and node.corner == out[-1].corner
                    and node.arc - out[-1].arc <= 2.0 * snap)):
            kept = node if node.corner is not None and out[-1].corner is None else out[-1]
            if kept.corner is not None:
                arcs = [a for n in (node, out[-1]) for a in (n.passed or (n.arc, n.arc))]
                kept.passed = (min(arcs), max(arcs))
            out[-1] = kept
            continue
        out.append(node)
    return out


# ---------------------------------------------------------------- applying
def _apportion(total: int, weights: list[float]) -> list[int]:
    """``total`` split into whole shares of at least 1 in proportion to ``weights`` (largest remainders)."""
    whole = sum(weights) or 1.0
    spare = total - len(weights)
    exact = [spare * w / whole for w in weights]
    shares = [int(math.floor(x)) for x in exact]
    for k in sorted(range(len(weights)), key=lambda k: shares[k] - exact[k])[:spare - sum(shares)]:
        shares[k] += 1
    return [1 + x for x in shares]


def _split_counts(count: int, lengths: list[float], is_default: bool, target: float) -> list[int]:
    """Counts of a side's pieces, so that every patch on the side keeps its parity.

    A default count (even) gives each piece its own even default count; a
    count the user set is shared out by length, adding up to it (plus 2 per
    two pieces it is short of one edge each).
    """
    if is_default:
        return [even_count(length, target) for length in lengths]
    n = len(lengths)
    total = count if count >= n else count + 2 * math.ceil((n - count) / 2)
    return _apportion(total, lengths)


def _slice(path: SurfacePath, surface, cut_at: list) -> list[SurfacePath]:
    """A side's path cut at points ``(arc, segment, point, face)`` in order along it."""
    pieces, points, faces = [], [path.points[0]], [path.point_faces[0]]
    previous = 0
    for _, segment, point, face in cut_at:
        points.extend(path.points[previous + 1:segment + 1])
        faces.extend(path.point_faces[previous + 1:segment + 1])
        points.append(point)
        faces.append(face)
        pieces.append((points, faces))
        points, faces = [point], [face]
        previous = segment
    points.extend(path.points[previous + 1:])
    faces.extend(path.point_faces[previous + 1:])
    pieces.append((points, faces))
    return [locate_path(surface, np.array(p), np.array(f)) for p, f in pieces]


def _drawn_along(piece: SurfacePath, through: np.ndarray, faces: np.ndarray, start, end) -> DrawnCurve:
    """A drawn source whose curve between these corners is ``piece``, through the given points on it (its middle
    point if none)."""
    if not len(through):
        middle = len(piece.points) // 2
        if 0 < middle < len(piece.points) - 1:
            through, faces = piece.points[middle:middle + 1], piece.point_faces[middle:middle + 1]
        else:
            through, faces = 0.5 * (piece.points[:1] + piece.points[1:2]), piece.segment_faces[:1]
    source = DrawnCurve(through, faces, rest_ends=np.stack([start.position, end.position]))
    source.known(start, end, piece)
    return source


def _insert_side(network, a: int, b: int, count: int, source, piece: SurfacePath, is_default: bool) -> int:
    """A new side with its curve already made (a piece of a crossed side, a stretch of the stroke)."""
    graph = network.graph
    side = Side(graph.new_id("side"), (a, b), count, None, source=source, count_is_default=is_default)
    network.mesher.set_curve(side, piece)
    graph.insert(sides=[side])
    graph.emit(sides_added={side.id})
    return side.id


def _drawn_points_on(surface, side: Side, pieces: list[SurfacePath], corners) -> list:
    """A drawn side's drawn points (where its corners are now) on each of its pieces; None for a traced side."""
    if side.source.kind != "drawn":
        return [None] * len(pieces)
    start, end = corners[side.corners[0]], corners[side.corners[1]]
    points, _ = side.source.deformed(surface, start.position, end.position)
    out = []
    for piece in pieces:
        inner = piece.points[1:-1]
        on = np.array([bool(len(inner)) and bool((inner == p).all(axis=1).any()) for p in points], dtype=bool)
        out.append(points[on] if len(points) else points)
    return out


def apply_stroke(network, plan: StrokePlan) -> NetworkChange:
    """Make the corners, sides and patches of a :class:`StrokePlan` as one change; see the module notes."""
    graph, surface = network.graph, network.surface
    if plan.version != graph.version:
        raise NetworkError("the network changed since this stroke was planned: plan it again (plan_stroke)")
    with graph.collecting() as got:
        made = {}       # id(node) -> corner id
        for node in plan.nodes:
            if node.corner is not None:
                made[id(node)] = node.corner
            elif node.same_as is not None and node.same_as in made:
                made[id(node)] = made[node.same_as]
            else:
                made[id(node)] = network._insert_corner(node.point, node.face)
        # Crossed sides: replaced by their pieces; the patches on them come back with the pieces, if they still can.
        new_sides = set()
        replaced_loops = []
        for s in sorted({n.side for n in plan.nodes if n.side is not None}):
            side = graph.sides[s]
            cuts = sorted({(n.side_arc, n.side_segment, made[id(n)]) for n in plan.nodes if n.side == s})
            cut_at = [(a, seg, graph.corners[c].position, graph.corners[c].triangle) for a, seg, c in cuts]
            pieces = _slice(network.mesher.side_path(side), surface, cut_at)
            ends = [side.corners[0]] + [c for _, _, c in cuts] + [side.corners[1]]
            counts = _split_counts(side.count, [p.length for p in pieces], side.count_is_default,
                                    network.target_edge_length)
            drawn = _drawn_points_on(surface, side, pieces, graph.corners)
            users = [(p, graph.patches[p]) for p in graph.side_patches[s]]
            for p, _ in users:
                network.remove_patch(p)
            network.remove_side(s)
            piece_ids = []
            for piece, (a, b), count, points in zip(pieces, zip(ends, ends[1:]), counts, drawn):
                start, end = graph.corners[a], graph.corners[b]
                if points is None:
                    source = TRACED
                else:
                    index = [int(np.flatnonzero((piece.points == p).all(axis=1))[0]) for p in points]
                    source = _drawn_along(piece, points, piece.point_faces[index], start, end)
                piece_ids.append(_insert_side(network, a, b, count, source, piece, side.count_is_default))
                new_sides.add(piece_ids[-1])
            for p, patch in users:
                replaced_loops.append((p, patch, s, piece_ids))
        # The stroke's own sides, between consecutive corners along it.
        stroke_sides = []
        retraced = []
        nodes = plan.nodes
        for first, second in zip(nodes, nodes[1:]):
            a, b = made[id(first)], made[id(second)]
            inside = (plan.through_arc > first.arc) & (plan.through_arc < second.arc)
            # Drawn points the snap moved an end away from are left out (the side would hook back to them),
            # and so are those where the stroke went round a corner it passes: from the corner, the side
            # leaves beyond every side of it the stroke crossed there.
            for node in (first, second):
                if node.corner is not None or node.side is not None:
                    clear = min(plan.snap, 0.25 * (second.arc - first.arc))
                    inside &= np.linalg.norm(plan.through - node.point, axis=1) > clear
                if node.passed:
                    inside &= (plan.through_arc < node.passed[0]) | (plan.through_arc > node.passed[1])
            points = plan.through[inside]
            along = _retraced(network, plan, first, second, a, b)
            if along is not None:
                retraced.append(along)
                continue  # a side there already: a second one would bound a patch of no width
            if a == b:
                if second.arc - first.arc <= 1e-9 * surface.diagonal:
                    continue
                # A loop on one corner: two sides, meeting at a corner half way round.
                if len(points) < 2:
                    continue
                middle = len(points) // 2
                c = network.add_corner(points[middle])
                stroke_sides.append(network.add_side(a, c, curve=points[:middle]) if middle else
                                    network.add_side(a, c, curve=[0.5 * (graph.corners[a].position + points[0])]))
                stroke_sides.append(network.add_side(c, b, curve=points[middle + 1:]) if middle + 1 < len(points)
                                    else network.add_side(c, b, curve=[points[-1]]))
                continue
            if first.walk_segment is not None and second.walk_segment is not None and \
                    all(np.array_equal(n.point, graph.corners[made[id(n)]].position) for n in (first, second)):
                # Both ends on the walk, at their corners: the side is that stretch of it, not walked again.
                # (An end that closes the stroke on its start is not at its corner: it is drawn to it.)
                stroke_sides.append(_stroke_side(network, plan, first, second, a, b, inside))
                continue
            if not len(points):
                points = _middle_of_walk(plan, first.arc, second.arc)
            try:
                stroke_sides.append(network.add_side(a, b, curve=points))
            except NetworkError:
                continue  # the same curve twice between two corners: nothing to add
        new_sides.update(stroke_sides)
        # The sides are all there now: one rotation about the corners serves every look for loops below.
        rotation = Rotation(graph, surface)
        _drop_patches_with_sides_inside(network, plan.touched["patches"], rotation)
        _patch_loops(network, replaced_loops, new_sides, plan.auto_patches, rotation)
    if retraced and not got[0]:
        raise NetworkError(f"the stroke runs along side {retraced[0]} between its corners: there is nothing to add; "
                           "to redraw a side, drag its middle with the select tool")
    return got[0]


def _retraced(network, plan: StrokePlan, first: _Node, second: _Node, a: int, b: int) -> int | None:
    """The side between corners ``a`` and ``b`` that the stroke between two of its nodes runs along (never
    farther from it than :data:`RETRACE_SNAPS` snap distances), or None."""
    graph = network.graph
    if a == b:
        return None
    stretch = plan.walk.points[(plan.arc > first.arc) & (plan.arc < second.arc)]
    if not len(stretch):
        return None
    for s in sorted(graph.corner_sides.get(a, set()) & graph.corner_sides.get(b, set())):
        if _distance_to_path(stretch, network.mesher.side_path(graph.sides[s])).max() <= RETRACE_SNAPS * plan.snap:
            return s
    return None


def _stroke_side(network, plan: StrokePlan, first: _Node, second: _Node, a: int, b: int, inside) -> int:
    """A drawn side along the stroke's walk between two nodes on it, drawn through the resampled points there."""
    walk = plan.walk
    w0, w1 = first.walk_segment, second.walk_segment
    # locate_path drops a node's point where it repeats the walk's, keeping the ends exactly.
    piece = locate_path(network.surface, np.vstack([first.point, walk.points[w0 + 1:w1 + 1], second.point]),
                        np.r_[first.face, walk.point_faces[w0 + 1:w1 + 1], second.face])
    start, end = network.graph.corners[a], network.graph.corners[b]
    source = _drawn_along(piece, plan.through[inside], plan.through_faces[inside], start, end)
    return _insert_side(network, a, b, network.default_count(piece.length), source, piece, True)


def _middle_of_walk(plan: StrokePlan, low: float, high: float) -> np.ndarray:
    """The walk's point half way (by arc length) between two places on it, as one drawn point."""
    middle = 0.5 * (low + high)
    k = int(np.clip(np.searchsorted(plan.arc, middle) - 1, 0, len(plan.arc) - 2))
    span = plan.arc[k + 1] - plan.arc[k]
    fraction = 0.0 if span <= 0 else (middle - plan.arc[k]) / span
    return (plan.walk.points[k] + fraction * (plan.walk.points[k + 1] - plan.walk.points[k]))[None]


def _drop_patches_with_sides_inside(network, patches, rotation: Rotation | None = None) -> None:
    """Remove the patches (of those given, still there) that a new side now reaches into."""
    graph = network.graph
    for p in patches:
        patch = graph.patches.get(p)
        if patch is None:
            continue
        faces = face_loops(graph, network.surface, [(patch.sides[0], patch.forward[0])], MAX_LOOP_SIDES, rotation)
        if not faces or sorted(x for x, _ in faces[0]) != sorted(patch.sides):
            network.remove_patch(p)


def _patch_loops(network, replaced_loops, new_sides: set, auto_patches: bool,
                 rotation: Rotation | None = None) -> None:
    """Patches back on crossed sides where they still bound a face, and new patches in the loops closed
    (``rotation``: the graph's, if one is made already; patches coming and going leave it as it is)."""
    graph, surface = network.graph, network.surface
    rotation = rotation or Rotation(graph, surface)
    for p, patch, s, pieces in replaced_loops:
        k = patch.sides.index(s)
        forward = patch.forward[k]
        inserted = pieces if forward else pieces[::-1]
        loop = list(patch.sides[:k]) + inserted + list(patch.sides[k + 1:])
        if any(x not in graph.sides for x in loop) or len(loop) > MAX_LOOP_SIDES:
            continue
        # The pieces run the way the side did, so the loop's first side keeps the patch's direction.
        start_dart = (loop[0], patch.forward[0])
        faces = face_loops(graph, surface, [start_dart], MAX_LOOP_SIDES, rotation)
        if faces and sorted(x for x, _ in faces[0]) == sorted(loop):
            try:
                network._add_patch(loop, None, make_even=False, recountable=set())
            except NetworkError:
                pass
    if not auto_patches:
        return
    darts = [(s, f) for s in sorted(new_sides) if s in graph.sides for f in (True, False)]
    patched = {frozenset(q.sides) for q in graph.patches.values()}
    parts = None
    for walk in face_loops(graph, surface, darts, MAX_LOOP_SIDES, rotation):
        sides = [x for x, _ in walk]
        if frozenset(sides) in patched or len(sides) < 2:
            continue
        forward = [f for _, f in walk]
        try:
            facing = network.mesher.facing([graph.sides[x] for x in sides], forward)
            if facing <= 0:
                continue
            parts = drawing_parts(graph) if parts is None else parts
            if _holds_another_part(network, sides, forward, parts):
                continue  # a loop round sides it does not touch: not a patch
            network._add_patch(sides, None, make_even=True, recountable=new_sides, facing=(forward, facing))
        except NetworkError:
            continue
        patched.add(frozenset(sides))


def _holds_another_part(network, sides: list, forward: list, parts: dict) -> bool:
    """Whether the region a loop (counter-clockwise) would fill holds a side of a part of the drawing the loop is
    not joined to (its face walk does not see it): the triangles wholly inside hold a point of its curve."""
    from .region import PatchRegion

    graph, mesher = network.graph, network.mesher
    own = parts.get(sides[0])
    others = [s for s, part in parts.items() if part != own and s in graph.sides]
    if not others:
        return False
    region = mesher.region(Patch(-1, tuple(sides), tuple(forward)))
    mesher.regions.pop(-1, None)  # made for the question only
    if not isinstance(region, PatchRegion):
        return False
    inside = np.unique(region.parents[region.n_cut_faces:region.n_surface_faces])
    faces = np.concatenate([mesher.side_path(graph.sides[s]).segment_faces for s in others])
    return bool(np.isin(faces, inside).any())


def removed_records(before: dict, change: NetworkChange) -> dict:
    """The records in ``before`` of the elements ``change`` removed (what undoing it restores)."""
    return {"corners": [r for r in before.get("corners", []) if r["id"] in change.corners_removed],
            "sides": [r for r in before.get("sides", []) if r["id"] in change.sides_removed],
            "patches": [r for r in before.get("patches", []) if r["id"] in change.patches_removed]}


# ---------------------------------------------------------------- joining
#: Two sides that turn less than this (degrees) at a corner run on through it: a split, not a bend, so an
#: erase that leaves them alone there joins them (:func:`turn_at_corner`).
STRAIGHT_THROUGH_DEGREES = 30.0


def turn_at_corner(network, corner_id: int, sides=None) -> float:
    """How far (degrees, 0 straight on, 180 back) two sides turn at a corner, each seen from a point one target
    edge length along it (at most half way): the corner's two sides, or the two ``sides`` of it given; else
    NetworkError."""
    graph = network.graph
    at = sorted(graph.corner_sides[network.corner(corner_id).id])
    if sides is not None:
        if len(set(sides)) != 2 or not set(sides) <= set(at):
            raise NetworkError(f"a turn at corner {corner_id} is between two of its sides {at}, got {list(sides)}")
        at = sorted(sides)
    elif len(at) != 2:
        raise NetworkError(f"corner {corner_id} joins {len(at)} sides: a turn is between two")
    centre = graph.corners[corner_id].position
    away = []
    for s in at:
        side = graph.sides[s]
        curve = side.curve if side.corners[0] == corner_id else side.curve[::-1]
        arc = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(curve, axis=0), axis=1))]
        reach = min(network.target_edge_length, 0.5 * arc[-1])
        point = np.array([np.interp(reach, arc, curve[:, k]) for k in range(3)])
        away.append(point - centre)
    incoming, outgoing = -away[0], away[1]
    norms = np.linalg.norm(incoming) * np.linalg.norm(outgoing)
    if norms == 0:
        return 180.0
    return float(np.degrees(np.arccos(np.clip(incoming @ outgoing / norms, -1.0, 1.0))))


def join_at_corner(network, corner_id: int) -> NetworkChange:
    """Remove a corner where exactly two sides meet, the two becoming one drawn side through it (the undo of a
    stroke's split): its curve the two curves end to end, its count their sum, the patches on them back (new
    ids, the default fill) with the joined side in their loops."""
    graph, surface = network.graph, network.surface
    corner = network.corner(corner_id)
    at = sorted(graph.corner_sides[corner_id])
    if len(at) != 2:
        raise NetworkError(f"corner {corner_id} joins {len(at)} side{'s' if len(at) != 1 else ''}: only a corner "
                           "where exactly two sides meet can be removed by joining them")
    first, second = (graph.sides[s] for s in at)
    # Oriented a -> corner -> b.
    into = first.corners[1] == corner_id
    out_of = second.corners[0] == corner_id
    a = first.corners[0] if into else first.corners[1]
    b = second.corners[1] if out_of else second.corners[0]
    if a == b:
        raise NetworkError(f"the two sides at corner {corner_id} both end at corner {a}: joined, they would be a "
                           "loop on one corner, so the corner stays")
    paths = [network.mesher.side_path(first), network.mesher.side_path(second)]
    pieces = [(p.points, p.point_faces) if forward else (p.points[::-1], p.point_faces[::-1])
              for p, forward in zip(paths, (into, out_of))]
    path = locate_path(surface, np.vstack([pieces[0][0], pieces[1][0][1:]]),
                       np.r_[pieces[0][1], pieces[1][1][1:]])
    start, end = graph.corners[a], graph.corners[b]
    through, faces = [], []
    for side, (points, point_faces), forward in zip((first, second), pieces, (into, out_of)):
        if side.source.kind == "drawn":
            drawn, triangles = side.source.deformed(surface, *(graph.corners[c].position for c in side.corners))
            drawn, triangles = (drawn, triangles) if forward else (drawn[::-1], triangles[::-1])
        else:
            middle = len(points) // 2
            drawn, triangles = points[middle:middle + 1], point_faces[middle:middle + 1]
        through.append(drawn)
        faces.append(triangles)
    # Drawn through where the corner was, so it deforms with its corners as the two sides did.
    at_corner = len(through[0])
    through = np.vstack([through[0], corner.position[None], through[1]])
    faces = np.concatenate([faces[0], [corner.triangle], faces[1]])
    if len(through) > MAX_DRAWN_POINTS:
        keep = np.union1d(np.linspace(0, len(through) - 1, MAX_DRAWN_POINTS - 1).astype(int), [at_corner])
        through, faces = through[keep], faces[keep]
    source = DrawnCurve(through, faces, rest_ends=np.stack([start.position, end.position]))
    source.known(start, end, path)
    graph.check_join(a, b, source)
    count = first.count + second.count
    # A default count stays one (recounted with the density) only if both halves' were.
    is_default = first.count_is_default and second.count_is_default
    users = [graph.patches[p] for p in graph.side_patches[first.id]]
    with graph.collecting() as got:
        for patch in users:
            network._remove_patch(patch.id)
        network._remove_side(first.id)
        network._remove_side(second.id)
        network._remove_corner(corner_id)
        joined = _insert_side(network, a, b, count, source, path, is_default)
        for patch in users:
            loop = [joined if s in (first.id, second.id) else s for s in patch.sides]
            # The two sides follow each other round the loop: the joined side takes the first one's place.
            loop = [s for k, s in enumerate(loop) if s != joined or loop[k - 1] != joined]
            network._add_patch(loop, None, make_even=False, recountable=set())
        # With no patch on them (the stroke that split them erased), the faces beside it may be loops to fill.
        _patch_loops(network, [], {joined} if not users else set(), network.auto_patches)
    return got[0]
