"""Figures of the fingering planner: speed against length, agreement with the Beringer &
Dunhill fingerings, and playability counters over every MIDI file of the shared data.

    .venv/bin/python benchmarks/bench_fingering.py [--speed-only] [--pieces FILE ...]

``--pieces``: more real pieces (MIDI or MusicXML, e.g. music21's corpus scores that
scripts/evaluate_performance.py calls REAL_SCORES), timed one after another as one more row.
"""

import argparse
import os
import time
from dataclasses import replace
from functools import partial
from statistics import median

import performer_port
from synthetic import SHARED_DATA, best_of

from piano_anim.assets import keyboard
from piano_anim.assets.finger_spans import finger_spans
from piano_anim.fingering import trellis
from piano_anim.fingering.evaluate import (
    CATEGORIES,
    HELD_OUT_ROOTS,
    KNOWN_DEFECTS,
    Playability,
    beringer_pieces,
    category_of,
    chords_of,
    defects_of,
    held_out,
    piece_match,
    playability,
    repeated_refingered,
    same_finger_in_legato,
)
from piano_anim.fingering.planner import plan_fingering
from piano_anim.fingering.solver import solve_dijkstra, solve_dp
from piano_anim.fingering.trellis import LIFT_AND_MOVE_S, build_trellis
from piano_anim.score import ImportOptions, load_performance

PIECE = SHARED_DATA / "midi" / "pianoplayer" / "mozart_sonfacile.mid"  # two hands, 1288 notes
# Real pieces, one after another (issue 21: real pieces are slower than the synthetic one).
CLASSICAL = [
    SHARED_DATA / "midi" / "pianoplayer" / name
    for name in ("bach_invention4.mid", "bach_prelude.mid", "mozart_sonfacile.mid", "pachelbel_canon.mid")
]


def long_piece(n_notes):
    """Mozart K545 played over and over until it has n_notes notes (two hands)."""
    base = load_performance(PIECE, ImportOptions()).notes
    length = max(n.end for n in base) + 1.0
    notes = []
    while len(notes) < n_notes:
        shift = length * (len(notes) // len(base))
        notes += [replace(n, start=n.start + shift, end=n.end + shift) for n in base]
    return notes[:n_notes]


def one_after_another(files, limit=None):
    """The notes of ``files`` played one after another, 2 s apart (the first ``limit``)."""
    notes: list = []
    for path in files:
        start = max((n.end for n in notes), default=-2.0) + 2.0
        notes += [replace(n, start=n.start + start, end=n.end + start) for n in load_performance(path).notes]
    return notes[:limit]


def speed():
    print("two-hand plan of N notes (both passes, idle fingers); one solve of the right hand")
    print("length (notes)  chords  plan (s)  us/note   DP solve (s)  networkx (s)")
    for n in (1250, 2500, 5000, 10000, 20000):
        chords = chords_of(long_piece(n))
        total, _ = best_of(partial(plan_fingering, chords))
        trellis = build_trellis(chords["R"], "R", finger_spans())
        dp, _ = best_of(partial(solve_dp, trellis))
        nx = ""
        if n <= 2500:  # the reference solver is slow; time it on short pieces only
            t0 = time.perf_counter()
            solve_dijkstra(trellis)
            nx = f"{time.perf_counter() - t0:.2f}"
        n_chords = sum(len(c) for c in chords.values())
        print(f"{n:14d}  {n_chords:6d}  {total:8.3f}  {1e6 * total / n:7.1f}   {dp:12.3f}  {nx:>12s}")


ROUNDS = 7  # interleaved rounds of the plan and the port, for the real pieces


def _timed(fn) -> tuple[float, float]:
    """(wall seconds, process seconds) of one call of ``fn``: on a shared machine the
    process time (CPU seconds of this process) varies less with the load."""
    wall, cpu = time.perf_counter(), time.process_time()
    fn()
    return time.perf_counter() - wall, time.process_time() - cpu


def real_speed(files=()):
    """Real pieces, each distinct (no piece repeated), against the Performer port on the
    same chords in the same run: ROUNDS rounds, each timing the plan and then the port,
    so that both see the same load (the port's cost table, built once as at its import,
    and the planner's tables of finger moves, made once a hand size, not counted). Best and median of each, in wall and process time,
    and the load average; plan / port per round, best and median."""
    pianobooster = sorted((SHARED_DATA / "midi" / "pianobooster").glob("*.mid"))
    pieces = {
        "classical + Piano Booster": one_after_another(CLASSICAL + pianobooster),
        "all shared MIDI, first 10,000 notes": one_after_another(sorted(SHARED_DATA.glob("**/*.mid")), 10_000),
    }
    if files:
        pieces[f"the {len(files)} pieces given"] = one_after_another(files)
    t0 = time.perf_counter()
    tables = performer_port.cost_tables()
    port_tables = time.perf_counter() - t0
    trellis._TABLES.clear()  # made again here, to be timed
    t0 = time.perf_counter()
    for hand in ("R", "L"):
        trellis._move_tables(hand, finger_spans())
    print(
        f"\nreal pieces: this planner and the Performer port, {ROUNDS} interleaved rounds"
        f" (made once, not counted: the port's cost table {port_tables:.2f} s, the planner's"
        f" tables of finger moves {time.perf_counter() - t0:.2f} s a hand size)"
    )
    print(
        f"  {'piece':36s} {'notes':>6s} {'time':>7s} {'plan (s) best / median':>23s} {'us/note':>8s}"
        f" {'port (s) best / median':>23s} {'plan / port best / median':>26s}  load"
    )
    for name, notes in pieces.items():
        chords = chords_of(notes)
        load = os.getloadavg()[0]
        plan, port = [], []
        for _ in range(ROUNDS):
            plan.append(_timed(partial(plan_fingering, chords)))
            port.append(_timed(partial(performer_port.fingering_both, chords, tables)))
        load = f"{load:.1f}-{os.getloadavg()[0]:.1f}"
        for column, kind in ((0, "wall"), (1, "process")):
            a, b = [t[column] for t in plan], [t[column] for t in port]
            ratio = [x / y for x, y in zip(a, b)]
            print(
                f"  {name:36s} {len(notes):6d} {kind:>7s} {min(a):13.3f} / {median(a):.3f}"
                f" {1e6 * min(a) / len(notes):8.1f} {min(b):13.3f} / {median(b):.3f}"
                f" {min(ratio):16.2f} / {median(ratio):.2f}  {load}"
            )


# Issue 21's aim on the Beringer book: every note as published, both hands (the floors
# the planner keeps are tests/test_fingering.py's BERINGER_FLOORS).
TARGET = 100.0


def match_rates():
    folder = SHARED_DATA / "beringer" / "fingering"
    pieces = beringer_pieces(folder)
    matches = {
        (piece, known): piece_match(paths, defects=defects_of(piece) if known else ())
        for piece, paths in pieces.items()
        for known in (False, True)
    }
    print("\nBeringer & Dunhill: notes with the published finger (best of the alternatives)")
    print(f"  tuned on the keys but {', '.join(sorted(HELD_OUT_ROOTS))}, held out (33 of 84 pieces)")
    for known, title in ((False, "every note"), (True, "without the known defects of the data")):
        print(f"  {title}:")
        print(f"  {'category':14s} hand  {'all':>21s}  {'tuned on':>21s}  {'held out':>21s}  (target {TARGET:.0f} %)")

        def rate(category, hand, part, known=known):
            hits = total = 0
            for piece in pieces:
                if category_of(piece) == category and part in ("all", "held" if held_out(piece) else "tuned"):
                    h, t = matches[piece, known][hand]
                    hits, total = hits + h, total + t
            return f"{hits:5d} / {total:5d} {100 * hits / max(total, 1):5.1f} %"

        for category in CATEGORIES:
            for hand in ("R", "L"):
                figures = "  ".join(rate(category, hand, part) for part in ("all", "tuned", "held"))
                print(f"  {category:14s} {hand}     {figures}")
        print("  pieces below 100 %:")
        for piece in pieces:
            for hand, (hits, total) in matches[piece, known].items():
                if hits < total:
                    print(f"    {piece:32s} {hand} {hits:3d} / {total:3d}{'  (held out)' if held_out(piece) else ''}")
    print("  the known defects of the data (evaluate.KNOWN_DEFECTS), left out of the second count:")
    for d in KNOWN_DEFECTS:
        span = "every note" if d.end == float("inf") else f"{d.start:g}-{d.end:g} s"
        print(f"    {d.piece} {d.hands} ({span}): {d.why}")


def counters():
    files = sorted(SHARED_DATA.glob("**/*.mid"))
    performances = [load_performance(path, ImportOptions()) for path in files]
    print(f"\nPlayability over {len(files)} MIDI files ({sum(len(p.notes) for p in performances)} notes)")
    print(f"  {'hand size':27s}" + "".join(f"{size:>6s}" for size in ("S", "M", "L")))
    totals, refingered, same_finger = [], [], []
    for size in ("S", "M", "L"):
        total = Playability()
        for path, performance in zip(files, performances):
            plan = plan_fingering(performance.chords, size)
            total += playability(plan, performance.notes)
            refingered += [(size, path.name, r) for r in repeated_refingered(plan)]
            same_finger += [(size, path.name, r) for r in same_finger_in_legato(plan)]
        totals.append(total)
    for name in vars(Playability()):
        print(f"  {name:27s}" + "".join(f"{getattr(t, name):6d}" for t in totals))
    # One finger on two different keys in a row, less than LIFT_AND_MOVE_S apart, not a
    # slide off a black key nor a leap of an octave or the hand's span (C_f grows with
    # haste, fingering.constants.REUSE_HASTE): each case left.
    print(f"\nSame finger on consecutive different notes in legato (onsets < {LIFT_AND_MOVE_S} s apart)")
    for size, name, r in same_finger:
        print(
            f"  {size} {name} {r.hand} {r.after.start:8.3f} s {keyboard.pitch_name(r.before.pitch)}"
            f" -> {keyboard.pitch_name(r.after.pitch)} finger {r.finger} ({r.gap:.3f} s)"
        )
    # Repeated chords and notes change fingers only where the hand has time (C_keep is
    # eased after a longer note or a rest, trellis.breath_ease): each case and its reason.
    print("\nRepeated chords and notes fingered differently (all after a longer note or a rest)")
    for size, name, r in refingered:
        a, b = r.before.chord, r.after.chord
        gap = b.start - a.start
        held = max(n.end for n in a.notes) - a.start
        rest = gap - held
        why = f"rest of {rest:.2f} s" if rest > 0.1 else f"note held {held:.2f} s"
        pitches = "+".join(keyboard.pitch_name(p) for p in b.pitches)
        print(
            f"  {size} {name} {r.hand} {b.start:8.3f} s {pitches:12s} {r.before.fingers} -> {r.after.fingers}"
            f"  after a {why} ({gap:.2f} s between onsets){'' if r.breath else '  NOT AFTER A BREATH'}"
        )


if __name__ == "__main__":
    parser = argparse.ArgumentParser()
    parser.add_argument("--speed-only", action="store_true")
    parser.add_argument("--pieces", nargs="+", default=[], metavar="FILE", help="more real pieces, one row")
    args = parser.parse_args()
    speed()
    real_speed(args.pieces)
    if not args.speed_only:
        match_rates()
        counters()
