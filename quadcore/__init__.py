"""quadcore: the geometry core of quadfill.

Quadrangulate 3- and 4-sided patches with the patterns of Takayama et al.,
"Robust and Controllable Quadrangulation of Triangular and Rectangular
Regions": any even number of boundary edges gives a valid pure-quad patch
with a fixed number of irregular vertices per pattern.

>>> import quadcore
>>> patch = quadcore.quadrangulate([10, 2, 2, 2])
>>> patch.pattern
'rect-3'
"""

from .errors import InvalidSides
from .layout import reference_polygon
from .patch import (
    MAX_FACES,
    Alternative,
    IrregularVertex,
    QuadPatch,
    alternatives,
    check_sides,
    quadrangulate,
)
from .patterns import PATTERN_NAMES

__all__ = [
    "InvalidSides",
    "MAX_FACES",
    "Alternative",
    "IrregularVertex",
    "QuadPatch",
    "PATTERN_NAMES",
    "alternatives",
    "check_sides",
    "quadrangulate",
    "reference_polygon",
]
