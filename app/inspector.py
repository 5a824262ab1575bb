"""The inspector panel: what is selected, and spinboxes to change it.

The panel only *asks* for changes, through callbacks the window gives it
(which push undoable commands); it never edits the model itself. When the
model changes, :meth:`Inspector.refresh` updates the shown values in place,
with signals blocked, instead of rebuilding the widgets: a spinbox that is
being held down must survive the regeneration its own step caused, or the
auto-repeat would stop after one step.
"""

from __future__ import annotations

from typing import Callable

from PySide6.QtCore import Qt
from PySide6.QtWidgets import (
    QComboBox,
    QFormLayout,
    QGroupBox,
    QLabel,
    QPushButton,
    QSpinBox,
    QVBoxLayout,
    QWidget,
)

from .document import Document, irregular_marks

__all__ = ["Inspector", "MAX_COUNT"]

#: Largest edge count a spinbox offers (the core refuses patches past its
#: face limit anyway; this keeps a held arrow from running away).
MAX_COUNT = 999

RECT_SIDE_NAMES = ("B", "R", "T", "L")
TRI_SIDE_NAMES = ("B", "R", "L")


#: Each pattern control: its label, the side of the pattern's own frame it
#: names (B = 0, R = 1, T = 2, L = 3; None: none), and what it does. The
#: inspector turns the pattern side into the patch's side, whose name the
#: edge counts above use.
CONTROL_LABELS = {
    "alpha": ("α edge flow", None, "Edge loops around the core: more α moves padding from R and L to B"),
    "pX_left": ("pX along", 3, "How many of the pX padding strips run along this side; the rest along the opposite one"),
    "pX_middle": ("pX in the middle", None, "pX padding between the two valence-3 vertices: moves them apart"),
    "pY_bottom": ("pY along", 0, "How many of the pY padding strips run along this side; the rest along the opposite one"),
    "pR_inner": ("pR in the middle", None, "Part of the pR padding put through the middle instead of along R"),
    "pL_inner": ("pL in the middle", None, "Part of the pL padding put through the middle instead of along L"),
}


def _control_label(name: str, quad) -> str:
    """The control's label, naming the patch's side where the control names one."""
    label, pattern_side, _ = CONTROL_LABELS.get(name, (name, None, ""))
    if pattern_side is None:
        return label
    side = quad.caller_side(pattern_side)
    names = RECT_SIDE_NAMES if len(quad.sides) == 4 else TRI_SIDE_NAMES
    return f"{label} side {side} ({names[side]})"


def _control_tip(name: str, lo: int, hi: int) -> str:
    tip = CONTROL_LABELS.get(name, (name, None, ""))[2]
    return f"{tip} ({name}: {lo}..{hi})" if tip else f"{name}: {lo}..{hi}"


def _describe_alternative(controls: dict) -> str:
    # The rotation is the patch side that plays the pattern's B, mirrored or not.
    text = f"{controls.get('pattern', '?')}, its B on side {controls.get('rotation', 0)}"
    if controls.get("mirrored"):
        text += ", mirrored"
    return text


class Inspector(QWidget):
    """Shows the selection and offers its counts and controls.

    Parameters
    ----------
    set_count : callable(side_id, count)
        Called when a side's spinbox steps.
    set_controls : callable(patch_id, controls, text)
        Called when a pattern control or alternative is chosen.
    fix_parity : callable()
        Called by the "Fix parity" button.
    """

    def __init__(self, set_count: Callable, set_controls: Callable, fix_parity: Callable,
                 parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self._set_count = set_count
        self._set_controls = set_controls
        self._fix_parity = fix_parity
        self.doc: Document | None = None
        self.selection: tuple | None = None
        self._built_for: tuple | None = None
        self.count_boxes: dict[int, QSpinBox] = {}
        self.control_boxes: dict[str, QSpinBox] = {}
        self.alternatives: QComboBox | None = None
        self._alternative_controls: list[dict] = []
        self._alternatives_cache: dict[tuple, list] = {}

        layout = QVBoxLayout(self)
        self.title = QLabel("Nothing selected")
        self.title.setObjectName("inspectorTitle")
        font = self.title.font()
        font.setBold(True)
        self.title.setFont(font)
        layout.addWidget(self.title)
        self.info = QLabel("")
        self.info.setWordWrap(True)
        self.info.setMinimumWidth(120)  # wrap rather than widen the panel
        self.info.setTextInteractionFlags(Qt.TextSelectableByMouse)
        layout.addWidget(self.info)
        self.problem = QLabel("")
        self.problem.setWordWrap(True)
        self.problem.setStyleSheet("color: #e04030;")
        self.problem.hide()
        layout.addWidget(self.problem)
        self.fix_button = QPushButton("Fix parity")
        self.fix_button.setToolTip("Change the fewest sides by one so that every patch has an even total")
        self.fix_button.clicked.connect(lambda: self._fix_parity())
        self.fix_button.hide()
        layout.addWidget(self.fix_button)
        self.counts_group = QGroupBox("Edge counts")
        self.counts_form = QFormLayout(self.counts_group)
        layout.addWidget(self.counts_group)
        self.controls_group = QGroupBox("Pattern")
        self.controls_form = QFormLayout(self.controls_group)
        layout.addWidget(self.controls_group)
        layout.addStretch(1)
        self.counts_group.hide()
        self.controls_group.hide()

    # --------------------------------------------------------------- public
    def show_selection(self, doc: Document | None, selection: tuple | None) -> None:
        """Show a new selection: ``("corner"|"side"|"patch", model id)`` or ``None``."""
        self.doc = doc
        self.selection = selection
        self._built_for = None
        self.refresh()

    def refresh(self) -> None:
        """Bring the shown values up to date with the model."""
        doc, sel = self.doc, self.selection
        if doc is None or not doc.exists(sel):
            self._clear("Nothing selected", self._hint())
            return
        kind, key = sel
        if kind == "corner":
            corner = doc.network.corner(key)
            p = corner.position
            self._clear(f"Corner {doc.handle('corner', key)}",
                        f"at ({p[0]:.3f}, {p[1]:.3f}, {p[2]:.3f}); "
                        f"{len(doc.network.corner_sides(key))} sides")
            return
        if kind == "side":
            self._show_side(key)
        else:
            self._show_patch(key)
        self._built_for = sel

    # -------------------------------------------------------------- helpers
    def _hint(self) -> str:
        if self.doc is None:
            return "Open a surface (File ▸ Open Surface) or drop one on the window."
        odd = self.doc.network.odd_patches()
        return f"{len(odd)} patch(es) have an odd total." if odd else ""

    def _clear(self, title: str, info: str) -> None:
        self.title.setText(title)
        self.info.setText(info)
        odd = bool(self.doc and self.doc.network.odd_patches())
        self.fix_button.setVisible(odd)
        self.problem.hide()
        self._clear_forms()
        self._built_for = None

    def _clear_forms(self) -> None:
        for form in (self.counts_form, self.controls_form):
            while form.rowCount():
                form.removeRow(0)
        self.count_boxes = {}
        self.control_boxes = {}
        self.alternatives = None
        self.counts_group.hide()
        self.controls_group.hide()

    def _count_box(self, side_id: int) -> QSpinBox:
        box = QSpinBox()
        box.setMinimumWidth(70)
        box.setRange(1, MAX_COUNT)
        box.setKeyboardTracking(False)  # typing "12" must not step through "1"
        box.setValue(self.doc.network.side(side_id).count)
        box.valueChanged.connect(lambda value, s=side_id: self._set_count(s, value))
        return box

    @staticmethod
    def _set_quiet(box, value) -> None:
        if box.value() != value:
            box.blockSignals(True)
            box.setValue(value)
            box.blockSignals(False)

    def _show_side(self, side_id: int) -> None:
        net = self.doc.network
        side = net.side(side_id)
        patches = net.side_patches(side_id)
        self.title.setText(f"Side {self.doc.handle('side', side_id)}")
        self.info.setText(f"length {side.length:.3f}; borders "
                          + (", ".join(f"patch {self.doc.handle('patch', p)}" for p in patches)
                             if patches else "no patch"))
        self._show_problems(patches)
        if self._built_for == ("side", side_id):
            self._set_quiet(self.count_boxes[side_id], side.count)
            return
        self._clear_forms()
        self.count_boxes[side_id] = box = self._count_box(side_id)
        box.setObjectName("sideCount")
        self.counts_form.addRow("Edges", box)
        self.counts_group.show()

    def _show_problems(self, patches) -> None:
        net = self.doc.network
        reasons = [f"patch {self.doc.handle('patch', p)}: {net.problem(p)}" for p in patches
                   if net.problem(p)]
        self.problem.setText("\n".join(reasons))
        self.problem.setVisible(bool(reasons))
        self.fix_button.setVisible(bool(net.odd_patches()))

    def _show_patch(self, patch_id: int) -> None:
        net = self.doc.network
        patch = net.patch(patch_id)
        mesh = net.patch_mesh(patch_id)
        self.title.setText(f"Patch {self.doc.handle('patch', patch_id)} ({patch.n_sides} sides)")
        if mesh is not None:
            params = ", ".join(f"{k}={v}" for k, v in mesh.params.items())  # ", " lets it wrap
            marks = irregular_marks(mesh)
            n3 = sum(1 for _, v in marks if v == 3)
            n5 = sum(1 for _, v in marks if v == 5)
            parts = [f"{n}× valence {v}" for n, v in ((n3, 3), (n5, 5)) if n]
            if len(marks) > n3 + n5:
                parts.append(f"{len(marks) - n3 - n5} other")
            self.info.setText(
                f"pattern {mesh.pattern} (its B: side {mesh.quad.caller_side(0)})\nparameters: {params or '—'}\n"
                f"{mesh.n_faces} quads; irregular: {', '.join(parts) or 'none'}"
                + f"\nscaled Jacobian min {mesh.min_scaled_jacobian:.2f}, "
                  f"mean {mesh.mean_scaled_jacobian:.2f}")
        else:
            self.info.setText("no quads")
        self._show_problems([patch_id])
        names = RECT_SIDE_NAMES if patch.n_sides == 4 else TRI_SIDE_NAMES
        rebuild = self._built_for != ("patch", patch_id) or set(self.count_boxes) != set(patch.sides)
        if rebuild:
            self._clear_forms()
            for i, s in enumerate(patch.sides):
                box = self._count_box(s)
                box.setObjectName(f"patchCount{i}")
                self.count_boxes[s] = box
                self.counts_form.addRow(f"Side {i} ({names[i]})", box)
            self.counts_group.show()
        else:
            for s in patch.sides:
                self._set_quiet(self.count_boxes[s], net.side(s).count)
        self._show_controls(patch_id, mesh, rebuild)

    def _show_controls(self, patch_id: int, mesh, rebuild: bool) -> None:
        """Alternatives and control spinboxes; rebuilt only when their set changes."""
        import quadcore

        if mesh is None:
            while self.controls_form.rowCount():
                self.controls_form.removeRow(0)
            self.control_boxes, self.alternatives = {}, None
            self.controls_group.hide()
            return
        quad = mesh.quad
        ranges = dict(quad.control_ranges)
        key = tuple(quad.sides)
        alts = self._alternatives_cache.get(key)
        if alts is None:
            # Listing alternatives builds every feasible pattern: a few ms,
            # too much to repeat on every spinbox step of the same counts.
            try:
                alts = list(quadcore.alternatives(list(quad.sides)))
            except quadcore.InvalidSides:
                alts = []
            if len(self._alternatives_cache) > 256:
                self._alternatives_cache.clear()
            self._alternatives_cache[key] = alts
        alt_controls = [{"pattern": a.pattern, "rotation": a.rotation, "mirrored": a.mirrored}
                        for a in alts]
        current = {"pattern": quad.pattern, "rotation": quad.rotation, "mirrored": quad.mirrored}
        same_shape = (not rebuild and self.alternatives is not None
                      and alt_controls == self._alternative_controls
                      and set(self.control_boxes) == set(ranges))
        if same_shape:
            self._set_quiet_combo(alt_controls.index(current) if current in alt_controls else -1)
            for name, box in self.control_boxes.items():
                lo, hi = ranges[name]
                # Another orientation of the same pattern puts its sides elsewhere.
                self.controls_form.labelForField(box).setText(_control_label(name, quad))
                box.setToolTip(_control_tip(name, lo, hi))
                box.blockSignals(True)
                box.setRange(lo, hi)
                box.setValue(int(quad.controls.get(name, lo)))
                box.blockSignals(False)
            return
        while self.controls_form.rowCount():
            self.controls_form.removeRow(0)
        self.control_boxes = {}
        self._alternative_controls = alt_controls
        combo = QComboBox()
        combo.setObjectName("alternatives")
        combo.setSizeAdjustPolicy(QComboBox.AdjustToMinimumContentsLengthWithIcon)
        combo.setMinimumContentsLength(8)
        for c in alt_controls:
            combo.addItem(_describe_alternative(c))
        self.alternatives = combo
        self._set_quiet_combo(alt_controls.index(current) if current in alt_controls else -1)
        combo.currentIndexChanged.connect(lambda i, p=patch_id: self._choose_alternative(p, i))
        self.controls_form.addRow("Alternative", combo)
        for name, (lo, hi) in sorted(ranges.items()):
            box = QSpinBox()
            box.setObjectName(f"control_{name}")
            box.setRange(lo, hi)
            box.setValue(int(quad.controls.get(name, lo)))
            box.setEnabled(hi > lo)
            box.valueChanged.connect(lambda value, p=patch_id, n=name: self._change_control(p, n, value))
            self.control_boxes[name] = box
            box.setToolTip(_control_tip(name, lo, hi))
            self.controls_form.addRow(_control_label(name, quad), box)
        self.controls_group.show()

    def _set_quiet_combo(self, index: int) -> None:
        if self.alternatives is not None and self.alternatives.currentIndex() != index:
            self.alternatives.blockSignals(True)
            self.alternatives.setCurrentIndex(index)
            self.alternatives.blockSignals(False)

    def _choose_alternative(self, patch_id: int, index: int) -> None:
        if 0 <= index < len(self._alternative_controls):
            # A different pattern or orientation starts from its default
            # controls: the old pattern's paddings may not exist in it.
            self._set_controls(patch_id, dict(self._alternative_controls[index]), "Change pattern")

    def _change_control(self, patch_id: int, name: str, value: int) -> None:
        net = self.doc.network
        mesh = net.patch_mesh(patch_id)
        if mesh is None:
            return
        quad = mesh.quad
        controls = {"pattern": quad.pattern, "rotation": quad.rotation, "mirrored": quad.mirrored,
                    **{k: int(v) for k, v in quad.controls.items()}}
        controls[name] = int(value)
        self._set_controls(patch_id, controls, f"Change {name}")
