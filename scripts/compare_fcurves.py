"""Do two saved scenes animate the same? The largest difference between their F-curves.

    .venv/bin/python scripts/compare_fcurves.py BEFORE.blend AFTER.blend

Reads every F-curve of every action of both files (Blender 4.4+'s layered actions
through their channelbags, older ones through ``Action.fcurves``), keyed by action,
slot, data path and index, and prints the largest difference of the keyframes' points
and handles, the curves only one file has and those whose key count or interpolation
differ. Exit status 0 when every curve matches exactly, 1 otherwise, 2 without two files. A speed-up that
must not change the animation is checked with it (docs/tuning-log.md, branch fast17).
"""

import sys

import bpy
import numpy as np


def _curves(path):
    bpy.ops.wm.open_mainfile(filepath=path)
    out = {}
    for act in bpy.data.actions:
        bags = [
            (bag.slot.identifier if bag.slot else "", bag.fcurves)
            for layer in getattr(act, "layers", ())
            for strip in layer.strips
            for bag in strip.channelbags
        ]
        if not bags and hasattr(act, "fcurves"):
            bags = [("", act.fcurves)]
        for slot, fcurves in bags:
            for fc in fcurves:
                points = fc.keyframe_points
                n = len(points)
                arrays = []
                for prop in ("co", "handle_left", "handle_right"):
                    a = np.empty(2 * n)
                    points.foreach_get(prop, a)
                    arrays.append(a)
                interp = np.empty(n, dtype=np.int32)
                points.foreach_get("interpolation", interp)
                out[(act.name, slot, fc.data_path, fc.array_index)] = (*arrays, interp)
    return out


def main(argv=None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if len(args) != 2:
        print("usage: compare_fcurves.py BEFORE.blend AFTER.blend", file=sys.stderr)
        return 2
    before_path, after_path = args
    a, b = _curves(before_path), _curves(after_path)
    print(
        f"F-curves {len(a)} / {len(b)}, keys {sum(len(v[3]) for v in a.values())} / {sum(len(v[3]) for v in b.values())}"
    )
    only = sorted(set(a) ^ set(b))
    for key in only:
        print("only in one file:", key)
    co = handles = 0.0
    worst = None
    other = 0
    for key in sorted(set(a) & set(b)):
        (ca, la, ra, ia), (cb, lb, rb, ib) = a[key], b[key]
        if len(ca) != len(cb) or not np.array_equal(ia, ib):
            other += 1
            print("key count or interpolation differs:", key, len(ia), len(ib))
            continue
        if len(ca):
            d = float(np.abs(ca - cb).max())
            if d > co:
                co, worst = d, key
            handles = max(handles, float(np.abs(la - lb).max()), float(np.abs(ra - rb).max()))
    print(f"largest difference: points {co:g} (at {worst}), handles {handles:g}; curves that differ in length: {other}")
    return 0 if not only and not other and co == 0.0 and handles == 0.0 else 1


if __name__ == "__main__":
    sys.exit(main())
