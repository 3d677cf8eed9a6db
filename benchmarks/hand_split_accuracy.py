"""How well the automatic hand split recovers the hands a pianist (or the score) gives.

Every piece's own hands are dropped and its notes, merged into one stream, are split again;
the figure is the share of notes put back in their hand. The material:

- the shared two-hand MIDI files (pianoplayer: one track per staff; Beringer: track 1 right,
  track 2 left; Piano Booster: the Solo-Right and Solo-Left tracks);
- ``data/hand_split/``: the two-staff piano scores of music21's corpus as PIG files (upper
  staff right hand; see its README);
- ``hand_split_studies``: hard studies written with the hands a pianist uses.

The split's weights were tuned on part of it; the rest is held out (``held_out``: the Piano
Booster files, ``HELD_OUT_SCORES``, the studies of ``HELD_OUT_SEEDS``), reported apart.
Run: .venv/bin/python benchmarks/hand_split_accuracy.py [SHARED_DATA_DIR]
"""

import sys
import time
from collections import defaultdict
from pathlib import Path

import numpy as np
from hand_split_studies import studies
from synthetic import SHARED_DATA

from piano_anim.fingering.pig import read_pig
from piano_anim.score import load_performance
from piano_anim.score.hand_split import split_agreement, split_hands
from piano_anim.score.model import Note

SCORES = Path(__file__).resolve().parent / "data" / "hand_split"
TUNING_SEED = 0
HELD_OUT_SEEDS = (1, 2)
# Left out of the tuning: the Piano Booster pieces, every other corpus score (in name order)
# and Weber's Concertino (added later, never tuned on), and the studies made with
# HELD_OUT_SEEDS.
HELD_OUT_SCORES = (
    "chopin_mazurka06-2",
    "joplin_maple_leaf_rag",
    "schoenberg_opus19_movement2",
    "schubert_Lindenbaum",
    "schumann_clara_polonaise_op1n1",
    "schumann_clara_polonaise_op1n3",
    "schumann_robert_dichterliebe_no2",
    "weber_concertino_clarinet",
)


def collection(path: Path) -> str:
    if path.parent.name == "midi" and path.parent.parent.name == "beringer":
        return "beringer/" + path.stem.split("_")[0]
    return path.parent.name


def shared_pieces(data_dir=SHARED_DATA):
    """(collection, name, notes) of every shared MIDI file that says which hand plays what."""
    for f in sorted(data_dir.glob("**/*.mid")):
        perf = load_performance(f)
        if perf.hand_source == "automatic split" or len({n.hand for n in perf.notes}) < 2:
            continue
        yield collection(f), f.stem, perf.notes


def score_pieces():
    for f in sorted(SCORES.glob("*.txt")):
        yield "scores", f.stem, [p.note for p in read_pig(f)]


def study_pieces(seed):
    for name, rows in studies(seed).items():
        notes = [Note(int(p), float(s), float(e), 80, h, 0, 0) for p, s, e, h in sorted(rows, key=lambda r: r[1:3])]
        yield f"studies/seed{seed}", name, notes


def held_out(coll: str, name: str) -> bool:
    return (
        coll == "pianobooster"
        or (coll == "scores" and name in HELD_OUT_SCORES)
        or (coll.startswith("studies/") and int(coll.removeprefix("studies/seed")) in HELD_OUT_SEEDS)
    )


def every_piece(data_dir=SHARED_DATA):
    yield from shared_pieces(data_dir) if data_dir.is_dir() else ()
    yield from score_pieces()
    for seed in (TUNING_SEED, *HELD_OUT_SEEDS):
        yield from study_pieces(seed)


def per_piece(data_dir=SHARED_DATA):
    """(collection, name, notes agreeing, notes) for every piece."""
    return [(c, name, split_agreement(notes), len(notes)) for c, name, notes in every_piece(data_dir)]


def measure(data_dir=SHARED_DATA):
    """collection -> [notes agreeing, notes] over the shared MIDI files."""
    totals: dict = defaultdict(lambda: [0, 0])
    for coll, _, notes in shared_pieces(data_dir):
        totals[coll][0] += split_agreement(notes)
        totals[coll][1] += len(notes)
    return dict(totals)


def split_seconds(n_notes=10_000, repeat=3):
    """(seconds, notes): the best of ``repeat`` splits of the corpus scores, one after the other,
    cut to ``n_notes``."""
    pitches, starts, ends = [], [], []
    offset = 0.0
    while len(pitches) < n_notes:
        for _, _, notes in score_pieces():
            pitches += [n.pitch for n in notes]
            starts += [n.start + offset for n in notes]
            ends += [n.end + offset for n in notes]
            offset = max(ends) + 1.0
    args = [np.array(a[:n_notes]) for a in (pitches, starts, ends)]
    best = min(_timed(split_hands, *args) for _ in range(repeat))
    return best, n_notes


def _timed(fn, *args):
    t0 = time.perf_counter()
    fn(*args)
    return time.perf_counter() - t0


def _row(name, ok, n):
    return f"{name:<44}{n:>7}{ok / n:>10.1%}" if n else f"{name:<44}{n:>7}{'-':>10}"


if __name__ == "__main__":
    data = Path(sys.argv[1]) if len(sys.argv) > 1 else SHARED_DATA
    rows = per_piece(data)
    by_collection: dict = defaultdict(lambda: [0, 0])
    by_set: dict = defaultdict(lambda: [0, 0])
    print(f"{'piece':<44}{'notes':>7}{'same hand':>10}")
    for coll, name, ok, n in rows:
        mark = " (held out)" if held_out(coll, name) else ""
        if not coll.startswith("beringer"):
            print(_row(f"{coll}/{name}{mark}"[:44], ok, n))
        for key, table in ((coll, by_collection), ("held out" if mark else "tuning", by_set)):
            table[key][0] += ok
            table[key][1] += n
    print()
    for coll, (ok, n) in sorted(by_collection.items()):
        print(_row(coll, ok, n))
    print()
    for name, (ok, n) in sorted(by_set.items()):
        print(_row(name, ok, n))
    real = [(ok, n) for c, _, ok, n in rows if not c.startswith("studies")]
    print(_row("real pieces (shared files and scores)", sum(r[0] for r in real), sum(r[1] for r in real)))
    print(_row("all", sum(r[2] for r in rows), sum(r[3] for r in rows)))
    seconds, n = split_seconds()
    print(f"\nsplit of {n:,} notes of the corpus scores: {seconds:.3f} s")
