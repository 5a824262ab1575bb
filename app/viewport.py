"""Drawing the network over the surface, and turning screen positions back
into things on it.

:class:`Viewport` owns the VTK actors of one pyvista plotter (the editor's
``QtInteractor`` or an off-screen ``pyvista.Plotter`` for ``quadfill
render``) and knows nothing about the model: it is fed plain arrays, one
call per changed element, so the window can redraw only what a model change
event names.

Render settings are chosen for software OpenGL (llvmpipe under Xvfb, where
the tests and most CI renders run):

* no multisampling, no FXAA, no SSAA: multisampling costs 3-4x per frame on
  llvmpipe and FXAA makes renders differ between runs, which would make
  screenshot baselines flaky;
* the camera is the user's: pyvista resets it whenever an actor is added
  to a plotter whose camera it thinks unset, so every actor is added with
  ``reset_camera=False`` and only :meth:`Viewport.frame_all` and the
  camera functions move it;
* quads, sides and marks are lifted off the surface along its normals
  (outward, smoothed: :mod:`app.clearance`) by a small fraction of the
  surface's size plus the height of the bumps around them, and the surface
  itself is pushed back with VTK's polygon offset. Both are needed: the
  quads' faces are chords between vertices that lie on the surface, so on a
  convex region, or a noisy scan's bumps, the surface rises above them and
  no depth offset alone keeps them visible (a depth offset is in depth-buffer
  steps, whose size in the scene changes with the zoom).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Hashable, Sequence

import numpy as np
import pyvista as pv

from quadcore.network.symmetry import SymmetryPlane

from . import camera
from .clearance import bump_clearance, overlay_normals

__all__ = [
    "Viewport",
    "Pick",
    "PICK_TOLERANCE_PX",
    "VALENCE_COLORS",
    "STYLE",
]

#: Colours of irregular vertices, as in the paper: valence 3 orange,
#: valence 5 blue; any other valence (2, 6, ... at patch corners) purple.
VALENCE_COLORS = {3: (1.0, 0.55, 0.0), 5: (0.1, 0.35, 1.0)}
OTHER_VALENCE_COLOR = (0.6, 0.1, 0.7)

#: Colours and sizes, kept in one place so tests and the legend agree.
STYLE = {
    "background": (0.16, 0.17, 0.19),
    "surface": (0.78, 0.78, 0.76),
    "quad_face": (0.55, 0.72, 0.86),
    "quad_face_selected": (0.72, 0.86, 0.60),
    "quad_edge": (0.10, 0.16, 0.24),
    "side": (0.15, 0.25, 0.65),
    "side_selected": (1.0, 0.85, 0.1),
    "side_odd": (0.9, 0.1, 0.1),
    "side_highlight": (0.25, 0.95, 1.0),
    "side_strip": (1.0, 0.45, 0.05),
    "side_erase": (1.0, 0.25, 0.25),
    "stroke": (0.35, 1.0, 0.45),
    "stroke_width": 3.0,
    "snap": (1.0, 0.2, 0.95),
    "snap_size": 22.0,
    "label_text": (1.0, 1.0, 1.0),
    "label_background": (0.08, 0.10, 0.16),
    "label_size": 15,
    "corner": (0.95, 0.95, 0.95),
    "corner_selected": (1.0, 0.85, 0.1),
    "corner_pending": (0.2, 0.85, 0.3),
    "odd_patch_fill": (0.95, 0.35, 0.30),
    "side_problem": (0.92, 0.15, 0.80),
    "quad_face_problem": (0.86, 0.62, 0.86),
    "folded_face": (0.95, 0.10, 0.75),
    "mirror_plane": (0.55, 0.80, 1.0),
    "corner_size": 13.0,
    "irregular_size": 10.0,
    "side_width": 4.0,
    "edge_width": 1.0,
}


#: How near (display pixels) the pointer must be to a corner or a side to pick it.
PICK_TOLERANCE_PX = 9.0


@dataclass(frozen=True)
class Pick:
    """What a screen position points at.

    Attributes
    ----------
    kind : {"corner", "side", "patch", "surface", "none"}
        The nearest thing under the cursor, in that order of precedence.
    key : hashable or None
        Id of the corner, side or patch (``None`` for surface and none).
    point : numpy.ndarray or None
        The surface point under the cursor (``None`` if the ray misses).
    triangle : int
        Surface triangle under the cursor, ``-1`` if none.
    screen : tuple of float or None
        The display position picked (VTK pixels, y up), for gestures drawn
        on the screen (an erase stroke).
    anchor : numpy.ndarray or None
        The picked corner's position, or the point of the picked side's
        curve nearest the cursor on the screen: where a stroke ending here
        joins the network.
    """

    kind: str
    key: Hashable | None = None
    point: np.ndarray | None = None
    triangle: int = -1
    screen: tuple[float, float] | None = None
    anchor: np.ndarray | None = None


def _faces_to_cells(faces: np.ndarray) -> np.ndarray:
    faces = np.asarray(faces, dtype=np.int64)
    if faces.size == 0:
        return np.empty(0, dtype=np.int64)
    n = faces.shape[1]
    return np.hstack([np.full((len(faces), 1), n, dtype=np.int64), faces]).ravel()


def _segment_distances(a: np.ndarray, b: np.ndarray, x: float, y: float) -> tuple[np.ndarray, np.ndarray]:
    """For each screen segment from ``a`` to ``b`` (each (n, 2)): the parameter of its point
    nearest (x, y) and that point's squared distance, each (n,)."""
    ab = b - a
    t = np.clip(((np.array([x, y]) - a) * ab).sum(axis=1) / np.maximum((ab ** 2).sum(axis=1), 1e-12), 0.0, 1.0)
    return t, ((a + t[:, None] * ab - np.array([x, y])) ** 2).sum(axis=1)


def _segment_crossings(q0, q1, p0, p1) -> tuple[np.ndarray, np.ndarray]:
    """Where 2D segments q (m of them) and p (k) cross: parameters t (along q) and u (along p),
    each (m, k); a pair crosses where both lie in [0, 1] (parallel pairs get NaN)."""
    r = (q1 - q0)[:, None, :]
    s = (p1 - p0)[None, :, :]
    d = (p0[None, :, :] - q0[:, None, :])
    denom = r[..., 0] * s[..., 1] - r[..., 1] * s[..., 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (d[..., 0] * s[..., 1] - d[..., 1] * s[..., 0]) / denom
        u = (d[..., 0] * r[..., 1] - d[..., 1] * r[..., 0]) / denom
    parallel = np.abs(denom) < 1e-12
    t[parallel] = np.nan
    u[parallel] = np.nan
    return t, u


def _polylines(points: np.ndarray, lengths) -> pv.PolyData:
    """Consecutive runs of ``points`` as separate polylines, ``lengths`` points each (each at least 2)."""
    line = pv.PolyData(np.asarray(points, dtype=float))
    starts = np.concatenate([[0], np.cumsum(lengths)[:-1]])
    line.lines = np.concatenate([np.concatenate([[n], start + np.arange(n)]) for start, n in zip(starts, lengths)])
    return line


def _polyline(points: np.ndarray) -> pv.PolyData:
    points = np.asarray(points, dtype=float)
    line = pv.PolyData(points)
    if len(points) >= 2:
        line.lines = np.concatenate([[len(points)], np.arange(len(points))])
    return line


class Viewport:
    """The actors of one plotter, updated element by element.

    Parameters
    ----------
    plotter : pyvista.Plotter or pyvistaqt.QtInteractor
        Where to draw. Its anti-aliasing is switched off (see module notes).
    """

    def __init__(self, plotter) -> None:
        self.plotter = plotter
        self.surface = None  # quadcore Surface, for ray picking and normals
        self._surface_actor = None
        self._lift = 0.0
        self._vertex_normals: np.ndarray | None = None  # unit lift directions (app.clearance)
        self._clearance: np.ndarray | None = None  # per surface vertex, how high the bumps around it rise
        self._corners: dict[Hashable, np.ndarray] = {}
        self._corner_state: dict[Hashable, str] = {}
        self._corner_actor = None
        self._sides: dict[Hashable, np.ndarray] = {}
        self._segments = None  # every drawn side's segments in one table, for picking (see _side_segments)
        self._side_actors: dict[Hashable, object] = {}
        self._patch_actors: dict[Hashable, list] = {}
        self._patch_of_actor: dict[int, Hashable] = {}
        self._label_actors: list = []  # vtkTextActor, reused; the first len(labels) are shown
        self._label_points: list[np.ndarray] = []  # where the shown labels are, on the surface
        self._message_actor = None
        self._plane_actors: list = []  # the symmetry plane, drawn faintly
        self._stroke_actors: dict[str, object] = {}  # the sketch preview: "line", "snap", "corners"
        self._overlay = None  # the renderer they are drawn in, over the scene
        self.pick_tolerance_px = PICK_TOLERANCE_PX
        try:
            plotter.disable_anti_aliasing()
        except Exception:  # not enabled, or an old pyvista: nothing to undo
            pass
        plotter.set_background(STYLE["background"])
        # Lines drawn over coincident polygons (quad edges over quad faces)
        # need VTK's coincident-topology offset; it is a process-wide switch.
        import vtkmodules.vtkRenderingCore as rc

        rc.vtkMapper.SetResolveCoincidentTopologyToPolygonOffset()

    # ------------------------------------------------------------- surface
    @staticmethod
    def surface_mesh(surface) -> pv.PolyData:
        """The drawable mesh of a surface, with point normals.

        No GL work: the window computes it in its loader thread, because on
        a million triangles the normals alone take about a second.
        """
        mesh = surface.to_polydata()
        mesh = mesh.compute_normals(cell_normals=False, split_vertices=False,
                                    auto_orient_normals=False, consistent_normals=False)
        lift = overlay_normals(surface.points, surface.triangles, mesh.point_data["Normals"])
        mesh.point_data["lift_normals"] = lift
        mesh.point_data["bump_clearance"] = bump_clearance(surface.points, surface.triangles, lift)
        mesh.point_data.active_scalars_name = None  # drawn in one colour, not by these
        return mesh

    def set_surface(self, surface, mesh: pv.PolyData | None = None) -> None:
        """Show a surface and forget everything drawn over the previous one.

        Parameters
        ----------
        surface : quadcore.surface.Surface
            The surface; kept for ray picking and for lifting overlays off it.
        mesh : pyvista.PolyData, optional
            Its :meth:`surface_mesh`, if already computed.
        """
        self.clear_network()
        if self._surface_actor is not None:
            self.plotter.remove_actor(self._surface_actor, render=False)
        self.surface = surface
        if mesh is None:
            mesh = self.surface_mesh(surface)
        self._vertex_normals = np.asarray(mesh.point_data["lift_normals"], dtype=float)
        self._lift = 1.5e-3 * float(surface.diagonal)
        self._clearance = np.asarray(mesh.point_data["bump_clearance"], dtype=float)
        self._surface_actor = self.plotter.add_mesh(
            mesh, color=STYLE["surface"], smooth_shading=True, name="surface",
            pickable=False, render=False, specular=0.15, reset_camera=False)
        mapper = self._surface_actor.GetMapper()
        mapper.SetRelativeCoincidentTopologyPolygonOffsetParameters(2.0, 2.0)
        self.frame_all(render=False)

    def _lifted(self, points: np.ndarray) -> np.ndarray:
        """Points moved off the surface along its normals, for drawing only."""
        points = np.asarray(points, dtype=float).reshape(-1, 3)
        return points + self._lift_dir(points)

    # ------------------------------------------------------------- network
    def clear_network(self) -> None:
        """Remove every corner, side, patch and label actor."""
        self.set_labels([], render=False)
        for key in list(self._side_actors):
            self.remove_side(key, render=False)
        for key in list(self._patch_actors):
            self.remove_patch(key, render=False)
        self._corners.clear()
        self._corner_state.clear()
        self._redraw_corners()

    def set_corners(self, corners: dict, states: dict | None = None, *, render: bool = True) -> None:
        """Replace the drawn corners.

        Parameters
        ----------
        corners : dict
            Corner id -> position (3,).
        states : dict, optional
            Corner id -> ``"selected"`` or ``"pending"``; others are plain.
        """
        self._corners = {k: np.asarray(v, dtype=float) for k, v in corners.items()}
        self._corner_state = dict(states or {})
        self._redraw_corners()
        if render:
            self.plotter.render()

    def _redraw_corners(self) -> None:
        if self._corner_actor is not None:
            self.plotter.remove_actor(self._corner_actor, render=False)
            self._corner_actor = None
        if not self._corners:
            return
        keys = list(self._corners)
        pts = self._lifted(np.array([self._corners[k] for k in keys]))
        colors = np.array([
            STYLE["corner_" + self._corner_state[k]] if k in self._corner_state else STYLE["corner"]
            for k in keys
        ])
        cloud = pv.PolyData(pts)
        cloud.point_data["rgb"] = (colors * 255).astype(np.uint8)
        self._corner_actor = self.plotter.add_mesh(
            cloud, scalars="rgb", rgb=True, point_size=STYLE["corner_size"],
            render_points_as_spheres=True, pickable=False, render=False,
            name="corners", lighting=False, reset_camera=False)

    def _lift_dir(self, points: np.ndarray) -> np.ndarray:
        """The base offset off the surface at these points (zero for bad points).

        Along the nearest surface vertex's lift direction, by the base lift
        plus the height the bumps around that vertex rise above it, so a
        scan's noise does not hide what is drawn between such points.
        """
        points = np.asarray(points, dtype=float).reshape(-1, 3)
        out = np.zeros_like(points)
        if self.surface is None or self._vertex_normals is None or len(points) == 0:
            return out
        ok = np.isfinite(points).all(axis=1)
        if ok.any():
            ids = self.surface.nearest_vertices(points[ok])
            out[ok] = (self._lift + self._clearance[ids])[:, None] * self._vertex_normals[ids]
        return out

    def _lifted_quads(self, points: np.ndarray, faces: np.ndarray) -> np.ndarray:
        """Quad vertices lifted enough that the surface cannot poke through.

        A quad's face is a chord plane between four surface points, so it
        sinks below a convex surface by about its size squared over the
        curvature radius: large quads (near irregular vertices, or coarse
        counts) need more lift than the fixed one. Interior vertices are
        lifted by a fraction of their incident edge length on top of it;
        boundary vertices keep the base lift so they stay on the drawn sides.
        """
        points = np.asarray(points, dtype=float)
        faces = np.asarray(faces, dtype=np.int64)
        edges = np.stack([faces, np.roll(faces, -1, axis=1)], axis=-1).reshape(-1, 2)
        lengths = np.linalg.norm(points[edges[:, 0]] - points[edges[:, 1]], axis=1)
        total = np.zeros(len(points))
        count = np.zeros(len(points))
        np.add.at(total, edges.ravel(), np.repeat(lengths, 2))
        np.add.at(count, edges.ravel(), 1.0)
        mean_len = total / np.maximum(count, 1.0)
        # Edges used by one face are on the boundary.
        lo, hi = np.minimum(edges[:, 0], edges[:, 1]), np.maximum(edges[:, 0], edges[:, 1])
        key = lo * len(points) + hi  # one integer per undirected edge: a 1-D unique is fast
        _, inverse, uses = np.unique(key, return_inverse=True, return_counts=True)
        single = uses[inverse] == 1
        on_boundary = np.zeros(len(points), dtype=bool)
        on_boundary[lo[single]] = True
        on_boundary[hi[single]] = True
        extra = np.where(on_boundary, 0.0, 0.12 * mean_len)
        base = self._lift_dir(points)
        length = np.linalg.norm(base, axis=1)
        scale = np.divide(length + extra, length, out=np.ones(len(points)), where=length > 0)
        return points + base * scale[:, None]

    def _odd_fill(self, outline: np.ndarray) -> pv.PolyData:
        """A warning-coloured cap over a patch that has no quads.

        Concentric rings from the boundary to its centre, projected onto the
        surface and lifted like quads, so the cap follows the curvature
        instead of cutting through the model as a flat fan would.
        """
        n = len(outline)
        centre = outline.mean(axis=0)
        rings = [outline + (centre - outline) * t for t in (0.0, 0.25, 0.5, 0.75)]
        pts = np.vstack(rings + [centre[None]])
        if self.surface is not None:
            pts[n:] = self.surface.project(pts[n:])[0]
        pts = pts + self._lift_dir(pts) * 1.2
        cells = []
        for r in range(3):
            a = r * n + np.arange(n)
            b = r * n + (np.arange(n) + 1) % n
            cells.append(np.column_stack([a, b, b + n]))
            cells.append(np.column_stack([a, b + n, a + n]))
        a = 3 * n + np.arange(n)
        cells.append(np.column_stack([a, 3 * n + (np.arange(n) + 1) % n, np.full(n, 4 * n)]))
        return pv.PolyData(pts, _faces_to_cells(np.vstack(cells)))

    def _show(self, slot: dict, name: str, mesh: pv.PolyData, style: dict) -> None:
        """Show ``mesh`` in the actor ``slot[name]``, reusing it when it exists.

        Re-creating actors through ``add_mesh`` costs milliseconds each in
        pyvista's Python layer and makes VTK upload new buffers; a spinbox
        step must stay within a frame, so an existing actor only gets the
        new data and colour.
        """
        actor = slot.get(name)
        if actor is not None:
            actor.GetMapper().SetInputData(mesh)
            prop = actor.GetProperty()
            if "color" in style:
                prop.SetColor(*style["color"])
            if "line_width" in style:
                prop.SetLineWidth(style["line_width"])
            return
        slot[name] = self.plotter.add_mesh(mesh, render=False, reset_camera=False, **style)

    def _drop(self, slot: dict, name: str) -> None:
        actor = slot.pop(name, None)
        if actor is not None:
            self._patch_of_actor.pop(id(actor), None)
            self.plotter.remove_actor(actor, render=False)

    def set_side(self, key, points: np.ndarray, state: str = "", *, render: bool = True) -> None:
        """Draw (or redraw) one side as a polyline on the surface.

        Parameters
        ----------
        key : hashable
            Side id.
        points : array_like of shape (n, 3)
            The side's curve on the surface, corner to corner.
        state : {"", "selected", "highlight", "strip", "erase", "odd", "problem"}
            How to colour it.
        """
        points = np.asarray(points, dtype=float).reshape(-1, 3)
        color = STYLE["side_" + state] if state else STYLE["side"]
        width = STYLE["side_width"] * (1.6 if state in ("selected", "highlight", "strip", "erase") else 1.0)
        slot = self._side_actors.setdefault(key, {})
        previous = self._sides.get(key)
        if previous is not None and "line" in slot and previous.shape == points.shape \
                and np.array_equal(previous, points):
            # Same curve (a count step does not move it): restyle only.
            prop = slot["line"].GetProperty()
            prop.SetColor(*color)
            prop.SetLineWidth(width)
            if render:
                self.plotter.render()
            return
        self._sides[key] = points
        self._segments = None
        if len(points) < 2:
            self._drop(slot, "line")
        else:
            line = _polyline(points + 1.5 * self._lift_dir(points))
            self._show(slot, "line", line, dict(color=color, line_width=width, pickable=False,
                                                lighting=False, name=f"side-{key}"))
        if render:
            self.plotter.render()

    def remove_side(self, key, *, render: bool = True) -> None:
        """Forget one side's drawing (no error if it is not drawn)."""
        if self._sides.pop(key, None) is not None:
            self._segments = None
        slot = self._side_actors.pop(key, {})
        for name in list(slot):
            self._drop(slot, name)
        if render:
            self.plotter.render()

    def set_patch(self, key, points: np.ndarray | None, faces: np.ndarray | None,
                  irregular: Sequence[tuple[int, int]] = (), *, state: str = "",
                  outline: np.ndarray | None = None, folded: Sequence[int] = (),
                  render: bool = True) -> None:
        """Draw (or redraw) one patch.

        Parameters
        ----------
        key : hashable
            Patch id.
        points : array_like of shape (V, 3) or None
            The patch's embedded quad mesh vertices (on the surface); ``None``
            for a patch that cannot be filled (odd total).
        faces : array_like of shape (F, 4) or None
            Quads, indices into ``points``.
        irregular : sequence of (vertex index, valence)
            Irregular vertices to mark, coloured by valence.
        state : {"", "selected", "problem", "odd"}
            ``"odd"`` draws ``outline`` (the patch's boundary points) as a
            warning-coloured polygon fan instead of quads; ``"problem"``
            (quads that are not usable as they are) tints the quads.
        outline : array_like of shape (n, 3), optional
            Boundary loop, used for odd patches.
        folded : sequence of int
            Faces that fold over or flip against the surface, drawn over
            the quads in the problem colour.
        """
        slot = self._patch_actors.setdefault(key, {})
        if points is not None and faces is not None and len(faces):
            self._drop(slot, "odd")
            pts = self._lifted_quads(points, faces)
            mesh = pv.PolyData(pts, _faces_to_cells(faces))
            color = {"selected": STYLE["quad_face_selected"],
                     "problem": STYLE["quad_face_problem"]}.get(state, STYLE["quad_face"])
            self._show(slot, "quads", mesh, dict(
                color=color, show_edges=True, edge_color=STYLE["quad_edge"],
                line_width=STYLE["edge_width"], name=f"patch-{key}", pickable=True,
                ambient=0.25, diffuse=0.8))
            self._patch_of_actor[id(slot["quads"])] = key
            irregular = list(irregular)
            if irregular:
                ids = np.array([i for i, _ in irregular], dtype=np.int64)
                cols = np.array([VALENCE_COLORS.get(v, OTHER_VALENCE_COLOR) for _, v in irregular])
                cloud = pv.PolyData(pts[ids] + 0.5 * self._lift_dir(pts[ids]))
                cloud.point_data["rgb"] = (cols * 255).astype(np.uint8)
                self._show(slot, "irregular", cloud, dict(
                    scalars="rgb", rgb=True, point_size=STYLE["irregular_size"],
                    render_points_as_spheres=True, pickable=False, name=f"irregular-{key}",
                    lighting=False))
                slot["irregular"].SetVisibility(True)
            elif "irregular" in slot:
                # Hidden, not removed: stepping a count often toggles a patch
                # between the regular grid and a pattern with irregular
                # vertices, and re-adding an actor costs far more than this.
                slot["irregular"].SetVisibility(False)
            folded = np.asarray(folded, dtype=np.int64)
            if len(folded):
                # Over the quads (lifted a little more), so a fold shows from either side.
                over = pts + 0.5 * self._lift_dir(pts)
                self._show(slot, "folded", pv.PolyData(over, _faces_to_cells(np.asarray(faces)[folded])), dict(
                    color=STYLE["folded_face"], show_edges=True, edge_color=STYLE["quad_edge"],
                    line_width=STYLE["edge_width"], name=f"folded-{key}", pickable=False,
                    ambient=0.5, diffuse=0.6))
                slot["folded"].SetVisibility(True)
            elif "folded" in slot:
                slot["folded"].SetVisibility(False)
        else:
            self._drop(slot, "quads")
            self._drop(slot, "irregular")
            self._drop(slot, "folded")
            if outline is not None and len(outline) >= 3:
                fill = self._odd_fill(np.asarray(outline, dtype=float))
                self._show(slot, "odd", fill, dict(
                    color=STYLE["odd_patch_fill"], opacity=0.55, name=f"patch-{key}",
                    pickable=True, lighting=False))
                self._patch_of_actor[id(slot["odd"])] = key
            else:
                self._drop(slot, "odd")
        if render:
            self.plotter.render()

    def remove_patch(self, key, *, render: bool = True) -> None:
        """Forget one patch's drawing (no error if it is not drawn)."""
        slot = self._patch_actors.pop(key, {})
        for name in list(slot):
            self._drop(slot, name)
        if render:
            self.plotter.render()

    # ------------------------------------------------------ sketch preview
    def set_stroke(self, pieces, *, erasing: bool = False, snap=None, corners=None, mirror=None,
                   render: bool = True) -> None:
        """Show the stroke being drawn and where its end snaps to; no pieces: nothing.

        Parameters
        ----------
        pieces : sequence of array_like of shape (n, 3)
            The stroke's samples on the surface, in drawing order: one
            polyline for each stretch the pointer stayed on the surface.
        erasing : bool
            Draw it in the erase colour.
        snap : array_like (3,), optional
            Where the stroke's end would join the network (a corner, or a
            point on a side): a marker is drawn there.
        corners : array_like (k, 3), optional
            Where the stroke's corners will be (its crossings): small
            markers in the snap colour.
        mirror : (str, float), optional
            The symmetry plane ``(axis, offset)``: the mirror image of the
            stroke, its snap and its corners are drawn too (what the model
            makes on the other half).
        """
        pieces = [np.asarray(piece, dtype=float).reshape(-1, 3) for piece in pieces]
        pieces = [piece for piece in pieces if len(piece) >= 2]
        if mirror is not None:
            reflect = SymmetryPlane("xyz".index(mirror[0]), mirror[1]).reflect
            pieces = pieces + [reflect(piece) for piece in pieces]
            snap = None if snap is None else np.vstack([snap, reflect(snap)]).reshape(-1, 3)
            corners = None if corners is None else np.vstack([corners, reflect(corners)]).reshape(-1, 3)
        slot = self._stroke_actors
        if pieces:
            points = np.vstack(pieces)
            line = _polylines(points + 2.0 * self._lift_dir(points), [len(piece) for piece in pieces])
            self._show_on_top("line", line, dict(
                color=STYLE["side_erase" if erasing else "stroke"], line_width=STYLE["stroke_width"],
                pickable=False, lighting=False, name="stroke"))
        elif "line" in slot:
            slot["line"].SetVisibility(False)  # kept: the next stroke reuses it
        if snap is not None:
            mark = pv.PolyData(self._lifted(np.asarray(snap, dtype=float).reshape(-1, 3)))
            self._show_on_top("snap", mark, dict(
                color=STYLE["snap"], point_size=STYLE["snap_size"], render_points_as_spheres=True,
                pickable=False, lighting=False, name="snap", opacity=0.7))
        elif "snap" in slot:
            slot["snap"].SetVisibility(False)
        corners = np.empty((0, 3)) if corners is None else np.asarray(corners, dtype=float).reshape(-1, 3)
        if len(corners):
            self._show_on_top("corners", pv.PolyData(self._lifted(corners)), dict(
                color=STYLE["snap"], point_size=STYLE["corner_size"], render_points_as_spheres=True,
                pickable=False, lighting=False, name="stroke-corners"))
        elif "corners" in slot:
            slot["corners"].SetVisibility(False)
        if render:
            self.plotter.render()

    def _shown_points(self, name: str) -> np.ndarray:
        """The points a preview actor draws now (lifted), (n, 3); none if it is hidden."""
        actor = self._stroke_actors.get(name)
        if actor is None or not actor.GetVisibility():
            return np.empty((0, 3))
        return np.asarray(actor.GetMapper().GetInput().points)

    @property
    def shown_stroke_corners(self) -> np.ndarray:
        """Where the preview marks the stroke's corners to come (lifted), (k, 3)."""
        return self._shown_points("corners")

    def _show_on_top(self, name: str, mesh: pv.PolyData, style: dict) -> None:
        """Show a preview actor in a renderer layered over the scene, so that no quad hides it.

        The samples of a stroke lie on the surface where it is seen, but a
        patch's quads are lifted off it by up to a tenth of their size: in
        the scene itself a stroke across patches is cut to dashes.
        """
        import vtkmodules.vtkRenderingCore as rc

        slot = self._stroke_actors
        if self._overlay is None:
            self._overlay = rc.vtkRenderer()
            self._overlay.SetLayer(1)
            self._overlay.InteractiveOff()
            window = self.plotter.render_window
            window.SetNumberOfLayers(max(2, window.GetNumberOfLayers()))
            window.AddRenderer(self._overlay)
        # The scene's camera, whichever object it is now (pyvista may replace it).
        self._overlay.SetActiveCamera(self.plotter.renderer.GetActiveCamera())
        self._overlay.SetViewport(self.plotter.renderer.GetViewport())
        if name not in slot:
            slot[name] = self.plotter.add_mesh(mesh, render=False, reset_camera=False, **style)
            self.plotter.renderer.RemoveActor(slot[name])
            self._overlay.AddActor(slot[name])
        else:
            slot[name].GetMapper().SetInputData(mesh)
            slot[name].GetProperty().SetColor(*style["color"])
        slot[name].SetVisibility(True)

    @property
    def shown_stroke(self) -> np.ndarray:
        """The preview stroke's drawn points (lifted), all its pieces', shape (n, 3); empty when none is shown."""
        return self._shown_points("line")

    @property
    def shown_stroke_pieces(self) -> int:
        """How many separate polylines the preview stroke is drawn as (0 when none is shown)."""
        actor = self._stroke_actors.get("line")
        return actor.GetMapper().GetInput().n_lines if actor is not None and actor.GetVisibility() else 0

    @property
    def shown_snap(self) -> np.ndarray | None:
        """Where the snap marker is drawn (lifted), or None (its mirror image, with symmetry on, is
        :attr:`shown_snaps` ``[1]``)."""
        points = self._shown_points("snap")
        return points[0] if len(points) else None

    @property
    def shown_snaps(self) -> np.ndarray:
        """Every snap marker drawn (lifted): the stroke's, then its mirror image's, (k, 3)."""
        return self._shown_points("snap")

    def sides_crossed(self, path) -> list:
        """The drawn sides a screen path crosses where they are visible (in front of the surface).

        Parameters
        ----------
        path : array_like of shape (k, 2)
            Display positions (VTK pixels, y up) in drawing order.

        Returns
        -------
        list
            Side ids, in no particular order.
        """
        path = np.asarray(path, dtype=float).reshape(-1, 2)
        if len(path) < 2 or self.surface is None:
            return []
        p0, p1 = path[:-1], path[1:]
        owner, points, starts = self._side_segments()
        if not len(starts):
            return []
        xy = self.world_to_display(points)[:, :2]
        q0, q1 = xy[starts], xy[starts + 1]
        lo, hi = path.min(axis=0), path.max(axis=0)
        near = np.nonzero((np.maximum(q0, q1) >= lo).all(axis=1) & (np.minimum(q0, q1) <= hi).all(axis=1))[0]
        # Each nearby side segment against each segment of the path.
        t, u = _segment_crossings(q0[near], q1[near], p0, p1)
        crossed = set()
        for i, j in zip(*np.nonzero((t >= 0) & (t <= 1) & (u >= 0) & (u <= 1))):
            key = owner[near[i]]
            if key in crossed:
                continue
            k = starts[near[i]]
            point = points[k] + t[i, j] * (points[k + 1] - points[k])
            if self._in_front(point, p0[j] + u[i, j] * (p1[j] - p0[j])):
                crossed.add(key)
        return list(crossed)

    def _side_segments(self) -> tuple[list, np.ndarray, np.ndarray]:
        """Every drawn side's segments: their sides (one key a segment), all the sides' points in
        one array, and where each segment starts in it (it ends at the next point).

        Kept until a side is drawn anew or removed: a pick projects all the points at once
        instead of side by side (a Python loop over the sides cost a sketch stroke's every
        pointer move some 0.1 ms a side).
        """
        if self._segments is None:
            owner, chunks, starts, offset = [], [], [], 0
            for key, pts in self._sides.items():
                if len(pts) >= 2:
                    owner.extend([key] * (len(pts) - 1))
                    chunks.append(pts)
                    starts.append(offset + np.arange(len(pts) - 1))
                    offset += len(pts)
            self._segments = (owner, np.vstack(chunks) if chunks else np.empty((0, 3)),
                              np.concatenate(starts) if starts else np.empty(0, dtype=np.int64))
        return self._segments

    def _in_front(self, point: np.ndarray, screen: np.ndarray) -> bool:
        """Whether a surface point seen at a screen position is not hidden by the surface."""
        origin, direction = self.display_ray(*screen)
        hits = self.surface.ray_pick(origin, direction)
        if not bool(hits.hit[0]):
            return True
        along = float((point - origin) @ direction / np.linalg.norm(direction))
        return along <= float(hits.distances[0]) + 0.02 * float(self.surface.diagonal)

    # -------------------------------------------------------------- labels
    def set_mirror_plane(self, corners: np.ndarray | None, *, render: bool = True) -> None:
        """Draw a symmetry plane faintly: a see-through rectangle and its outline (``None``: none).

        ``corners``: the rectangle's four corners, in order. Never picked.
        """
        for actor in self._plane_actors:
            self.plotter.remove_actor(actor, render=False)
        self._plane_actors = []
        if corners is not None:
            corners = np.asarray(corners, dtype=float).reshape(4, 3)
            face = pv.PolyData(corners, np.array([4, 0, 1, 2, 3]))
            self._plane_actors = [
                self.plotter.add_mesh(face, color=STYLE["mirror_plane"], opacity=0.12, pickable=False,
                                      render=False, reset_camera=False, lighting=False),
                self.plotter.add_mesh(_polyline(np.vstack([corners, corners[:1]])), color=STYLE["mirror_plane"],
                                      opacity=0.5, line_width=1.5, pickable=False, render=False,
                                      reset_camera=False, lighting=False)]
        if render:
            self.render()

    @property
    def mirror_plane_shown(self) -> bool:
        return bool(self._plane_actors)

    def set_labels(self, labels: Sequence[tuple[np.ndarray, str]], *, render: bool = True) -> None:
        """Show these texts at these surface points (lifted off it); nothing else.

        Text actors are kept and reused: a count step changes a label's text
        only, and the labels of a newly selected patch take the old ones'
        places.

        Parameters
        ----------
        labels : sequence of (point (3,), text)
        """
        import vtkmodules.vtkRenderingCore as rc

        while len(self._label_actors) < len(labels):
            actor = rc.vtkTextActor()
            prop = actor.GetTextProperty()
            prop.SetFontSize(STYLE["label_size"])
            prop.BoldOn()
            prop.SetColor(*STYLE["label_text"])
            prop.SetBackgroundColor(*STYLE["label_background"])
            prop.SetBackgroundOpacity(0.8)
            prop.SetFrame(True)
            prop.SetFrameColor(*STYLE["side_selected"])
            prop.SetJustificationToCentered()
            prop.SetVerticalJustificationToCentered()
            actor.GetPositionCoordinate().SetCoordinateSystemToWorld()
            actor.SetPickable(False)
            self.plotter.renderer.AddActor(actor)  # a 2D actor: drawn in the overlay
            self._label_actors.append(actor)
        points = np.array([p for p, _ in labels], dtype=float).reshape(-1, 3)
        moved = [i for i, p in enumerate(points)
                 if i >= len(self._label_points) or not np.array_equal(self._label_points[i], p)]
        if moved:
            # A count step keeps the sides where they are: only new places are lifted.
            lifted = points[moved] + 3.0 * self._lift_dir(points[moved])
            for i, position in zip(moved, lifted):
                self._label_actors[i].GetPositionCoordinate().SetValue(*map(float, position))
        self._label_points = list(points)
        for actor, (_, text) in zip(self._label_actors, labels):
            if actor.GetInput() != str(text):
                actor.SetInput(str(text))
            actor.SetVisibility(True)
        for actor in self._label_actors[len(labels):]:
            actor.SetVisibility(False)
        if render:
            self.plotter.render()

    def set_message(self, text: str | None, *, render: bool = True) -> None:
        """A line or two of text in the middle of the view (``None``: none)."""
        import vtkmodules.vtkRenderingCore as rc

        if self._message_actor is None:
            if text is None:
                return
            actor = rc.vtkTextActor()
            prop = actor.GetTextProperty()
            prop.SetFontSize(20)
            prop.SetColor(0.85, 0.87, 0.9)
            prop.SetJustificationToCentered()
            prop.SetVerticalJustificationToCentered()
            actor.GetPositionCoordinate().SetCoordinateSystemToNormalizedViewport()
            actor.GetPositionCoordinate().SetValue(0.5, 0.5)
            self.plotter.renderer.AddActor(actor)
            self._message_actor = actor
        self._message_actor.SetInput(text or "")
        self._message_actor.SetVisibility(text is not None)
        if render:
            self.plotter.render()

    @property
    def message(self) -> str | None:
        """The text :meth:`set_message` shows, if any."""
        actor = self._message_actor
        return actor.GetInput() if actor is not None and actor.GetVisibility() else None

    @property
    def shown_labels(self) -> list[tuple[np.ndarray, str]]:
        """The labels shown now: (world position, text)."""
        return [(np.array(a.GetPositionCoordinate().GetValue()), a.GetInput())
                for a in self._label_actors if a.GetVisibility()]

    # -------------------------------------------------------------- camera
    def frame_all(self, *, render: bool = True) -> None:
        """Fit the whole surface in view, keeping the viewing direction."""
        self.plotter.reset_camera(render=False)
        if render:
            self.plotter.render()

    def look_at_points(self, points, *, up: str = camera.DEFAULT_UP, render: bool = True) -> None:
        """Turn the camera to face ``points`` on the surface and frame them.

        The view direction is the mean surface normal at the points, so a
        network drawn on one side of a model is seen from that side, with
        the up axis kept up (see :func:`app.camera.home_direction`); with no
        points, the front view of the whole surface.
        """
        points = np.asarray(points, dtype=float).reshape(-1, 3)
        if self.surface is None:
            return
        renderer = self.plotter.renderer
        normal = None
        if len(points):
            normal = self._vertex_normals[self.surface.nearest_vertices(points)].mean(axis=0)
            if float(np.linalg.norm(normal)) <= 1e-9:
                normal = None
        if normal is None:
            camera.set_standard_view(renderer, "front", up, self.surface.bounds.T.ravel())
        else:
            direction, view_up = camera.home_direction(normal, up)
            centre = self.surface.bounds.mean(axis=0)
            distance = 2.0 * float(self.surface.diagonal)
            self.plotter.camera_position = [tuple(centre + distance * direction), tuple(centre), tuple(view_up)]
            # Frame the network with a margin rather than the whole model.
            camera.frame_bounds(renderer, camera.points_bounds(points, 0.15, 1e-3 * float(self.surface.diagonal)))
        if render:
            self.plotter.render()

    def render(self) -> None:
        """Draw a frame now."""
        self.plotter.render()

    # ------------------------------------------------------------ geometry
    def _projection(self) -> tuple[np.ndarray, int, int]:
        ren = self.plotter.renderer
        w, h = ren.GetSize()
        cam = ren.GetActiveCamera()
        m = cam.GetCompositeProjectionTransformMatrix(ren.GetTiledAspectRatio(), -1.0, 1.0)
        mat = np.array([[m.GetElement(i, j) for j in range(4)] for i in range(4)])
        return mat, max(int(w), 1), max(int(h), 1)

    def world_to_display(self, points) -> np.ndarray:
        """Project world points to VTK display coordinates.

        Parameters
        ----------
        points : array_like of shape (n, 3) or (3,)

        Returns
        -------
        numpy.ndarray of shape (n, 3)
            ``x`` and ``y`` in render-window pixels with the origin at the
            bottom left (VTK's convention: y grows upwards), and the
            normalised depth in ``[-1, 1]``.
        """
        pts = np.atleast_2d(np.asarray(points, dtype=float))
        mat, w, h = self._projection()
        x0, y0 = self.plotter.renderer.GetOrigin()
        hom = np.c_[pts, np.ones(len(pts))] @ mat.T
        ndc = hom[:, :3] / hom[:, 3:4]
        return np.column_stack([x0 + (ndc[:, 0] + 1) * 0.5 * w,
                                y0 + (ndc[:, 1] + 1) * 0.5 * h, ndc[:, 2]])

    def display_ray(self, x: float, y: float) -> tuple[np.ndarray, np.ndarray]:
        """World-space ray through a display position (VTK pixels, y up)."""
        mat, w, h = self._projection()
        x0, y0 = self.plotter.renderer.GetOrigin()
        nx = 2.0 * (x - x0) / w - 1.0
        ny = 2.0 * (y - y0) / h - 1.0
        inv = np.linalg.inv(mat)
        near = inv @ np.array([nx, ny, -1.0, 1.0])
        far = inv @ np.array([nx, ny, 1.0, 1.0])
        near = near[:3] / near[3]
        far = far[:3] / far[3]
        return near, far - near

    def pick(self, x: float, y: float) -> Pick:
        """What lies under a display position.

        Corners within :attr:`pick_tolerance_px` pixels win over sides, sides
        over patches, patches over the bare surface. Things hidden behind
        the surface (the far side of the model) are not picked.

        Parameters
        ----------
        x, y : float
            VTK display coordinates (pixels, origin bottom left).

        Returns
        -------
        Pick
        """
        return replace(self._pick(x, y), screen=(float(x), float(y)))

    def _pick(self, x: float, y: float) -> Pick:
        if self.surface is None:
            return Pick("none")
        origin, direction = self.display_ray(x, y)
        hits = self.surface.ray_pick(origin, direction)
        hit_point = hits.points[0] if bool(hits.hit[0]) else None
        hit_tri = int(hits.triangles[0]) if bool(hits.hit[0]) else -1
        length = float(np.linalg.norm(direction))
        # Anything farther along the view ray than the surface hit (plus a
        # margin for the overlay lift and curvature) is behind the surface.
        limit = (float(hits.distances[0]) if hit_point is not None else np.inf)
        margin = 0.02 * float(self.surface.diagonal)

        def visible(points: np.ndarray) -> np.ndarray:
            along = (points - origin) @ (direction / length)
            return along <= limit + margin

        tol2 = self.pick_tolerance_px ** 2
        if self._corners:
            keys = list(self._corners)
            pts = np.array([self._corners[k] for k in keys])
            disp = self.world_to_display(pts)
            d2 = (disp[:, 0] - x) ** 2 + (disp[:, 1] - y) ** 2
            d2[~visible(pts)] = np.inf
            best = int(np.argmin(d2))
            if d2[best] <= tol2:
                return Pick("corner", keys[best], hit_point, hit_tri, anchor=pts[best].copy())
        owner, points, starts = self._side_segments()
        if len(starts):
            xy = self.world_to_display(points)[:, :2]
            t, d2 = _segment_distances(xy[starts], xy[starts + 1], x, y)
            seen = visible(points)
            d2[~(seen[starts] | seen[starts + 1])] = np.inf
            i = int(np.argmin(d2))
            if d2[i] <= tol2:
                k = starts[i]
                anchor = points[k] + t[i] * (points[k + 1] - points[k])
                return Pick("side", owner[i], hit_point, hit_tri, anchor=anchor)
        if hit_point is None:
            return Pick("none")
        patch = self._patch_at(x, y)
        if patch is not None:
            return Pick("patch", patch, hit_point, hit_tri)
        return Pick("surface", None, hit_point, hit_tri)

    def _patch_at(self, x: float, y: float):
        if not self._patch_of_actor:
            return None
        import vtkmodules.vtkRenderingCore as rc

        picker = rc.vtkCellPicker()
        picker.SetTolerance(1e-4)
        picker.PickFromListOn()
        for slot in self._patch_actors.values():
            for actor in slot.values():
                if id(actor) in self._patch_of_actor:
                    picker.AddPickList(actor)
        if not picker.Pick(x, y, 0.0, self.plotter.renderer):
            return None
        return self._patch_of_actor.get(id(picker.GetActor()))

    # ------------------------------------------------------------- queries
    @property
    def drawn_patches(self) -> list:
        """Ids of the patches currently drawn."""
        return list(self._patch_actors)

    @property
    def drawn_sides(self) -> list:
        """Ids of the sides currently drawn."""
        return list(self._side_actors)

