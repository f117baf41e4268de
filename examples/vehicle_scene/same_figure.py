#!/usr/bin/python3
"""same_figure.py A.svg B.svg: exit 0 when the two SVGs are the same drawing.

Every piece of text between numbers must be equal and every number within 0.05 (SVG
pixels, opacities): float noise of a few 1e-6 m in the predictions passes, a figure
edited by hand or drawn from other predictions does not. Used to check that
docs/results/vehicle_scene_t8.svg is what examples/vehicle_scene/run.sh draws.
"""
import re
import sys

NUMBER = re.compile(r"-?\d+(?:\.\d+)?(?:e[-+]?\d+)?")
TOLERANCE = 0.05


def pieces(path):
    with open(path) as f:
        text = f.read()
    return NUMBER.split(text), [float(n) for n in NUMBER.findall(text)]


def main():
    if len(sys.argv) != 3:
        sys.exit("usage: same_figure.py A.svg B.svg")
    (text_a, nums_a), (text_b, nums_b) = pieces(sys.argv[1]), pieces(sys.argv[2])
    if text_a != text_b or len(nums_a) != len(nums_b):
        diff = next((i for i, (a, b) in enumerate(zip(text_a, text_b)) if a != b), min(len(text_a), len(text_b)))
        sys.exit("%s and %s differ in their text near piece %d: %r vs %r" % (
            sys.argv[1], sys.argv[2], diff, text_a[diff:diff + 1], text_b[diff:diff + 1]))
    worst = max((abs(a - b) for a, b in zip(nums_a, nums_b)), default=0.0)
    if worst > TOLERANCE:
        sys.exit("%s and %s differ by %g in a number (more than %g)" % (sys.argv[1], sys.argv[2], worst, TOLERANCE))
    print("same drawing (%d numbers, largest difference %g)" % (len(nums_a), worst))


if __name__ == "__main__":
    main()
