"""Errors raised by quadcore for input that cannot be quadrangulated."""

from __future__ import annotations

__all__ = ["InvalidSides"]


class InvalidSides(ValueError):
    """Edge counts or pattern controls that no quad patch can satisfy.

    The message always says what is wrong and how to fix it, so that a
    command line or an editor can show it to the user as it is.
    """
