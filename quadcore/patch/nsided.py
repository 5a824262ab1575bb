"""Patterns for two, five and six sides (the SGP 2014 follow-up), each given as data.

A pattern here is nothing but its *core*: a few quads between the corners
``C0..C{N-1}`` and inner vertices ``V*``, plus the *edge loops* the facts name
by a core edge each loop crosses (``/work/shared/patterns/nsided.md``). Every
core chord carries one edge plus the loops across it, the padding strips
(``p_i`` along side ``i``) are laid as for the paper's patterns, and an edge
loop ``q_i`` that changes the sides exactly as ``p_i`` does is side ``i``'s
*inner* padding: part of ``p_i`` moved through the middle. The side
equations follow by counting (``tests/core/test_nsided.py`` checks them
against the facts' table), and :class:`quadcore.side_system.SideSystem`
solves them: for given sides the free loops fix the paddings.

Defaults keep irregular vertices off the boundary whenever the counts allow
it: every boundary irregular vertex of the core names the sides whose strips
move it inside (its side, or both sides of a corner), and the sets of strips
are tried best first (flat side vertices, then the number left on the
boundary) until the system has a solution with those strips present; within
it each loop is the middle of its range, and a padding with an inner share is
split evenly, the strip taking the odd edge.
"""

from __future__ import annotations

import functools
import itertools
import operator
from typing import Mapping, Sequence

import numpy as np

from ..errors import InvalidSides
from .layout import REGULAR_VALENCE, CoarseLayout, chord_members
from .patterns import Pattern, _check_integer, _PatternTables, shown_number
from .side_system import UNBOUNDED, SideSystem, neighbour_matrix

__all__ = ["NSidedPattern", "NSIDED_PATTERNS"]

#: Typical count of a core chord that carries loops, to choose the builder's runs.
_TYPICAL_LOOP_COUNT = 100


def _boundary_loop(faces: list[tuple[str, ...]]) -> list[str]:
    """The core's boundary, counter-clockwise from ``C0``."""
    directed = {(f[k], f[(k + 1) % 4]) for f in faces for k in range(4)}
    following = {a: b for a, b in directed if (b, a) not in directed}
    loop = ["C0"]
    while following[loop[-1]] != "C0":
        loop.append(following[loop[-1]])
    return loop


def _chords(faces: list[tuple[str, ...]]) -> list[list[tuple[str, str]]]:
    """The core's coarse edges grouped into chords (opposite edges of a quad share one)."""
    key = lambda a, b: (a, b) if a < b else (b, a)  # noqa: E731 - a tiny local helper
    parent: dict[tuple[str, str], tuple[str, str]] = {}

    def root(e):
        while parent.setdefault(e, e) != e:
            e = parent[e]
        return e

    for a, b, c, d in faces:
        for e1, e2 in ((key(a, b), key(c, d)), (key(b, c), key(d, a))):
            parent[root(e1)] = root(e2)
    groups: dict[tuple[str, str], list] = {}
    for e in sorted(parent):
        groups.setdefault(root(e), []).append(e)
    return sorted(groups.values())


class NSidedPattern(Pattern):
    """A pattern given by its core quads and named edge loops.

    Parameters
    ----------
    name : str
    n_sides : int
    faces : sequence of str
        Core quads, counter-clockwise, by vertex name (``"C0 V0 C1 C2"``).
    loops : mapping of str to str
        Each edge loop's name and one core edge it crosses (``"V0 C0"``);
        ``q<i>`` is side ``i``'s inner padding.
    """

    axes = ()

    def __init__(self, name: str, n_sides: int, faces: Sequence[str], loops: Mapping[str, str]) -> None:
        self.name, self.n_sides = name, n_sides
        self.strip_order = tuple(range(n_sides - 1, -1, -1))  # side 0's strips outermost, as B's
        quads = [tuple(face.split()) for face in faces]
        names = sorted({v for q in quads for v in q}, key=lambda v: (v[0] != "C", int(v[1:])))
        boundary = _boundary_loop(quads)
        chords = _chords(quads)
        self.topology = _PatternTables(
            " ".join(names), list(faces), " ".join(boundary), " ".join(f"C{i}" for i in range(n_sides)),
            chord_edges=[group[0] for group in chords],
        )
        chord_of = {e: k for k, group in enumerate(chords) for e in group}
        self._loop_chord = {}
        for loop, edge in loops.items():
            a, b = edge.split()
            self._loop_chord[loop] = chord_of[(a, b) if a < b else (b, a)]
        if len(set(self._loop_chord.values())) != len(loops):
            raise ValueError(f"{name}: two loops cross the same chord")
        # Core edges of each side, by chord: the side equations follow.
        sides_of_chord = np.zeros((n_sides, len(chords)), dtype=np.int64)
        corners = [boundary.index(f"C{i}") for i in range(n_sides)] + [len(boundary)]
        for side in range(n_sides):
            run = (boundary + boundary[:1])[corners[side] : corners[side + 1] + 1]
            for a, b in zip(run, run[1:]):
                sides_of_chord[side, chord_of[(a, b) if a < b else (b, a)]] += 1
        self.base = tuple(int(x) for x in sides_of_chord.sum(axis=1))
        self.inner = {}  # inner loop name -> the side whose padding it shares
        strips = neighbour_matrix(n_sides)
        for loop, chord in self._loop_chord.items():
            if loop.startswith("q"):
                side = int(loop[1:])
                if not np.array_equal(sides_of_chord[:, chord], strips[:, side]):
                    raise ValueError(f"{name}: {loop} does not change the sides as p{side} does")
                self.inner[loop] = side
        self.free_loops = tuple(loop for loop in loops if loop not in self.inner)
        self.loop_ends = {loop: tuple(int(x) for x in sides_of_chord[:, self._loop_chord[loop]]) for loop in loops}
        self.system = SideSystem(self.base, [[self.loop_ends[x][i] for x in self.free_loops] for i in range(n_sides)])

    # ------------------------------------------------------------- symmetry
    @functools.cached_property
    def side_symmetries(self) -> tuple[tuple[int, ...], ...]:
        """Side maps ``sigma`` (side ``i`` to side ``sigma[i]``) under which the core and its loops map to
        themselves: two orientations whose pattern-frame sides differ by one fill the patch alike.

        Rotations take corner ``C_i`` to ``C_(i+k)``, mirrors to ``C_(k-i)``;
        a side's vertices follow it (backwards under a mirror), inner
        vertices follow the quads they share with mapped ones.
        """
        n, faces = self.n_sides, self.topology.faces
        boundary, corners = self.topology.boundary, self.topology.corners
        runs = []
        for side in range(n):
            start, end = boundary.index(corners[side]), boundary.index(corners[(side + 1) % n])
            runs.append((boundary + boundary)[start : end + (len(boundary) if end <= start else 0) + 1])
        face_sets = {frozenset(face): face for face in faces}
        loop_chords = {self._loop_chord[loop] for loop in self._loop_chord}
        chord_of = {e: k for k, chord in enumerate(self.topology.chords) for e in chord}
        found = []
        for shift, mirrored in itertools.product(range(n), (False, True)):
            sigma = [((shift - i - 1) if mirrored else (i + shift)) % n for i in range(n)]
            image = {}
            ok = True
            for side in range(n):
                target = runs[sigma[side]][::-1] if mirrored else runs[sigma[side]]
                if len(target) != len(runs[side]):
                    ok = False
                    break
                image.update(zip(runs[side], target))
            while ok and len(image) < self.topology_size:
                progress = False
                for face in faces:
                    known = [v for v in face if v in image]
                    if len(known) == 4 or len(known) < 2:
                        continue
                    matches = [f for f in faces if {image[v] for v in known} <= set(f)]
                    if len(matches) != 1:
                        continue
                    match = matches[0]
                    # Walk the face and its image in step (backwards under a mirror).
                    k = face.index(known[0])
                    m = match.index(image[known[0]])
                    direction = -1 if mirrored else 1
                    for step in range(4):
                        v, w = face[(k + step) % 4], match[(m + direction * step) % 4]
                        if image.setdefault(v, w) != w:
                            ok = False
                    progress = True
                if not progress:
                    ok = False
            if not ok or len(set(image.values())) != len(image):
                continue
            key = lambda a, b: (a, b) if a < b else (b, a)  # noqa: E731
            mapped_faces = {frozenset(image[v] for v in face) for face in faces}
            if mapped_faces != set(face_sets):
                continue
            mapped_loops = {chord_of[key(image[a], image[b])] for a, b in (self.topology.chords[c][0] for c in loop_chords)}
            inner_ok = all(
                chord_of[key(*(image[v] for v in self.topology.chords[self._loop_chord[loop]][0]))]
                == self._loop_chord.get(f"q{sigma[side]}") for loop, side in self.inner.items()
            )
            if mapped_loops == loop_chords and inner_ok and tuple(sigma) not in found:
                found.append(tuple(sigma))
        return tuple(found)

    @functools.cached_property
    def _symmetry_images(self) -> tuple:
        """One function per side symmetry, taking pattern-frame sides to their image."""
        return tuple(operator.itemgetter(*sigma) for sigma in self.side_symmetries)

    @functools.cached_property
    def topology_size(self) -> int:
        return 1 + max(v for face in self.topology.faces for v in face)

    # ----------------------------------------------------------------- names
    @property
    def control_names(self) -> tuple[str, ...]:
        return (*self.free_loops, *self.inner)

    @functools.cached_property
    def param_names(self) -> tuple[str, ...]:
        """The facts' parameter names: paddings ``p0..``, free loops, inner paddings."""
        return (*(f"p{i}" for i in range(self.n_sides)), *self.free_loops, *self.inner)

    # --------------------------------------------------------- side equations
    def side_counts(self, params: Mapping[str, int]) -> tuple[int, ...]:
        """The side counts these parameters give (the facts' equations)."""
        strips = neighbour_matrix(self.n_sides) @ np.array([params[f"p{i}"] for i in range(self.n_sides)])
        loops = sum((np.array(self.loop_ends[name]) * params[name] for name in self._loop_chord), np.zeros(self.n_sides))
        return tuple(int(x) for x in np.array(self.base) + strips + loops)

    def chord_counts(self, params: Mapping[str, int], inner: Mapping[str, int]) -> tuple[int, ...]:
        counts = [1] * len(self.topology.chords)
        for loop, chord in self._loop_chord.items():
            counts[chord] += inner[loop] if loop in self.inner else params[loop]
        return tuple(counts)

    def _typical_core_counts(self) -> list[int]:
        looped = set(self._loop_chord.values())
        return [_TYPICAL_LOOP_COUNT if k in looped else 1 for k in range(len(self.topology.chords))]

    def _shares(self, params: Mapping[str, int], controls: Mapping[str, int]):
        strips = [params[f"p{i}"] for i in range(self.n_sides)]
        return strips, {loop: params[loop] for loop in self.inner}

    # ------------------------------------------------------------ boundary
    @functools.cached_property
    def _strip_sets(self) -> list[tuple[np.ndarray, tuple[int, int]]]:
        """Sets of strips worth asking for, best first, with the boundary key each leaves.

        Each boundary irregular vertex of the core needs the strips along its
        side (both sides at a corner); asking for the strips of some of them
        leaves the others on the boundary. One set per choice of vertices to
        move inside, ranked by (flat side vertices, boundary irregular
        vertices) left, then by fewer strips asked for.
        """
        core = CoarseLayout(self.n_sides, self.topology.faces, self.topology.boundary, self.topology.corners,
                            {e: 1 for chord in self.topology.chords for e in chord})
        side_of = {v: side for side in range(self.n_sides) for v in core.side_vertices(side)[1:-1]}
        needs = []
        for v, valence, location in core.irregular():
            if location == "corner":
                k = core.corners.index(v)
                needs.append((frozenset({(k - 1) % self.n_sides, k}), False))
            elif location == "side":
                needs.append((frozenset({side_of[v]}), valence < REGULAR_VALENCE["side"]))
        options = {}
        for chosen in itertools.product((False, True), repeat=len(needs)):
            asked = frozenset().union(*(sides for (sides, _), pick in zip(needs, chosen) if pick))
            left = [flat for sides, flat in needs if not sides <= asked]
            options[asked] = (sum(left), len(left))
        ranked = sorted(options.items(), key=lambda item: (item[1], len(item[0]), sorted(item[0])))
        return [(np.array([side in asked for side in range(self.n_sides)], dtype=np.int64), key)
                for asked, key in ranked]

    # -------------------------------------------------------------- solving
    @functools.cached_property
    def _asked(self) -> np.ndarray:
        """``(S, n_sides)``: the strip sets of :attr:`_strip_sets`, as rows."""
        return np.array([asked for asked, _ in self._strip_sets], dtype=np.int64)

    def feasible(self, sides: Sequence[int]) -> bool:
        return self.system.solve(sides) is not None

    def _check_given(self, given: Mapping[str, int]) -> None:
        unknown = sorted(set(given) - set(self.control_names))
        if unknown:
            raise InvalidSides(
                f"{self.name} has no control {', '.join(map(repr, unknown))}; its controls are: "
                f"{', '.join(self.control_names) or 'none'}"
            )
        for key, value in given.items():
            _check_integer(f"control {key!r}", value)
            if value < 0:
                raise InvalidSides(f"{self.name}: {key}={shown_number(value)} is out of range; controls are at least 0")

    def _held(self, given: Mapping[str, int]):
        """Loop bounds and least paddings that hold the given controls."""
        k = len(self.free_loops)
        lower_x = np.zeros(k, dtype=np.int64)
        upper_x = np.full(k, UNBOUNDED, dtype=np.int64)
        held_inner = np.zeros(self.n_sides, dtype=np.int64)
        # A value above UNBOUNDED has no solution either way; held at UNBOUNDED it stays within int64
        # and is refused as out of range like any other.
        for j, loop in enumerate(self.free_loops):
            if loop in given:
                lower_x[j] = upper_x[j] = min(int(given[loop]), UNBOUNDED)
        for loop, side in self.inner.items():
            if loop in given:
                held_inner[side] = min(int(given[loop]), UNBOUNDED)
        return lower_x, upper_x, held_inner

    def best_fills(self, frames: Sequence[Sequence[int]], given: Mapping[str, int], worse_than=None) -> list:
        """The best fills of several pattern-frame sides at once (the orientations of one input).

        Returns, for each of ``frames``, its complete controls and parameters,
        or ``None`` where the pattern cannot fill it with ``given`` held, or
        where another of ``frames`` leaves fewer irregular vertices on the
        boundary, or where the boundary key (flat side vertices, boundary
        irregular vertices) would not be below ``worse_than``: for a
        selection those can never win.
        """
        self._check_given(given)
        if not given and len(self.side_symmetries) > 1:
            # Orientations that a symmetry of the pattern maps onto each other fill the patch
            # alike: only the one with the largest pattern-frame sides of each is solved.
            found: list = [None] * len(frames)
            chosen: dict[tuple, int] = {}
            for o, sides in enumerate(frames):
                image = max(pick(sides) for pick in self._symmetry_images)
                if image not in chosen or tuple(sides) == image:
                    chosen[image] = o
            picked = sorted(chosen.values())
            for o, fill in zip(picked, self._best_fills([frames[o] for o in picked], given, worse_than)):
                found[o] = fill
            return found
        return self._best_fills(frames, given, worse_than)

    def _best_fills(self, frames, given, worse_than) -> list:
        lower_x, upper_x, held_inner = self._held(given)
        h, x0 = self.system.right_hand_sides(frames, held_inner, lower_x, upper_x)
        ok = self.system.real_feasible(h, self._asked)  # (orientations, strip sets), best sets first
        keys = [key for _, key in self._strip_sets]
        if worse_than is not None:
            ok[:, [s for s, key in enumerate(keys) if key >= worse_than]] = False
        while ok.any():
            first = np.where(ok.any(axis=1), ok.argmax(axis=1), len(keys))
            best = min(keys[s] for s in first if s < len(keys))
            chosen = [o for o, s in enumerate(first.tolist()) if s < len(keys) and keys[s] == best]
            raised = h[chosen]
            raised[:, : self.n_sides] -= 2 * self._asked[first[chosen]]
            loops = self.system.complete_all(raised, x0[chosen])
            missing = [o for o, found in zip(chosen, loops) if found is None]
            if missing:  # real but not whole: those orientations try their next set
                ok[missing, first[missing]] = False
                continue
            found: list = [None] * len(frames)
            for o, found_loops in zip(chosen, loops):
                found[o] = self._fill(frames[o], found_loops, given)
            return found
        return [None] * len(frames)

    def _fill(self, sides, loops: np.ndarray, given: Mapping[str, int]) -> tuple[dict[str, int], dict[str, int]]:
        """Complete controls and parameters from the loops, a padding's inner share even by default."""
        paddings = self.system.paddings(sides, loops)
        controls = {loop: int(value) for loop, value in zip(self.free_loops, loops)}
        params = {f"p{i}": int(p) for i, p in enumerate(paddings)}
        params.update(controls)
        for loop, side in self.inner.items():
            share = int(given[loop]) if loop in given else int(paddings[side]) // 2
            controls[loop] = params[loop] = share
            params[f"p{side}"] -= share
        return controls, params

    def resolve(self, sides: Sequence[int], given: Mapping[str, int]) -> tuple[dict[str, int], dict[str, int]]:
        """Complete and check the controls for these (pattern-frame) sides, and the parameters they give.

        Raises
        ------
        InvalidSides
            For an unknown control, a non-integer, or a value that no choice
            of the other controls completes (the message names the range).
        """
        found = self.best_fills([tuple(sides)], given)[0]
        if found is None:
            self._refuse(sides, given)
        return found

    def _refuse(self, sides: Sequence[int], given: Mapping[str, int]) -> None:
        """Raise for given controls that no choice of the others completes, naming a control's range."""
        if not given:
            raise InvalidSides(f"{self.name} cannot fill sides {list(sides)} in this orientation")
        for name in given:
            others = {k: v for k, v in given.items() if k != name}
            found = self.best_fills([tuple(sides)], others)[0]
            if found is None:
                continue
            lo, hi, step = self._ranges(sides, {**found[0], **others})[name]
            every = "" if step == 1 else f" in steps of {step}"
            raise InvalidSides(
                f"{self.name}: {name}={shown_number(given[name])} is out of range; valid values for these sides are "
                + (f"{lo}..{hi}{every}" if lo <= hi else "none")
                + (f" (with {', '.join(f'{k}={v}' for k, v in others.items())})" if others else "")
            )
        shown = ", ".join(f"{key}={shown_number(value)}" for key, value in given.items())
        raise InvalidSides(f"{self.name}: the controls {shown} cannot hold together for these sides; change one")

    def control_ranges(self, sides: Sequence[int], controls: Mapping[str, int]) -> dict[str, tuple[int, int]]:
        """Valid range of each control, the others held (a loop with step 2 takes every other value)."""
        return {name: (lo, hi) for name, (lo, hi, _) in self._ranges(sides, controls).items()}

    def control_steps(self, sides: Sequence[int], controls: Mapping[str, int]) -> dict[str, int]:
        return {name: step for name, (_, _, step) in self._ranges(sides, controls).items()}

    def _ranges(self, sides, controls) -> dict[str, tuple[int, int, int]]:
        loops = np.array([controls[loop] for loop in self.free_loops], dtype=np.int64)
        held_inner = self._held(controls)[2]
        result = {}
        for j, loop in enumerate(self.free_loops):
            result[loop] = self.system.loop_range(sides, loops, j, held_inner)
        paddings = self.system.paddings(sides, loops)
        for loop, side in self.inner.items():
            result[loop] = (0, int(paddings[side]), 1)
        return result

    def control_choices(self, sides: Sequence[int]):
        """Every valid, complete set of controls (a generator: long sides have very many)."""
        for loops in self.system.solutions(sides):
            paddings = self.system.paddings(sides, loops)
            base = {loop: int(value) for loop, value in zip(self.free_loops, loops)}
            inner = list(self.inner.items())
            for shares in itertools.product(*(range(int(paddings[side]) + 1) for _, side in inner)):
                yield {**base, **{loop: share for (loop, _), share in zip(inner, shares)}}

    def params_of(self, sides: Sequence[int], controls: Mapping[str, int]) -> dict[str, int]:
        """The parameters that complete controls give."""
        loops = np.array([controls[loop] for loop in self.free_loops], dtype=np.int64)
        paddings = self.system.paddings(sides, loops)
        params = {f"p{i}": int(p) for i, p in enumerate(paddings)}
        params.update({loop: int(controls[loop]) for loop in self.free_loops})
        for loop, side in self.inner.items():
            params[loop] = int(controls[loop])
            params[f"p{side}"] -= params[loop]
        return params

    def plan(self, sides, controls, params=None):
        return super().plan(sides, controls, self.params_of(sides, controls) if params is None else params)


def _pattern(name: str, n_sides: int, faces: str, loops: str = "") -> NSidedPattern:
    """``faces``: quads separated by commas; ``loops``: ``name: A-B`` items separated by commas."""
    parsed = {}
    for item in filter(None, (part.strip() for part in loops.split(","))):
        loop, edge = item.split(":")
        parsed[loop.strip()] = edge.strip().replace("-", " ")
    return NSidedPattern(name, n_sides, [face.strip() for face in faces.split(",")], parsed)


#: The patterns of the facts, fewest irregular vertices first within each number of sides.
NSIDED_PATTERNS = (
    _pattern("digon-0", 2, "C0 V0 V1 C1", "y: V1-V0"),
    _pattern("digon-1", 2, "C0 V0 C1 V1", "x: V0-C0, y: C1-V0"),
    _pattern("pent-0", 5, "V0 C3 C4 C0, V0 C1 C2 C3"),
    _pattern("pent-1", 5, "C0 V0 C1 C2, C0 C2 C3 C4", "x: V0-C0, q4: C1-V0"),
    _pattern(
        "pent-2", 5, "C0 V0 V3 V4, C1 V4 V3 V2, V0 V1 V2 V3, V4 C3 C4 C0, V4 C1 C2 C3",
        "x: V0-C0, q0: C0-C4, q1: V1-V0, q4: V2-V1",
    ),
    _pattern(
        "pent-3", 5,
        "C0 V0 V5 C4, V0 V1 V6 V5, V1 V2 V7 V6, V2 V3 V8 V7, V3 C1 V4 V8, V4 C2 V7 V8, C2 C3 V6 V7, C3 C4 V5 V6",
        "x: V0-C0, y: V3-V2, q1: V2-V1, q4: V1-V0",
    ),
    _pattern("hex-0", 6, "C0 C1 C2 C5, C2 C3 C4 C5", "x: C1-C0"),
    _pattern(
        "hex-1", 6, "C0 V0 V2 V3, C1 V1 V2 V0, V1 C2 V3 V2, C2 C3 C4 V3, C4 C5 C0 V3",
        "x: V0-C0, y: C1-V0, z: V1-C1, w: C3-C2",
    ),
    _pattern(
        "hex-2", 6, "C0 V0 V2 V4, V0 V1 V3 V2, V1 C1 V5 V3, C1 C2 C3 V5, C3 C4 V4 V5, C4 C5 C0 V4, V2 V3 V5 V4",
        "x: V0-C0, y: V1-V0, q0: C0-C5, q3: C3-C2",
    ),
    _pattern(
        "hex-3", 6,
        "C0 V0 V6 C5, V0 V1 V5 V6, V1 V2 V4 V5, V2 C1 V3 V4, V3 C2 V5 V4, C2 C3 V8 V5, C3 C4 V7 V8, "
        "C4 C5 V6 V7, V5 V8 V7 V6",
        "x: V0-C0, y: V2-V1, z: V1-V0, q3: C3-C2",
    ),
)
