"""quadcore: the geometry core of quadfill.

Quadrangulate 3- and 4-sided patches with the patterns of Takayama et al.,
"Robust and Controllable Quadrangulation of Triangular and Rectangular
Regions", and 2-, 5- and 6-sided ones with those of their SGP 2014
follow-up: any even number of boundary edges gives a valid pure-quad patch
with a fixed number of irregular vertices per pattern.

>>> import quadcore
>>> patch = quadcore.quadrangulate([10, 2, 2, 2])
>>> patch.pattern
'rect-3'

Two layers, one folder each: :mod:`quadcore.patch` fills one patch from its
edge counts; :mod:`quadcore.network` lays patches out on a surface and makes
their quads there.  This module re-exports the public API of both.
"""

import sys as _sys

from .errors import InvalidSides, QuadcoreError
from .patch.layout import reference_polygon
from .patch.quad_patch import (
    MAX_FACES,
    Alternative,
    FillChoice,
    IrregularVertex,
    QuadPatch,
    alternatives,
    check_sides,
    quadrangulate,
)
from .patch.patterns import PATTERN_NAMES
from .patch.shapes import SHAPES
from .network.surface import Surface, SurfaceError
from .network import DrawnCurve, NetworkChange, NetworkError, PatchMesh, PatchNetwork, QuadMesh, TracedCurve
from .network.symmetrize import find_near_symmetry, symmetrized_surface
from .network.parity import ParityError, minimal_parity_fix
from .network.session import SessionError, load_session, save_session
from .network.builders import grid_network

__all__ = [
    "QuadcoreError",
    "InvalidSides",
    "MAX_FACES",
    "Alternative",
    "FillChoice",
    "IrregularVertex",
    "QuadPatch",
    "PATTERN_NAMES",
    "alternatives",
    "check_sides",
    "quadrangulate",
    "reference_polygon",
    "SHAPES",
    "Surface",
    "SurfaceError",
    "PatchNetwork",
    "NetworkError",
    "NetworkChange",
    "PatchMesh",
    "QuadMesh",
    "TracedCurve",
    "DrawnCurve",
    "ParityError",
    "minimal_parity_fix",
    "SessionError",
    "save_session",
    "load_session",
    "grid_network",
    "find_near_symmetry",
    "symmetrized_surface",
]

# Module paths from before the layers had folders (quadcore.surface, quadcore.session, ...), for code that
# still imports them: each is the moved module itself, so patching one patches the other.
from .network import (builders, connectivity, curves, embed, export, graph, mesher, parity, records,  # noqa: E402
                      region, session, side_curves, surface, weld)
from .patch import draw, fill, layout, nsided, patterns, selection, shapes, side_system, topology  # noqa: E402

for _module in (builders, connectivity, curves, embed, export, graph, mesher, parity, records, region, session,
                side_curves, surface, weld, draw, fill, layout, nsided, patterns, selection, shapes, side_system,
                topology):
    _sys.modules.setdefault(f"{__name__}.{_module.__name__.rpartition('.')[2]}", _module)
del _module
