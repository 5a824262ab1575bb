"""The errors quadcore raises: one base class, one subclass per kind of bad input.

Every error of the library is a :class:`QuadcoreError` (a ``ValueError``),
so a caller that shows the message to a user can catch that one class. The
message always says what is wrong and how to fix it.
"""

from __future__ import annotations

__all__ = ["QuadcoreError", "InvalidSides"]


class QuadcoreError(ValueError):
    """Input quadcore cannot use; the message says how to fix it, and nothing was changed."""


class InvalidSides(QuadcoreError):
    """Edge counts or pattern controls that no quad patch can satisfy.

    The message always says what is wrong and how to fix it, so that a
    command line or an editor can show it to the user as it is.
    """
