"""The surface-network layer: patches laid out on a triangle surface, their quads, sessions.

:class:`PatchNetwork` (:mod:`.patch_network`) is the facade users call;
behind it:

* :mod:`.surface`, :mod:`.connectivity`: the triangle surface and its queries;
* :mod:`.curves`, :mod:`.side_curves`: curves on the surface, and where a
  side's curve comes from (traced, drawn);
* :mod:`.graph`: corners, sides, patches, their incidence, ids and change events;
* :mod:`.mesher`, :mod:`.region`, :mod:`.embed`, :mod:`.overlap`: each patch's region of the
  surface, its quads embedded there, and the patches lying over one another;
* :mod:`.weld`, :mod:`.export`: the welded mesh and writing it;
* :mod:`.parity`: making every patch's total even;
* :mod:`.records`, :mod:`.session`: the network as records, and session files;
* :mod:`.builders`: networks made in one call (grids);
* :mod:`.strokes`, :mod:`.loops`, :mod:`.surface_walk`: sketching: a drawn
  stroke into corners, sides and patches, the faces the sides draw, walks
  on the surface;
* :mod:`.strips`, :mod:`.default_counts`: quad strips, and even default
  counts matched along them.

It builds on the one-patch layer, :mod:`quadcore.patch`.
"""

from .patch_network import (CURVE_SOURCES, MAX_CORNER_DISTANCE, MAX_SIDE_COUNT, MAX_SMOOTHING_ROUNDS,
                            ON_SURFACE_TOLERANCE, Corner, DrawnCurve, NetworkChange, NetworkError, Patch, PatchMesh,
                            PatchNetwork, QuadMesh, Side, TracedCurve)
from .strokes import StrokePlan, removed_records
from .symmetrize import find_near_symmetry, symmetrized_surface

__all__ = ["PatchNetwork", "NetworkError", "NetworkChange", "Corner", "Side", "Patch", "TracedCurve", "DrawnCurve",
           "CURVE_SOURCES", "PatchMesh", "QuadMesh", "MAX_SMOOTHING_ROUNDS", "MAX_CORNER_DISTANCE", "MAX_SIDE_COUNT",
           "ON_SURFACE_TOLERANCE", "StrokePlan", "removed_records", "find_near_symmetry",
           "symmetrized_surface"]
