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
"""

from .errors import InvalidSides, QuadcoreError
from .layout import reference_polygon
from .patch import (
    MAX_FACES,
    Alternative,
    FillChoice,
    IrregularVertex,
    QuadPatch,
    alternatives,
    check_sides,
    quadrangulate,
)
from .patterns import PATTERN_NAMES
from .shapes import SHAPES
from .surface import Surface, SurfaceError
from .network import DrawnCurve, NetworkChange, NetworkError, PatchMesh, PatchNetwork, QuadMesh, TracedCurve
from .parity import ParityError, minimal_parity_fix
from .session import SessionError, load_session, save_session
from .builders import grid_network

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
]
