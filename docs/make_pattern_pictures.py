"""Draw every pattern as quadcore builds it: ``python docs/make_pattern_pictures.py``.

Writes ``docs/patterns/<pattern>.png`` with three instances each (minimal,
padded, edge flow). For the paper's patterns these are the side counts of the
pattern atlas the project was given, each chosen by the paper's rule; for the
two-, five- and six-sided patterns they are the core alone, every side padded
once, and every edge loop at 2 with the paddings at 1, in the pattern's own
frame, so a reader can check the pictures against the equations listed in
``docs/patterns.md``.
"""

from pathlib import Path

import quadcore
from quadcore.draw import draw_patches
from quadcore.patterns import PATTERNS

INSTANCES = {
    "rect-0": [[5, 3, 5, 3], [2, 2, 2, 2], [8, 4, 8, 4]],
    "rect-1": [[2, 2, 1, 1], [4, 4, 3, 3], [5, 5, 1, 1]],
    "rect-2": [[3, 1, 1, 1], [5, 3, 3, 3], [8, 4, 1, 3]],
    "rect-3": [[5, 1, 1, 1], [12, 3, 4, 3], [9, 2, 1, 2]],
    "rect-4": [[6, 2, 1, 1], [13, 4, 4, 3], [11, 5, 1, 1]],
    "tri-1": [[2, 1, 1], [5, 4, 3], [7, 6, 5]],
    "tri-2": [[4, 1, 1], [10, 4, 4], [10, 2, 2]],
    "tri-3": [[5, 2, 1], [10, 5, 3], [9, 3, 2]],
}
NSIDED = ["digon-0", "digon-1", "pent-0", "pent-1", "pent-2", "pent-3", "hex-0", "hex-1", "hex-2", "hex-3"]


def nsided_instances(name: str):
    """The core, every side padded once, every loop at 2 (paddings 1), built in the pattern's frame."""
    pattern = PATTERNS[name]
    patches = []
    for padding, loop in ((0, 0), (1, 0), (1, 2)):
        params = {k: padding if k.startswith("p") else loop for k in pattern.param_names}
        controls = {k: params[k] for k in pattern.control_names}
        sides = pattern.side_counts(params)
        patches.append(quadcore.quadrangulate(sides, pattern=name, rotation=0, mirrored=False, **controls))
    return patches


def main() -> None:
    out = Path(__file__).resolve().parent / "patterns"
    out.mkdir(exist_ok=True)
    for name, instances in INSTANCES.items():
        patches = [quadcore.quadrangulate(sides) for sides in instances]
        assert all(p.pattern == name for p in patches), name
        draw_patches(patches, out / f"{name}.png", size=(1500, 560))
        print(out / f"{name}.png")
    for name in NSIDED:
        draw_patches(nsided_instances(name), out / f"{name}.png", size=(1500, 560))
        print(out / f"{name}.png")


if __name__ == "__main__":
    main()
