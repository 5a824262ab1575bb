"""The editor's tools: what a left click or drag in the viewport does.

One class per tool (see :mod:`app.tools.base` for the handlers), listed in
:data:`TOOLS` in toolbar order; a new tool is one more class there.
"""

from __future__ import annotations

from .base import Tool
from .corner import CornerTool
from .patch import PatchTool
from .select import SelectTool
from .sketch import SketchTool

__all__ = ["TOOLS", "Tool", "SelectTool", "CornerTool", "PatchTool", "SketchTool"]

#: Tool name -> class, in toolbar order.
TOOLS: dict[str, type[Tool]] = {tool.name: tool for tool in (SelectTool, CornerTool, PatchTool, SketchTool)}
