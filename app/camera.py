"""Camera moves an artist asks for: standard views, framing, turntable orbit.

Conventions follow Blender and 3D-Coat:

* an **up axis** (``"y"``, the default, as most scans, OBJ and glTF files
  are; or ``"z"``) decides what "front", "top" and "right" mean: with Y up
  the front view looks down -Z, with Z up it looks down +Y; right is +X in
  both;
* the **orbit** is a turntable: horizontal drags turn about the up axis,
  vertical drags tilt about the screen's horizontal, both about a pivot
  (the surface point under the cursor when the drag began), so that point
  stays put on screen and the horizon stays level;
* **framing** keeps the viewing direction and fits the given points.

Functions take a VTK renderer (``plotter.renderer``) and move only its
active camera; nothing renders.
"""

from __future__ import annotations

import numpy as np

__all__ = ["UP_AXES", "DEFAULT_UP", "STANDARD_VIEWS", "axes", "view_direction", "set_standard_view",
           "frame_bounds", "orbit", "home_direction", "toggle_projection"]

#: Up axis name -> unit vector.
UP_AXES = {"y": np.array([0.0, 1.0, 0.0]), "z": np.array([0.0, 0.0, 1.0])}
DEFAULT_UP = "y"

#: View name -> (label, shortcut); Blender's numpad keys (the number row works as well).
STANDARD_VIEWS = {
    "front": ("&Front", "1"),
    "back": ("&Back", "Ctrl+1"),
    "right": ("&Right", "3"),
    "left": ("&Left", "Ctrl+3"),
    "top": ("&Top", "7"),
    "bottom": ("B&ottom", "Ctrl+7"),
}

#: Degrees of orbit per logical pixel of drag.
ORBIT_DEGREES_PER_PIXEL = 0.4


def axes(up: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(up, front, right) unit vectors for an up axis; ``front`` points from the model to a front camera."""
    if up not in UP_AXES:
        raise ValueError(f"up axis must be one of {sorted(UP_AXES)}, got {up!r}")
    up_vector = UP_AXES[up]
    front = np.array([0.0, 0.0, 1.0]) if up == "y" else np.array([0.0, -1.0, 0.0])
    return up_vector, front, np.array([1.0, 0.0, 0.0])


def view_direction(name: str, up: str) -> tuple[np.ndarray, np.ndarray]:
    """(direction from the focal point to the camera, view up) of a standard view."""
    u, f, r = axes(up)
    table = {
        "front": (f, u), "back": (-f, u),
        "right": (r, u), "left": (-r, u),
        "top": (u, -f), "bottom": (-u, f),
    }
    if name not in table:
        raise ValueError(f"unknown view {name!r}; one of {sorted(table)}")
    return table[name]


def _camera(renderer):
    return renderer.GetActiveCamera()


def _place(renderer, focal: np.ndarray, direction: np.ndarray, view_up: np.ndarray, distance: float) -> None:
    cam = _camera(renderer)
    cam.SetFocalPoint(*focal)
    cam.SetPosition(*(focal + distance * direction))
    cam.SetViewUp(*view_up)
    cam.OrthogonalizeViewUp()


def set_standard_view(renderer, name: str, up: str, bounds) -> None:
    """Look at ``bounds`` (xmin, xmax, ymin, ymax, zmin, zmax) from a standard view, framed."""
    direction, view_up = view_direction(name, up)
    cam = _camera(renderer)
    distance = max(float(np.linalg.norm(np.subtract(cam.GetPosition(), cam.GetFocalPoint()))), 1e-9)
    _place(renderer, np.asarray(cam.GetFocalPoint(), dtype=float), direction, view_up, distance)
    frame_bounds(renderer, bounds)


def frame_bounds(renderer, bounds) -> None:
    """Fit ``bounds`` in view, keeping the viewing direction and the up vector."""
    renderer.ResetCamera(*[float(b) for b in bounds])
    renderer.ResetCameraClippingRange()


def points_bounds(points, pad_fraction: float = 0.15, min_pad: float = 0.0) -> np.ndarray:
    """Padded bounds (xmin, xmax, ...) of points, for :func:`frame_bounds`."""
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    low, high = points.min(axis=0), points.max(axis=0)
    pad = pad_fraction * float(np.linalg.norm(high - low)) + min_pad
    return np.column_stack([low - pad, high + pad]).ravel()


def _rotation(axis: np.ndarray, degrees: float) -> np.ndarray:
    """Rotation matrix about a unit axis (right-handed)."""
    axis = np.asarray(axis, dtype=float)
    axis = axis / max(float(np.linalg.norm(axis)), 1e-12)
    a = np.radians(degrees)
    k = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]])
    return np.eye(3) + np.sin(a) * k + (1.0 - np.cos(a)) * (k @ k)


def orbit(renderer, pivot, up: str, dx: float, dy: float) -> None:
    """Turntable orbit by a drag of (dx, dy) logical pixels (y down) about ``pivot``.

    Dragging right turns the model to the right (the camera goes left about
    the up axis); dragging down tilts it towards the viewer.
    """
    cam = _camera(renderer)
    pivot = np.asarray(pivot, dtype=float)
    position = np.asarray(cam.GetPosition(), dtype=float)
    focal = np.asarray(cam.GetFocalPoint(), dtype=float)
    view_up = np.asarray(cam.GetViewUp(), dtype=float)
    turn = _rotation(UP_AXES[up], -dx * ORBIT_DEGREES_PER_PIXEL)
    position, focal, view_up = pivot + turn @ (position - pivot), pivot + turn @ (focal - pivot), turn @ view_up
    right = np.cross(focal - position, view_up)
    tilt = _rotation(right, -dy * ORBIT_DEGREES_PER_PIXEL)
    position, focal, view_up = pivot + tilt @ (position - pivot), pivot + tilt @ (focal - pivot), tilt @ view_up
    cam.SetPosition(*position)
    cam.SetFocalPoint(*focal)
    cam.SetViewUp(*view_up)
    cam.OrthogonalizeViewUp()
    renderer.ResetCameraClippingRange()


def home_direction(normal, up: str) -> tuple[np.ndarray, np.ndarray]:
    """(direction to the camera, view up) for looking along ``-normal`` with the up axis kept up.

    When the view runs along the up axis itself, the top or bottom view's
    up is used instead.
    """
    u, f, _ = axes(up)
    normal = np.asarray(normal, dtype=float)
    normal = normal / max(float(np.linalg.norm(normal)), 1e-12)
    along = float(normal @ u)
    if abs(along) < 0.9:
        return normal, u
    return normal, (-f if along > 0 else f)


def toggle_projection(renderer) -> bool:
    """Switch between perspective and orthographic; returns whether it is now orthographic.

    The orthographic scale is chosen so that the focal plane shows what it
    showed in perspective.
    """
    cam = _camera(renderer)
    if cam.GetParallelProjection():
        cam.ParallelProjectionOff()
        renderer.ResetCameraClippingRange()
        return False
    distance = float(np.linalg.norm(np.subtract(cam.GetPosition(), cam.GetFocalPoint())))
    cam.SetParallelScale(distance * np.tan(np.radians(cam.GetViewAngle()) / 2.0))
    cam.ParallelProjectionOn()
    renderer.ResetCameraClippingRange()
    return True
