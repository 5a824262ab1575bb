"""The one-patch layer: quadrangulating one patch of 2 to 6 sides from its edge counts.

Nothing here knows of surfaces or networks (:mod:`quadcore.network` builds on
this layer, never the other way round):

* :mod:`.quad_patch`: :func:`quadrangulate`, :func:`alternatives`,
  :class:`QuadPatch`, :class:`FillChoice`;
* :mod:`.shapes`: the registry of patch shapes by number of sides;
* :mod:`.patterns` and :mod:`.nsided`: every pattern as data (side equations,
  coarse blocks), with :mod:`.side_system` solving their side equations;
* :mod:`.layout` and :mod:`.fill`: a pattern's coarse layout in the
  reference polygon and the one generic builder of its quads;
* :mod:`.selection`: which fill a patch gets;
* :mod:`.topology`: checks of quad meshes (what "a valid patch" means);
* :mod:`.draw`: a patch as a PNG picture.
"""

from .quad_patch import (MAX_FACES, Alternative, FillChoice, IrregularVertex, QuadPatch, alternatives, check_sides,
                         quadrangulate)

__all__ = ["MAX_FACES", "IrregularVertex", "QuadPatch", "Alternative", "FillChoice", "quadrangulate", "alternatives",
           "check_sides"]
