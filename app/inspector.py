"""The inspector panel: what is selected, and spinboxes to change it.

The panel only *asks* for changes, through callbacks the window gives it
(which push undoable commands); it never edits the model itself. When the
model changes, :meth:`Inspector.refresh` updates the shown values in place,
with signals blocked, instead of rebuilding the widgets: a spinbox that is
being held down must survive the regeneration its own step caused, or the
auto-repeat would stop after one step, and a field must never be destroyed
while its own signal is being delivered (that crashed the editor).
"""

from __future__ import annotations

from typing import Callable

from PySide6.QtCore import QSize, Qt
from PySide6.QtGui import QIcon
from PySide6.QtWidgets import QComboBox, QFormLayout, QGroupBox, QLabel, QPushButton, QVBoxLayout, QWidget
from quadcore import SHAPES, FillChoice
from quadcore.network import MAX_SIDE_COUNT

from .document import Document, irregular_marks, plural
from .fields import AlternativeCombo, ControlSpinBox, CountSpinBox, EdgeLengthSpinBox
from .pattern_icons import ICON_SIZE, layout_icon

__all__ = ["Inspector", "MAX_COUNT", "describe_alternative", "control_label", "side_name"]

#: Largest edge count a spinbox offers (the core refuses patches past its
#: face limit anyway; this keeps a held arrow from running away).
MAX_COUNT = 999


def side_name(n_sides: int, side: int) -> str:
    """How the inspector names a patch's side: its number and its shape's name for it (``"1 (R)"``)."""
    return f"{side} ({SHAPES[n_sides].side_names[side]})"


def control_label(name: str, quad) -> str:
    """The control's label (from :data:`quadcore.SHAPES`), naming the patch's side where it pads one."""
    label = SHAPES[len(quad.sides)].control_labels.get(name)
    if label is None:
        return name
    if label.pads_side is None:
        return label.label
    return f"{label.label} side {side_name(len(quad.sides), quad.caller_side(label.pads_side))}"


def _control_tip(name: str, quad, lo: int, hi: int) -> str:
    label = SHAPES[len(quad.sides)].control_labels.get(name)
    return f"{label.tip} ({name}: {lo}..{hi})" if label is not None else f"{name}: {lo}..{hi}"


def describe_alternative(controls: dict, n_sides: int) -> str:
    """An alternative in words: its pattern and which patch side plays the pattern's first side."""
    first = SHAPES[n_sides].side_names[0]
    text = f"{controls.get('pattern', '?')}, its {first} on side {controls.get('rotation', 0)}"
    if controls.get("mirrored"):
        text += ", mirrored"
    return text


#: The longest text an alternative can have.
LONGEST_ALTERNATIVE = describe_alternative({"pattern": "rect-4", "rotation": 3, "mirrored": True}, 4)


def _retire(widget) -> None:
    """Take a widget out of use without destroying it under a running signal.

    The inspector refreshes from model changes, and those come from its own
    fields' signals: deleting the field whose signal is being delivered (an
    alternative chosen with the keyboard rebuilt the list inside its own
    ``currentIndexChanged``) crashed the editor. A retired widget is hidden,
    silenced and deleted by Qt once control is back in the event loop.
    """
    if widget is None:
        return
    widget.blockSignals(True)
    widget.hide()
    widget.deleteLater()


def _take_rows(form: QFormLayout, first: int) -> None:
    """Remove rows ``first..`` from a form, retiring their widgets."""
    while form.rowCount() > first:
        row = form.takeRow(form.rowCount() - 1)
        for item in (row.labelItem, row.fieldItem):
            if item is not None:
                _retire(item.widget())


class Inspector(QWidget):
    """Shows the selection and offers its counts and controls.

    Fields are made once and updated in place; a field is only ever retired
    (see :func:`_retire`) when the selection needs fewer of them. From top
    to bottom: the title, the edge counts, the pattern (alternatives and
    controls), then what varies in length (the description, problems and
    the parity button), so a message that appears never moves a field the
    artist is using.

    Parameters
    ----------
    set_count : callable(side_id, count)
        Called when a side's spinbox steps.
    set_fill : callable(patch_id, fill, text)
        Called with a :class:`quadcore.FillChoice` when a pattern control or
        alternative is chosen; ``text`` is the undo entry's wording.
    fix_parity : callable()
        Called by the "Fix parity" button.
    highlight_side : callable(side_id or None), optional
        Called when the pointer or the focus moves onto or off a count field.
    set_edge_length : callable(length), optional
        Called when the density field (the network's target edge length)
        is changed.
    """

    def __init__(self, set_count: Callable, set_fill: Callable, fix_parity: Callable,
                 highlight_side: Callable | None = None, parent: QWidget | None = None,
                 set_edge_length: Callable | None = None) -> None:
        super().__init__(parent)
        self._set_edge_length = set_edge_length
        self._set_count = set_count
        self._set_fill = set_fill
        self._fix_parity = fix_parity
        self._highlight_side = highlight_side
        self._highlighted: int | None = None
        self.doc: Document | None = None
        self.selection: tuple | None = None
        self._patch_id: int | None = None  # the patch whose pattern the fields show
        self.count_boxes: dict[int, CountSpinBox] = {}
        self.control_boxes: dict[str, ControlSpinBox] = {}
        self._alternatives: list = []  # quadcore.Alternative per combo item
        self._alternative_controls: list[dict] = []
        self._alternatives_cache: dict[tuple, list] = {}
        self._current_quad = None  # the shown patch's QuadPatch, for the chosen item's picture
        self._control_state = None  # what the control fields show now (skips a refresh that changes nothing)

        layout = QVBoxLayout(self)
        self.title = QLabel("Nothing selected")
        self.title.setObjectName("inspectorTitle")
        font = self.title.font()
        font.setBold(True)
        self.title.setFont(font)
        layout.addWidget(self.title)

        self.counts_group = QGroupBox("Edge counts")
        self.counts_form = QFormLayout(self.counts_group)
        layout.addWidget(self.counts_group)

        self.controls_group = QGroupBox("Pattern")
        self.controls_form = QFormLayout(self.controls_group)
        self.alternatives = AlternativeCombo()
        self.alternatives.setObjectName("alternatives")
        self.alternatives.setIconSize(QSize(ICON_SIZE, ICON_SIZE))
        # A fixed width, room for the longest text and a picture: the box does not
        # change size (and move the fields) when the items or their pictures change.
        self.alternatives.setSizeAdjustPolicy(QComboBox.AdjustToMinimumContentsLengthWithIcon)
        metrics = self.alternatives.fontMetrics()  # Qt counts the length in widths of an "x"
        self.alternatives.setMinimumContentsLength(
            -(-metrics.horizontalAdvance(LONGEST_ALTERNATIVE) // max(1, metrics.horizontalAdvance("x"))) + 1)
        self.alternatives.setToolTip("Every other way of filling these sides: pattern, which side is its B, "
                                     "mirrored or not (pictures: side 0 at the bottom, counter-clockwise)")
        self.alternatives.icon_for = self._alternative_icon
        self.alternatives.currentIndexChanged.connect(self._choose_alternative)
        self.controls_form.addRow(QLabel("Alternative"))
        self.controls_form.addRow(self.alternatives)
        self._fixed_control_rows = self.controls_form.rowCount()
        layout.addWidget(self.controls_group)

        self.info = QLabel("")
        self.info.setWordWrap(True)
        self.info.setMinimumWidth(120)  # wrap rather than widen the panel
        self.info.setTextInteractionFlags(Qt.TextSelectableByMouse)
        layout.addWidget(self.info)
        self.problem = QLabel("")
        self.problem.setObjectName("inspectorProblem")
        self.problem.setWordWrap(True)
        self.problem.setStyleSheet("color: #e04030;")
        self.problem.hide()
        layout.addWidget(self.problem)
        self.fix_button = QPushButton("Fix parity")
        self.fix_button.setToolTip("Change the fewest sides by one so that every patch has an even total")
        self.fix_button.clicked.connect(lambda: self._fix_parity())
        self.fix_button.hide()
        layout.addWidget(self.fix_button)
        layout.addStretch(1)
        # Below the stretch: at the bottom, out of the way of the messages above.
        self.density_group = QGroupBox("Density")
        density = QFormLayout(self.density_group)
        self.edge_length = EdgeLengthSpinBox()
        self.edge_length.setObjectName("edgeLength")
        self.edge_length.setToolTip("The edge length every side's count aims at, for the whole network "
                                    "(smaller: more quads); one undo step")
        self.edge_length.valueChanged.connect(self._edge_length_changed)
        density.addRow("Edge length", self.edge_length)
        layout.addWidget(self.density_group)
        self.density_group.hide()
        self.counts_group.hide()
        self.controls_group.hide()

    # --------------------------------------------------------------- public
    def show_selection(self, doc: Document | None, selection: tuple | None) -> None:
        """Show a new selection: ``("corner"|"side"|"patch", model id)`` or ``None``."""
        self.doc = doc
        self.selection = selection
        self.refresh()

    def refresh(self) -> None:
        """Bring the shown values up to date with the model."""
        doc, sel = self.doc, self.selection
        if doc is None or not doc.exists(sel):
            self._show_nothing()
        else:
            kind, key = sel
            if kind == "corner":
                self._show_corner(key)
            elif kind == "side":
                self._show_side(key)
            elif kind == "strip":
                self._show_strip(key)
            else:
                self._show_patch(key)
        self._show_density()
        self._update_highlight()

    def focus_edge_length(self) -> None:
        """Put the keyboard focus in the density field (shown with nothing selected), its text
        selected for typing over."""
        if self.doc is None or not self.density_group.isVisibleTo(self):
            return
        self.edge_length.setFocus(Qt.ShortcutFocusReason)
        self.edge_length.selectAll()

    def preferred_width(self) -> int:
        """A width at which no alternative's text is cut (the longest one, with its picture)."""
        # The combo's own width, then the group box's and the panel's margins.
        return self.alternatives.sizeHint().width() + 2 * 24

    # ------------------------------------------------------------ selection
    def _hint(self) -> str:
        if self.doc is None:
            return ("No surface open. Open one with File ▸ Open Surface (Ctrl+O), "
                    "or drop a mesh file on the window.")
        loops = self.doc.surface.n_boundary_loops
        if loops:
            return (f"The surface has {plural(loops, 'open boundary', 'open boundaries')} "
                    "(holes or rims): keep patches off them.")
        return ""

    def _show_nothing(self) -> None:
        self.title.setText("Nothing selected" if self.doc is not None else "No surface open")
        self.info.setText(self._hint())
        self._set_count_rows([])
        self._hide_pattern()
        net = self.doc.network if self.doc is not None else None
        self._show_problems(sorted(net.patches) if net is not None else [])

    def _show_corner(self, corner_id: int) -> None:
        doc = self.doc
        p = doc.network.corner(corner_id).position
        self.title.setText(f"Corner {corner_id}")
        self.info.setText(f"at ({p[0]:.3f}, {p[1]:.3f}, {p[2]:.3f}); "
                          f"{len(doc.network.corner_sides(corner_id))} sides")
        self._set_count_rows([])
        self._hide_pattern()
        self._show_problems(sorted({q for s in doc.network.corner_sides(corner_id)
                                    for q in doc.network.side_patches(s)}))

    def _show_side(self, side_id: int) -> None:
        net = self.doc.network
        side = net.side(side_id)
        patches = net.side_patches(side_id)
        self.title.setText(f"Side {side_id}")
        self._set_count_rows([("Edges", side_id, "sideCount")])
        self._hide_pattern()
        self.info.setText(f"length {side.length:.3f}; borders "
                          + (", ".join(f"patch {p}" for p in patches)
                             if patches else "no patch"))
        self._show_problems(patches)

    def _show_strip(self, side_id: int) -> None:
        net = self.doc.network
        sides = net.strip(side_id)
        self.title.setText(f"Strip through side {side_id} ({plural(len(sides), 'side')})")
        self._set_count_rows([])
        self._hide_pattern()
        patches = sorted({p for s in sides for p in net.side_patches(s)})
        self.info.setText("counts " + ", ".join(str(net.side(s).count) for s in sides)
                          + f" across {plural(len(patches), 'patch', 'patches')}; + and − step them all")
        self._show_problems(patches)

    def _show_density(self) -> None:
        # With nothing selected only: the network's own settings, where no field of a selection
        # could be pushed about by it.
        doc = self.doc
        self.density_group.setVisible(doc is not None and not doc.exists(self.selection))
        if not self.density_group.isVisibleTo(self):
            return
        box, diagonal = self.edge_length, float(doc.surface.diagonal)
        box.blockSignals(True)
        try:
            box.set_surface_size(diagonal, diagonal / MAX_SIDE_COUNT)
            box.setValue(doc.network.target_edge_length)
        finally:
            box.blockSignals(False)

    def _edge_length_changed(self, value: float) -> None:
        if self._set_edge_length is not None and self.doc is not None:
            self._set_edge_length(value)

    def _show_patch(self, patch_id: int) -> None:
        net = self.doc.network
        patch = net.patch(patch_id)
        mesh = net.patch_mesh(patch_id)
        self.title.setText(f"Patch {patch_id} ({patch.n_sides} sides)")
        self._set_count_rows([(f"Side {side_name(patch.n_sides, i)}", s, f"patchCount{i}")
                              for i, s in enumerate(patch.sides)])
        self._show_pattern(patch_id, mesh)
        if mesh is not None:
            params = ", ".join(f"{k}={v}" for k, v in mesh.params.items())  # ", " lets it wrap
            marks = irregular_marks(mesh)
            n3 = sum(1 for _, v in marks if v == 3)
            n5 = sum(1 for _, v in marks if v == 5)
            parts = [f"{n}× valence {v}" for n, v in ((n3, 3), (n5, 5)) if n]
            if len(marks) > n3 + n5:
                parts.append(f"{len(marks) - n3 - n5} other")
            self.info.setText(
                f"pattern {mesh.pattern} (its {SHAPES[patch.n_sides].side_names[0]}: side "
                f"{mesh.quad.caller_side(0)})\nparameters: {params or '—'}\n"
                f"{mesh.n_faces} quads; irregular: {', '.join(parts) or 'none'}"
                + f"\nscaled Jacobian min {mesh.min_scaled_jacobian:.2f}, "
                  f"mean {mesh.mean_scaled_jacobian:.2f}")
        else:
            self.info.setText("no quads")
        self._show_problems([patch_id])

    def _show_problems(self, patches) -> None:
        """The reasons of the given patches' problems, and the parity button if any patch is odd."""
        net = self.doc.network if self.doc is not None else None
        reasons = []
        if net is not None:
            reasons = [f"patch {p}: {net.problem(p)}" for p in patches
                       if p in net.patches and net.problem(p)]
        self.problem.setText("\n".join(reasons))
        self.problem.setVisible(bool(reasons))
        self.fix_button.setVisible(bool(net is not None and net.odd_patches()))

    # --------------------------------------------------------------- counts
    def _set_count_rows(self, rows: list[tuple[str, int, str]]) -> None:
        """Show one count field per (label, side id, object name), reusing the fields there are."""
        form = self.counts_form
        _take_rows(form, len(rows))
        self.count_boxes = {}
        for i, (label, side_id, name) in enumerate(rows):
            if i < form.rowCount():
                box = form.itemAt(i, QFormLayout.FieldRole).widget()
                form.itemAt(i, QFormLayout.LabelRole).widget().setText(label)
            else:
                box = self._count_box()
                form.addRow(label, box)
            box.side_id = side_id
            box.setObjectName(name)
            self._set_quiet(box, self.doc.network.side(side_id).count)
            self.count_boxes[side_id] = box
        self.counts_group.setVisible(bool(rows))

    def _count_box(self) -> CountSpinBox:
        box = CountSpinBox()
        box.setMinimumWidth(70)
        box.setRange(1, MAX_COUNT)
        box.setKeyboardTracking(False)  # typing "12" must not step through "1"
        box.valueChanged.connect(lambda value, b=box: self._count_changed(b, value))
        box.attention.connect(self._update_highlight)
        return box

    def _count_changed(self, box: CountSpinBox, value: int) -> None:
        if box.side_id is not None:
            self._set_count(box.side_id, value)

    @staticmethod
    def _set_quiet(box, value) -> None:
        if box.value() != value:
            box.blockSignals(True)
            box.setValue(value)
            box.blockSignals(False)

    def _update_highlight(self) -> None:
        """Tell the window which side's field the pointer is over (or, failing that, has focus)."""
        boxes = list(self.count_boxes.values())
        side = next((b.side_id for b in boxes if b.underMouse()), None)
        if side is None:
            side = next((b.side_id for b in boxes if b.hasFocus()), None)
        if side != self._highlighted:
            self._highlighted = side
            if self._highlight_side is not None:
                self._highlight_side(side)

    @property
    def highlighted_side(self) -> int | None:
        """The side whose count field is hovered or focused, if any."""
        return self._highlighted

    # -------------------------------------------------------------- pattern
    def _hide_pattern(self) -> None:
        self._patch_id = None
        _take_rows(self.controls_form, self._fixed_control_rows)
        self.control_boxes = {}
        self._control_state = None
        self.controls_group.hide()

    def _alternatives_of(self, sides: tuple) -> list:
        alts = self._alternatives_cache.get(sides)
        if alts is None:
            import quadcore

            # Listing alternatives builds every feasible pattern: a few ms,
            # too much to repeat on every spinbox step of the same counts.
            try:
                alts = list(quadcore.alternatives(list(sides)))
            except quadcore.InvalidSides:
                alts = []
            if len(self._alternatives_cache) > 256:
                self._alternatives_cache.clear()
            self._alternatives_cache[sides] = alts
        return alts

    def _show_pattern(self, patch_id: int, mesh) -> None:
        """The alternatives and control fields of a patch, updated in place."""
        self._patch_id = patch_id
        self.controls_group.show()
        combo = self.alternatives
        if mesh is None:
            # Nothing to choose from; the group keeps its place (disabled) so
            # the fields below the counts do not jump while the total is odd.
            self._current_quad = None
            self._alternatives, self._alternative_controls = [], []
            combo.set_items(["— (the patch cannot be filled)"], 0)
            self.controls_group.setEnabled(False)
            _take_rows(self.controls_form, self._fixed_control_rows)
            self.control_boxes = {}
            self._control_state = None
            return
        self.controls_group.setEnabled(True)
        quad = mesh.quad
        self._current_quad = quad
        alts = self._alternatives_of(tuple(quad.sides))
        alt_controls = [{"pattern": a.pattern, "rotation": a.rotation, "mirrored": a.mirrored} for a in alts]
        current = {"pattern": quad.pattern, "rotation": quad.rotation, "mirrored": quad.mirrored}
        index = alt_controls.index(current) if current in alt_controls else -1
        if alt_controls != self._alternative_controls or combo.count() != len(alt_controls):
            self._alternatives, self._alternative_controls = alts, alt_controls
            combo.set_items([describe_alternative(c, len(quad.sides)) for c in alt_controls], index)
        else:
            combo.set_current_quietly(index)
        # The chosen item's picture shows the controls as they are now.
        if index >= 0:
            combo.redraw_icon(index)
        self._show_control_fields(quad)

    def _show_control_fields(self, quad) -> None:
        ranges = dict(quad.control_ranges)
        names = sorted(ranges)
        form = self.controls_form
        if names != sorted(self.control_boxes):
            _take_rows(form, self._fixed_control_rows)
            self.control_boxes = {}
            for name in names:
                box = ControlSpinBox()
                box.setObjectName(f"control_{name}")
                box.valueChanged.connect(lambda value, n=name: self._change_control(n, value))
                self.control_boxes[name] = box
                form.addRow(control_label(name, quad), box)
            self._control_state = None
        state = (quad.pattern, quad.rotation, quad.mirrored, tuple(sorted(ranges.items())),
                 tuple(sorted(quad.controls.items())))
        if state == self._control_state and all(
                box.value() == int(quad.controls.get(name, ranges[name][0]))
                for name, box in self.control_boxes.items()):
            return  # a count step that left the pattern's controls as they were
        self._control_state = state
        for name in names:
            box = self.control_boxes[name]
            lo, hi = ranges[name]
            # Another orientation of the same pattern puts its sides elsewhere.
            form.labelForField(box).setText(control_label(name, quad))
            box.setToolTip(_control_tip(name, quad, lo, hi))
            box.blockSignals(True)
            box.setRange(lo, hi)
            box.setValue(int(quad.controls.get(name, lo)))
            box.blockSignals(False)
            box.setEnabled(hi > lo)

    def _alternative_icon(self, index: int) -> QIcon:
        if not 0 <= index < len(self._alternatives):
            return QIcon()  # the placeholder of a patch that cannot be filled
        ratio = self.devicePixelRatioF()
        quad = self._current_quad
        controls = self._alternative_controls[index] if index < len(self._alternative_controls) else None
        if quad is not None and controls == {"pattern": quad.pattern, "rotation": quad.rotation,
                                             "mirrored": quad.mirrored}:
            return layout_icon(quad, ICON_SIZE, ratio)
        return layout_icon(self._alternatives[index], ICON_SIZE, ratio)

    def _choose_alternative(self, index: int) -> None:
        if self._patch_id is None or not 0 <= index < len(self._alternative_controls):
            return
        # A different pattern or orientation starts from its default
        # controls: the old pattern's paddings may not exist in it.
        controls = self._alternative_controls[index]
        n_sides = self.doc.network.patch(self._patch_id).n_sides
        self._set_fill(self._patch_id, FillChoice(**controls), f"Pattern: {describe_alternative(controls, n_sides)}")

    def _change_control(self, name: str, value: int) -> None:
        if self._patch_id is None or self.doc is None:
            return
        mesh = self.doc.network.patch_mesh(self._patch_id)
        if mesh is None:
            return
        quad = mesh.quad
        fill = FillChoice(quad.pattern, quad.rotation, quad.mirrored, {**quad.controls, name: int(value)})
        self._set_fill(self._patch_id, fill, f"{control_label(name, quad)}: {int(value)}")
