"""Every finger the planner gives on the shared MIDI files, saved or compared note by
note: a speed-up of the planner must leave its plans as they were.

    .venv/bin/python benchmarks/fingering_plans.py --save /tmp/plans.json     # before
    .venv/bin/python benchmarks/fingering_plans.py --compare /tmp/plans.json  # after
"""

import argparse
import json
import sys

from synthetic import SHARED_DATA

from piano_anim.fingering.planner import plan_performance
from piano_anim.score import load_performance

SIZES = ("S", "M", "L")


def plans() -> dict[str, list]:
    """Per file and hand size: per hand, per chord (onset, pitches, fingers, the held notes'
    fingers, flags)."""
    out = {}
    for path in sorted(SHARED_DATA.glob("**/*.mid")):
        performance = load_performance(path)
        for size in SIZES:
            plan = plan_performance(performance, size)
            out[f"{path.relative_to(SHARED_DATA)} {size}"] = [
                [
                    hand,
                    round(c.chord.start, 6),
                    list(c.chord.pitches),
                    list(c.fingers),
                    [f for _, f in c.held],
                    sorted(c.flags),
                ]
                for hand, hand_plan in plan.hands.items()
                for c in hand_plan.chords
            ]
    return out


def differences(before: dict, after: dict) -> list[str]:
    """One line per file whose plan changed: its first differing chord."""
    lines = [f"{name}: missing" for name in sorted(set(before) - set(after))]
    for name in sorted(set(after) - set(before)):
        lines.append(f"{name}: new")
    for name in sorted(set(before) & set(after)):
        if before[name] != after[name]:
            diff = [(a, b) for a, b in zip(before[name], after[name]) if a != b]
            first = diff[0] if diff else (len(before[name]), len(after[name]))
            lines.append(f"{name}: {len(diff)} chords differ, first {first}")
    return lines


if __name__ == "__main__":
    parser = argparse.ArgumentParser()
    group = parser.add_mutually_exclusive_group(required=True)
    group.add_argument("--save", metavar="JSON")
    group.add_argument("--compare", metavar="JSON")
    args = parser.parse_args()
    now = plans()
    if args.save:
        with open(args.save, "w") as f:
            json.dump(now, f)
        print(f"saved {len(now)} plans ({sum(len(v) for v in now.values())} chords) to {args.save}")
    else:
        with open(args.compare) as f:
            lines = differences(json.load(f), json.loads(json.dumps(now)))
        print("\n".join(lines) or f"all {len(now)} plans identical ({sum(len(v) for v in now.values())} chords)")
        sys.exit(1 if lines else 0)
