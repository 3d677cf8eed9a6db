"""Our hard studies (tests/data/studies, written by scripts/make_studies.py), animated and
measured in the evaluated scene: one row per study with every figure of
scripts/evaluate_performance.py (pad on key at onset, mid-note and through the hold,
key-press F1, sinks, keys moving alone, anticipation, jerk...), the studies together, and
the seconds each took to animate and to measure.

Run: .venv/bin/python benchmarks/bench_studies.py [--json OUT.json]
"""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "scripts"))

from evaluate_performance import main

if __name__ == "__main__":
    reports = main(["--studies", *sys.argv[1:]])
    for r in reports:
        s = r.seconds
        print(
            f"{Path(r.path).stem:24s} {r.notes:5d} notes: animated in {s['animate']:5.1f} s, measured in "
            f"{s['sampling'] + s['checks']:5.1f} s ({r.samples} samples)"
        )
