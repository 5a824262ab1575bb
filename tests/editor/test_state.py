"""The editor's state and tools driven with no window: picks in, commands and state changes out."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PySide6.QtGui import QUndoStack

from app import commands as cmd
from app.document import Document
from app.state import EditorState
from app.tools import TOOLS
from app.viewport import Pick

DEMO_SURFACE = Path(__file__).resolve().parents[2] / "assets" / "demo_surface.ply"
# Corners of a rectangle on the front of the demo pebble (x, z), seen along +y.
RECT = [(-0.5, -0.2), (0.1, -0.2), (0.1, 0.25), (-0.5, 0.25)]


class Editor:
    """An editor state on the demo surface with an undo stack, recording what it tells."""

    def __init__(self, surface) -> None:
        self.stack = QUndoStack()
        self.state = EditorState(self.run)
        self.state.doc = Document(surface)
        self.told: list[tuple[str, object]] = []
        self.state.subscribe(lambda what, detail: self.told.append((what, detail)))

    def run(self, command):
        try:
            return cmd.run(self.stack, command)
        except cmd.NetworkError as error:
            self.state.report(error)
            return None

    @property
    def net(self):
        return self.state.doc.network

    def surface_pick(self, x: float, z: float) -> Pick:
        hit = self.state.doc.surface.ray_pick(np.array([x + 1e-4, -5.0, z + 1.3e-4]), np.array([0.0, 1.0, 0.0]))
        assert hit.hit[0]
        return Pick("surface", None, hit.points[0], int(hit.triangles[0]))

    def click(self, pick: Pick) -> None:
        self.state.tool.click(self.state, pick)

    def messages(self) -> list[str]:
        return [detail[0] for what, detail in self.told if what == "message"]


@pytest.fixture(scope="module")
def surface():
    from quadcore.surface import Surface

    return Surface.load(DEMO_SURFACE)


@pytest.fixture
def editor(surface):
    return Editor(surface)


def corner_pick(corner: int) -> Pick:
    return Pick("corner", corner)


def place_corners(editor, xz) -> list[int]:
    editor.state.set_tool("corner")
    for x, z in xz:
        editor.click(editor.surface_pick(x, z))
    return sorted(editor.net.corners)


def test_the_tools_are_the_registry_in_toolbar_order(editor):
    assert list(TOOLS) == ["select", "corner", "patch", "sketch"]
    assert [type(t) for t in editor.state.tools.values()] == list(TOOLS.values())
    assert editor.state.tool.name == "select"
    with pytest.raises(ValueError, match="unknown tool 'knife'; the tools are select, corner, patch, sketch"):
        editor.state.set_tool("knife")
    assert editor.state.tool.name == "select"


def test_the_corner_tool_places_a_corner_where_clicked_and_selects_it(editor):
    pick = editor.surface_pick(-0.5, -0.2)
    editor.state.set_tool("corner")
    editor.click(pick)
    (corner,) = editor.net.corners
    np.testing.assert_allclose(editor.net.corner(corner).position, pick.point, atol=1e-9)
    assert editor.state.selection == ("corner", corner)
    # A click on the corner selects it and adds nothing; a miss says so.
    editor.state.select(None)
    editor.click(corner_pick(corner))
    editor.click(Pick("none"))
    assert len(editor.net.corners) == 1 and editor.stack.count() == 1
    assert editor.state.selection == ("corner", corner)
    assert editor.messages() == ["Missed the surface: click on the model to place a corner"]


def test_the_patch_tool_collects_four_corners_into_a_patch(editor):
    corners = place_corners(editor, RECT)
    editor.state.set_tool("patch")
    for i, c in enumerate(corners[:3]):
        editor.click(corner_pick(c))
        assert editor.state.pending == tuple(corners[: i + 1])
    assert editor.state.tool.prompt(editor.state).startswith("Patch: 3 corners so far; click the first corner")
    editor.told.clear()
    editor.click(corner_pick(corners[3]))
    (patch,) = editor.net.patches
    assert sorted(editor.net.patch_corners(patch)) == corners
    assert editor.net.patch_mesh(patch).n_faces > 0
    assert editor.state.pending == () and editor.state.selection == ("patch", patch)
    assert [what for what, _ in editor.told] == ["pending", "pending", "selection"]
    assert editor.state.tool.prompt(editor.state) == TOOLS["patch"].hint
    # One undo entry takes the patch and its sides away, keeping the placed corners.
    editor.stack.undo()
    assert not editor.net.patches and not editor.net.sides and sorted(editor.net.corners) == corners


def test_clicking_the_first_corner_again_closes_a_triangle(editor):
    a, b, c = place_corners(editor, RECT[:3])
    editor.state.set_tool("patch")
    for corner in (a, a, b, b):
        editor.click(corner_pick(corner))
    assert editor.messages() == ["A patch needs 2 to 6 corners", "That corner is already in the patch"]
    assert editor.state.pending == (a, b)
    editor.click(corner_pick(c))
    editor.click(corner_pick(a))
    assert [p.n_sides for p in editor.net.patches.values()] == [3]
    assert editor.state.pending == ()


def test_a_pair_closes_into_a_two_sided_patch_only_over_a_drawn_side(editor):
    a, b = place_corners(editor, [RECT[0], RECT[2]])
    editor.state.set_tool("patch")
    for corner in (a, b, a):
        editor.click(corner_pick(corner))
    errors = [detail for what, detail in editor.told if what == "error"]
    assert not editor.net.patches and not editor.net.sides and editor.state.pending == ()
    assert "two-sided patch needs a drawn side" in str(errors[-1])
    # A side drawn through a point beside the geodesic: the pair now closes over it and a new geodesic.
    drawn = editor.net.add_side(a, b, 4, curve=[editor.surface_pick(-0.3, 0.15).point])
    for corner in (a, b, a):
        editor.click(corner_pick(corner))
    (patch,) = editor.net.patches
    assert editor.net.patch(patch).n_sides == 2 and drawn in editor.net.patch(patch).sides
    mesh = editor.net.patch_mesh(patch)
    assert mesh is not None and mesh.n_faces > 0 and mesh.pattern.startswith("digon")
    editor.stack.undo()  # the patch and the geodesic it added go; the drawn side stays
    assert not editor.net.patches and list(editor.net.sides) == [drawn]


def test_the_patch_tool_places_corners_on_the_bare_surface(editor):
    editor.state.set_tool("patch")
    for x, z in RECT:
        editor.click(editor.surface_pick(x, z))
    assert len(editor.net.corners) == 4 and len(editor.net.patches) == 1
    editor.click(Pick("none"))
    assert editor.messages() == ["Missed the surface"]
    assert editor.stack.count() == 5  # four corners and the patch, each undoable


def test_cancel_and_a_tool_switch_drop_the_collected_corners(editor):
    corners = place_corners(editor, RECT)
    editor.state.set_tool("patch")
    editor.click(corner_pick(corners[0]))
    editor.click(corner_pick(corners[1]))
    editor.state.cancel()
    assert editor.state.pending == ()
    editor.click(corner_pick(corners[2]))
    assert editor.state.pending == (corners[2],)
    editor.state.set_tool("patch")  # choosing the tool again starts afresh too
    assert editor.state.pending == ()
    editor.click(corner_pick(corners[3]))
    editor.state.set_tool("select")
    assert editor.state.pending == () and not editor.net.patches


def test_an_undone_corner_leaves_the_collected_ones_and_the_selection(editor):
    editor.state.set_tool("patch")
    editor.click(editor.surface_pick(*RECT[0]))
    editor.click(editor.surface_pick(*RECT[1]))
    first, second = editor.state.pending
    editor.state.select(("corner", second))
    editor.stack.undo()  # the second corner goes
    editor.state.prune()
    assert editor.state.pending == (first,) and editor.state.selection is None


def test_the_select_tool_drags_a_corner_as_one_undoable_move(editor):
    (corner,) = place_corners(editor, RECT[:1])
    start = editor.net.corner(corner).position.copy()
    tool = editor.state.tools["select"]
    editor.state.set_tool("select")
    assert not tool.press(editor.state, editor.surface_pick(0.3, 0.3))  # not on a corner: the view orbits
    assert tool.press(editor.state, Pick("corner", corner, start))
    assert editor.state.selection == ("corner", corner)
    for x in (-0.45, -0.4, -0.35):
        tool.move(editor.state, editor.surface_pick(x, -0.2))
    tool.move(editor.state, Pick("none"))  # off the surface: the corner stays
    moved = editor.net.corner(corner).position.copy()
    np.testing.assert_allclose(moved, editor.surface_pick(-0.35, -0.2).point, atol=1e-9)
    tool.release(editor.state, Pick("none"))
    assert editor.stack.count() == 2 and editor.stack.undoText() == "Move corner"
    editor.stack.undo()
    np.testing.assert_array_equal(editor.net.corner(corner).position, start)
    # A press and release in place records nothing.
    tool.press(editor.state, Pick("corner", corner, start))
    tool.release(editor.state, Pick("corner", corner, start))
    assert editor.stack.index() == 1


def test_the_select_tool_selects_what_is_clicked(editor):
    patch = make_rectangle(editor)
    side = editor.net.patch(patch).sides[0]
    editor.state.set_tool("select")
    for pick, selected in [(Pick("side", side), ("side", side)), (Pick("patch", patch), ("patch", patch)),
                           (editor.surface_pick(0.5, 0.5), None)]:
        editor.click(pick)
        assert editor.state.selection == selected
    editor.state.select(("side", side))
    assert editor.state.selected("side") == side and editor.state.selected("patch") is None


def make_rectangle(editor) -> int:
    corners = place_corners(editor, RECT)
    editor.state.set_tool("patch")
    for c in corners:
        editor.click(corner_pick(c))
    (patch,) = editor.net.patches
    return patch


def test_count_steps_need_a_selected_side_and_stay_at_one_edge_or_more(editor):
    patch = make_rectangle(editor)
    side = editor.net.patch(patch).sides[0]
    editor.state.step_selected_count(1)  # a patch is selected, not a side
    assert editor.messages()[-1] == "Select a side first: +/\u2212 and Ctrl+wheel step its edge count"
    editor.state.select(("side", side))
    before, entries = editor.net.side(side).count, editor.stack.count()
    editor.state.step_selected_count(1)
    editor.state.step_selected_count(1)
    assert editor.net.side(side).count == before + 2
    assert editor.stack.count() == entries + 2  # one undo entry per step, unlike a held spinbox
    editor.net.set_count(side, 1)
    editor.state.step_selected_count(-1)
    assert editor.net.side(side).count == 1 and editor.messages()[-1] == "A side needs at least 1 edge"


def test_a_spinbox_held_on_one_side_is_one_undo_entry(editor):
    side = editor.net.patch(make_rectangle(editor)).sides[1]
    before, entries = editor.net.side(side).count, editor.stack.count()
    for count in range(before + 1, before + 5):
        editor.state.set_count(side, count)
    assert editor.stack.count() == entries + 1 and editor.net.side(side).count == before + 4
    editor.stack.undo()
    assert editor.net.side(side).count == before


def test_fix_parity_is_one_step_and_says_when_there_is_nothing_to_fix(editor):
    patch = make_rectangle(editor)
    editor.state.fix_parity()
    assert editor.messages()[-1] == "Every patch already has an even total"
    side = editor.net.patch(patch).sides[0]
    editor.net.set_count(side, editor.net.side(side).count + 1)
    assert editor.net.odd_patches()
    entries = editor.stack.count()
    editor.state.fix_parity()
    assert not editor.net.odd_patches() and editor.stack.count() == entries + 1
    assert editor.messages()[-1] == "Fixed parity: changed 1 side(s) by one"


def test_deleting_a_selected_corner_takes_its_sides_and_patch_in_one_undoable_step(editor):
    patch = make_rectangle(editor)
    corner = editor.net.patch_corners(patch)[0]
    editor.state.select(("corner", corner))
    editor.state.delete_selection()
    assert editor.state.selection is None
    assert corner not in editor.net.corners and not editor.net.patches and len(editor.net.sides) == 2
    editor.stack.undo()
    assert len(editor.net.corners) == 4 and len(editor.net.sides) == 4 and len(editor.net.patches) == 1
    editor.state.delete_selection()  # nothing selected: nothing happens
    assert len(editor.net.patches) == 1


def polygon_xz(n: int, centre=(-0.2, 0.02), radius=0.3) -> list[tuple[float, float]]:
    """``n`` points counter-clockwise (seen from the front) on a circle on the demo pebble's front."""
    angles = -np.pi / 2 + 2 * np.pi * np.arange(n) / n  # seen along +y from the front, x is right and z up
    return [(centre[0] + radius * np.cos(a), centre[1] + radius * np.sin(a)) for a in angles]


@pytest.mark.parametrize("n", [5, 6])
def test_shift_takes_the_patch_tool_past_four_corners_to_a_pentagon_or_a_hexagon(editor, n):
    corners = place_corners(editor, polygon_xz(n))
    editor.state.set_tool("patch")
    for i, c in enumerate(corners):
        editor.state.tool.click(editor.state, corner_pick(c), frozenset({"Shift"}) if i >= 3 else frozenset())
    if n == 5:
        assert not editor.net.patches and editor.state.pending == tuple(corners)
        assert editor.state.tool.prompt(editor.state).startswith("Patch: 5 corners so far; click the first")
        editor.click(corner_pick(corners[0]))  # closes the loop
    (patch,) = editor.net.patches  # six corners close by themselves
    assert editor.net.patch(patch).n_sides == n and editor.state.pending == ()
    assert sorted(editor.net.patch_corners(patch)) == corners
    mesh = editor.net.patch_mesh(patch)
    assert mesh is not None and mesh.n_faces > 0 and mesh.pattern.startswith("pent" if n == 5 else "hex")
    assert editor.state.selection == ("patch", patch)
    # Undo takes the patch and its sides, keeping the corners; redo brings back the same ids and quads.
    sides, points = editor.net.patch(patch).sides, mesh.points.copy()
    editor.stack.undo()
    assert not editor.net.patches and not editor.net.sides and sorted(editor.net.corners) == corners
    editor.stack.redo()
    assert list(editor.net.patches) == [patch] and editor.net.patch(patch).sides == sides
    np.testing.assert_array_equal(editor.net.patch_mesh(patch).points, points)


# ------------------------------------------------------------------------------ the sketch tool
def drag_picks(editor, picks, mods=frozenset()):
    """Press, moves and release of the active tool, fed picks as the viewport would."""
    tool = editor.state.tool
    assert tool.press(editor.state, picks[0], mods)
    for pick in picks[1:]:
        tool.move(editor.state, pick)
    tool.release(editor.state, picks[-1])


def screen_pick(editor, x, z, screen):
    pick = editor.surface_pick(x, z)
    return Pick("surface", None, pick.point, pick.triangle, screen=screen)


def test_the_sketch_tool_turns_a_drag_into_one_undoable_stroke_with_no_window(editor):
    editor.state.set_tool("sketch")
    picks = [screen_pick(editor, -0.5 + 0.1 * i, 0.05, (100.0 + 10 * i, 200.0)) for i in range(11)]
    drag_picks(editor, picks)
    net = editor.net
    assert len(net.sides) == 1 and len(net.corners) == 2 and editor.stack.count() == 1
    (side,) = net.sides.values()
    assert np.linalg.norm(side.curve[0] - picks[0].point) < 1e-6 and np.linalg.norm(side.curve[-1] - picks[-1].point) < 1e-6
    assert editor.state.stroke is None  # the preview is gone
    editor.stack.undo()
    assert not net.sides and not net.corners


def test_the_sketch_tool_drops_a_stroke_on_cancel_and_a_drag_from_off_the_surface_is_not_its(editor):
    editor.state.set_tool("sketch")
    tool = editor.state.tool
    picks = [screen_pick(editor, -0.5 + 0.1 * i, 0.05, (100.0 + 10 * i, 200.0)) for i in range(6)]
    assert tool.press(editor.state, picks[0])
    for pick in picks[1:4]:
        tool.move(editor.state, pick)
    assert len(editor.state.stroke.pieces[0]) == 4
    editor.state.cancel()
    assert editor.state.stroke is None
    for pick in picks[4:]:
        tool.move(editor.state, pick)
    tool.release(editor.state, picks[-1])
    assert editor.stack.count() == 0 and not editor.net.sides
    assert "Stroke cancelled" in editor.messages()
    assert not tool.press(editor.state, Pick("none", screen=(5.0, 5.0)))  # the view orbits instead
