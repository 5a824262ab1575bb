"""The editor's view navigation: the View menu, the up axis, and the left-drag orbit.

:mod:`app.camera` does the geometry; this module ties it to the window's
plotter, its settings and its actions. The camera only ever moves here, on
a key, a menu item or a drag of the artist's (and once when a file is
opened), never because something was drawn.
"""

from __future__ import annotations

from typing import Callable

import numpy as np
from PySide6.QtCore import QSettings
from PySide6.QtGui import QAction, QActionGroup, QKeySequence

from . import camera

__all__ = ["Navigation"]


class Navigation:
    """Camera commands of one window.

    Parameters
    ----------
    viewport : app.viewport.Viewport
    settings : QSettings
        Remembers the up axis per surface (by content hash).
    default_up : callable(surface) -> str
        The up axis of a surface never seen before.
    """

    def __init__(self, viewport, settings: QSettings, default_up: Callable) -> None:
        self.viewport = viewport
        self.settings = settings
        self._default_up = default_up
        self.up = camera.DEFAULT_UP
        self.up_actions: dict[str, QAction] = {}
        self.projection_action: QAction | None = None
        self._pivot: np.ndarray | None = None
        self._last = None

    @property
    def renderer(self):
        return self.viewport.plotter.renderer

    # --------------------------------------------------------------- menu
    def build_menu(self, menu, add_action) -> None:
        """Fill the View menu; ``add_action(text, slot, shortcut, tip, menu)`` makes one action."""
        for name, (label, key) in camera.STANDARD_VIEWS.items():
            add_action(label, lambda n=name: self.standard_view(n), key,
                       f"Look at the model from the {name} (the up axis decides which side that is)", menu)
        menu.addSeparator()
        self.frame_all_action = add_action("Frame &All", self.frame_all, "F", "Fit the surface in the view", menu)
        self.frame_all_action.setShortcuts([QKeySequence("F"), QKeySequence("Home")])
        self.frame_selection_action = add_action(
            "Frame &Selection", self.frame_selection_request, ".",
            "Fit the selected corner, side or patch in the view (the whole network if nothing is selected)",
            menu)
        self.projection_action = add_action("&Orthographic", self.toggle_projection, "5",
                                            "Switch between perspective and orthographic projection", menu)
        self.projection_action.setCheckable(True)
        up_menu = menu.addMenu("&Up Axis")
        group = QActionGroup(up_menu)
        group.setExclusive(True)
        for axis in camera.UP_AXES:
            action = add_action(f"{axis.upper()} Up", lambda a=axis: self.set_up(a, remember=True), None,
                                f"Treat +{axis.upper()} as up for the standard views and the orbit "
                                "(remembered for this surface)", up_menu)
            action.setCheckable(True)
            group.addAction(action)
            self.up_actions[axis] = action
        self.up_actions[self.up].setChecked(True)
        #: Set by the window: returns the points of the selection (or None).
        self.selection_points: Callable[[], np.ndarray | None] = lambda: None

    # ------------------------------------------------------------ up axis
    @staticmethod
    def _key(surface) -> str | None:
        digest = getattr(surface, "content_hash", None)
        return f"view/up_axis/{digest}" if digest else None

    def surface_opened(self, surface) -> None:
        """Take the up axis remembered for this surface (or its default)."""
        key = self._key(surface)
        value = self.settings.value(key) if key else None
        self.set_up(value if value in camera.UP_AXES else self._default_up(surface), remember=False)

    def set_up(self, axis: str, remember: bool = True) -> None:
        """Make ``axis`` up; with ``remember``, for this surface from now on, and show the front view."""
        if axis not in camera.UP_AXES:
            raise ValueError(f"up axis must be one of {sorted(camera.UP_AXES)}, got {axis!r}")
        self.up = axis
        if axis in self.up_actions:
            self.up_actions[axis].setChecked(True)
        if remember and self.viewport.surface is not None:
            key = self._key(self.viewport.surface)
            if key:
                self.settings.setValue(key, axis)
            self.standard_view("front")

    # -------------------------------------------------------------- views
    def _scene_bounds(self) -> np.ndarray | None:
        surface = self.viewport.surface
        return None if surface is None else surface.bounds.T.ravel()

    def standard_view(self, name: str) -> None:
        """Front, back, left, right, top or bottom, framed on the whole surface."""
        bounds = self._scene_bounds()
        if bounds is None:
            return
        camera.set_standard_view(self.renderer, name, self.up, bounds)
        self.viewport.render()

    def frame_all(self) -> None:
        """Fit the surface in view, keeping the direction."""
        bounds = self._scene_bounds()
        if bounds is not None:
            camera.frame_bounds(self.renderer, bounds)
            self.viewport.render()

    def frame_selection_request(self) -> None:
        self.frame_points(self.selection_points())

    def frame_points(self, points) -> None:
        """Fit ``points`` in view with a margin (the whole surface if there are none)."""
        surface = self.viewport.surface
        if points is None or len(points) == 0 or surface is None:
            self.frame_all()
            return
        camera.frame_bounds(self.renderer, camera.points_bounds(points, 0.05, 0.01 * float(surface.diagonal)))
        self.viewport.render()

    def home(self, net) -> None:
        """The view of a newly opened document (see :func:`app.scene.home_view`)."""
        from . import scene

        scene.home_view(self.viewport, net, up=self.up, render=True)
        if self.projection_action is not None:
            self.projection_action.setChecked(bool(self.renderer.GetActiveCamera().GetParallelProjection()))

    def toggle_projection(self) -> None:
        ortho = camera.toggle_projection(self.renderer)
        if self.projection_action is not None:
            self.projection_action.setChecked(ortho)
        self.viewport.render()

    # -------------------------------------------------------------- orbit
    def begin_orbit(self, pick, pos) -> None:
        """A left press that is not on a corner: orbit about the surface point under it, if any."""
        cam = self.renderer.GetActiveCamera()
        self._pivot = (np.asarray(pick.point, dtype=float) if pick.point is not None
                       else np.asarray(cam.GetFocalPoint(), dtype=float))
        self._last = (pos.x(), pos.y())

    @property
    def orbiting(self) -> bool:
        return self._pivot is not None

    def orbit_to(self, pos) -> None:
        if self._pivot is None:
            return
        dx, dy = pos.x() - self._last[0], pos.y() - self._last[1]
        self._last = (pos.x(), pos.y())
        if dx or dy:
            camera.orbit(self.renderer, self._pivot, self.up, dx, dy)
            self.viewport.render()

    def end_orbit(self) -> None:
        self._pivot = None
        self._last = None
