"""Fingering of a whole performance: hand overflow, the trellis per hand, the shortest
path, and the idle fingers' positions."""

import bisect
import gc
from contextlib import contextmanager
from dataclasses import replace
from operator import attrgetter

import numpy as np

from ..assets import keyboard
from ..assets.finger_spans import FingerSpans, finger_spans
from ..assets.hand_size import hand_size
from ..score.constants import CHORD_TOLERANCE
from ..score.model import HANDS, Chord, Notice, Performance
from . import model, written
from .constants import HOLD_MARGIN_S, ROLL_DELAY, UNPLAYABLE
from .free_fingers import place_free_fingers
from .model import FingeringPlan, HandPlan, Reassignment, fingered_chords
from .runs import chord_figure_costs, keep_fingers_in_runs, run_costs, runs
from .solver import solve_dijkstra, solve_dp_all
from .trellis import (
    COMBOS,
    MAX_CHOICES,
    MOVE_FINGER_OVER,
    MOVE_JUMP,
    MOVE_SUBSTITUTION,
    MOVE_THUMB_UNDER,
    MOVE_UNPLAYABLE,
    Trellis,
    build_trellises,
    chord_times,
    one_hand_shape,
    playable,
    playable_each,
)


def _other(hand):
    return "L" if hand == "R" else "R"


def _take_over_slot(chords: list[Chord], starts: list[float], chord: Chord, tolerance: float):
    """Where the other hand (its ``chords`` and their ``starts``) can take notes of
    ``chord``: (index of its chord struck at the same time, within the chord
    ``tolerance``, or None, index to insert a new chord), or None if that hand is busy."""
    i = bisect.bisect_left(starts, chord.start - tolerance)
    if i < len(chords) and abs(starts[i] - chord.start) <= tolerance:
        return i, i
    # Busy if a key it struck before is still held down.
    if any(n.end > chord.start + HOLD_MARGIN_S for c in chords[max(i - 3, 0) : i] for n in c.notes):
        return None
    return None, i


def _rolled(chords: list[Chord], idx: int, spans: FingerSpans):
    """``chords[idx]`` as a roll: (lower part, upper part struck later, (written, played)
    notes of the upper part), or None where no split gives two playable parts."""
    chord, hand = chords[idx], chords[idx].hand
    notes = chord.notes  # pitch order: the roll goes up
    k = next((k for k in range(len(notes) - 1, 0, -1) if one_hand_shape((notes[:k], notes[k:]), hand, spans)), None)
    if k is None:
        return None
    upper = notes[k:]
    room = chords[idx + 1].start - chord.start if idx + 1 < len(chords) else np.inf
    delay = min(ROLL_DELAY, room / 2, min(n.duration for n in upper) / 2)
    played = tuple(replace(n, start=n.start + delay) for n in upper)
    return (Chord(hand, notes[:k], chord.roll), Chord(hand, played, continues=True), tuple(zip(upper, played)))


def resolve_overflow(chords: dict, spans: FingerSpans, chord_tolerance: float):
    """Chords a hand cannot play (more than five notes, or beyond its reach) give their
    notes nearest the other hand to that hand when it is free (joining its chord struck
    within ``chord_tolerance``); else a chord beyond reach is rolled (its upper notes
    struck a little later, see constants.ROLL_DELAY) and more than five notes leave the
    extra ones out.

    Returns (chords per hand, reassignments).
    """
    hands = {h: list(chords.get(h, ())) for h in HANDS}
    reassigned: list[Reassignment] = []
    for hand in HANDS:
        other = _other(hand)
        fits = playable_each([c.notes for c in hands[hand]], hand, spans)
        rolls = []
        starts: list[float] = []  # of the other hand's chords, once needed, kept as they change
        for idx in np.flatnonzero(~fits):
            chord = hands[hand][idx]
            starts = starts or chord_times(hands[other])[0].tolist()
            notes = chord.notes if hand == "R" else chord.notes[::-1]  # nearest the other first
            reason = f"{len(notes)} notes" if len(notes) > 5 else "span beyond the hand's reach"
            slot = _take_over_slot(hands[other], starts, chord, chord_tolerance)
            for k in range(1, len(notes) if slot else 1):
                give, keep = notes[:k], notes[k:]
                merge, insert = slot
                there = hands[other][merge] if merge is not None else Chord(other, (), chord.roll)
                moved = tuple(replace(n, hand=other) for n in give)
                if not (playable(keep, hand, spans) and playable(there.notes + moved, other, spans)):
                    continue
                new = replace(there, notes=tuple(sorted(there.notes + moved, key=lambda n: n.pitch)))
                if merge is not None:
                    hands[other][merge] = new
                    starts[merge] = new.start
                else:
                    hands[other].insert(insert, new)
                    starts.insert(insert, new.start)
                reassigned += [Reassignment(n, "moved", reason, other, m) for n, m in zip(give, moved)]
                break
            else:
                rolled = _rolled(hands[hand], idx, spans) if len(notes) <= 5 else None
                if rolled is not None:
                    hands[hand][idx], upper, pairs = rolled
                    rolls.append((idx + 1, upper))
                    reassigned += [Reassignment(n, "rolled", reason, played=p) for n, p in pairs]
                    continue
                k = next(k for k in range(1, len(notes)) if playable(notes[k:], hand, spans))
                give, keep = notes[:k], notes[k:]
                reassigned += [Reassignment(n, "left_out", reason) for n in give]
            hands[hand][idx] = Chord(hand, tuple(sorted(keep, key=lambda n: n.pitch)), chord.roll)
        for idx, upper in reversed(rolls):
            hands[hand].insert(idx, upper)
    return {h: tuple(c) for h, c in hands.items()}, tuple(reassigned)


def _notice(r: Reassignment) -> Notice:
    if r.action == "rolled" and r.played is not None:
        what = f"rolled, struck {r.played.start - r.note.start:.3f} s after the chord's lower notes"
    else:
        what = f"moved to the {r.new_hand} hand" if r.action == "moved" else "left out"
    return Notice(
        r.action, f"{r.note.hand} {keyboard.pitch_name(r.note.pitch)} at {r.note.start:.3f} s: {what} ({r.reason})"
    )


_FLAG_BITS = (
    (model.THUMB_UNDER, MOVE_THUMB_UNDER),
    (model.FINGER_OVER, MOVE_FINGER_OVER),
    (model.JUMP, MOVE_JUMP),
    (model.SUBSTITUTION, MOVE_SUBSTITUTION),
)
_RELEASED_BIT, _UNPLAYABLE_BIT = 32, 64  # beside the MOVE_* bits but MOVE_UNPLAYABLE
_RELEASED, _CHORD = attrgetter("released"), attrgetter("chord")


def _flags(trellis: Trellis, path) -> list[frozenset]:
    """Per layer of ``path``, its flags: of the move into it (Trellis.moves), held keys
    let go, a span beyond reach."""
    L = len(path)
    released = np.fromiter(map(_RELEASED, trellis.layers), bool, L)
    unplayable = trellis.node[np.arange(L), path] >= UNPLAYABLE
    into = np.zeros(L, np.uint8)
    into[1:] = trellis.moves[trellis.move_of, path[:-1], path[1:]]
    unplayable |= (into & MOVE_UNPLAYABLE) > 0
    # One number per combination of flags, one frozenset per number.
    code = (
        (into & (MOVE_UNPLAYABLE - 1)) | np.where(released, _RELEASED_BIT, 0) | np.where(unplayable, _UNPLAYABLE_BIT, 0)
    )
    sets = {}
    for c in np.unique(code).tolist():
        names = [flag for flag, bit in _FLAG_BITS if c & bit]
        names += [model.RELEASED] * bool(c & _RELEASED_BIT) + [model.UNPLAYABLE_SPAN] * bool(c & _UNPLAYABLE_BIT)
        sets[c] = frozenset(names)
    return list(map(sets.__getitem__, code.tolist()))


def _dijkstra_all(trellises):
    """solve_dijkstra of each trellis (the reference solver, one by one)."""
    return [solve_dijkstra(t) for t in trellises]


# Each solves several trellises (one per hand) at once: (path, total cost) per trellis.
SOLVERS = {"dp": solve_dp_all, "dijkstra": _dijkstra_all}


def _solve(trellises: list[Trellis], solver: str) -> list[tuple[Trellis, np.ndarray]]:
    """Each trellis with the run costs, a first shortest path, the same-key preference it
    implies for each run, and the final path (the hands solved together). The run costs
    add into the edges in place (runs.chord_figure_costs): a trellis with written fingers
    gets a copy, as plan_hands may constrain its base again and solve it anew."""
    trellises = [replace(t, edge=t.edge.copy()) if t.written.any() else t for t in trellises]
    lines = [runs(t) for t in trellises]
    trellises = [chord_figure_costs(run_costs(t, r), r) for t, r in zip(trellises, lines)]
    paths = [p for p, _ in SOLVERS[solver](trellises)]
    trellises = [keep_fingers_in_runs(t, r, p) for t, r, p in zip(trellises, lines, paths)]
    paths = [p for p, _ in SOLVERS[solver](trellises)]
    return list(zip(trellises, paths))


# Per hand, the fingers of a chord's notes in pitch order for node c of a layer of n notes
# (no held ones), keyed n * MAX_CHOICES + c.
_PLAYED = {
    hand: {
        n * MAX_CHOICES + c: tuple(combo if hand == "R" else combo[::-1])
        for n in range(1, 6)
        for c, combo in enumerate(COMBOS[n].tolist())
    }
    for hand in HANDS
}


def _hand_plan(trellis: Trellis, path: np.ndarray, spans: FingerSpans) -> HandPlan:
    """The fingered chords of ``path``, with the idle fingers placed."""
    hand = trellis.hand
    layers = np.arange(len(path))
    pos = trellis.layer_state["pos"][trellis.kind, path]
    sign = 1.0 if hand == "R" else -1.0
    tips_x = sign * place_free_fingers(pos, spans) * keyboard.WHITE_KEY_WIDTH
    incoming = np.concatenate([[0.0], trellis.edge[layers[:-1], path[:-1], path[1:]]])
    cost = trellis.node[layers, path] + incoming
    # A layer without held notes is its chord, in hand order; the others are looked up.
    by_node = _PLAYED[hand]
    played = [by_node[key] for key in (trellis.sizes * MAX_CHOICES + path).tolist()]
    held: list[tuple] = [()] * len(path)
    for i in np.flatnonzero(trellis.held.any(axis=1)).tolist():
        layer = trellis.layers[i]
        finger = {id(n): f for n, f in zip(layer.notes, trellis.fingers[i, path[i]].tolist())}
        played[i] = tuple(finger[id(n)] for n in layer.chord.notes)
        held[i] = tuple((n, finger[id(n)]) for n, h in zip(layer.notes, layer.held) if h)
    chords = fingered_chords(
        list(map(_CHORD, trellis.layers)),
        played,
        list(zip(*tips_x.T.tolist())),  # five floats a chord (zip makes the tuples faster than map(tuple))
        cost.tolist(),
        _flags(trellis, path),
        held,
    )
    return HandPlan(hand, chords)


def plan_hands(
    chords: dict, spans: FingerSpans, solver="dp", free: frozenset[int] = frozenset()
) -> tuple[dict[str, HandPlan], tuple[Notice, ...]]:
    """Both hands (``chords`` per hand): each trellis restricted to the written fingers
    (but those of the notes whose id is in ``free``), its shortest path (see _solve),
    then the idle fingers; and a Notice per written finger dropped (written.constrain,
    written.unreachable), the right hand's first."""
    played = [h for h in HANDS if chords[h]]
    bases = dict(zip(played, build_trellises([(chords[h], h) for h in played], spans)))
    dropped = {h: set(free) for h in played}
    told: dict[str, tuple[Notice, ...]] = {}
    constrained = []
    for h in played:
        trellis, told[h] = written.constrain(bases[h], dropped[h])
        constrained.append(trellis)
    solved = dict(zip(played, _solve(constrained, solver)))
    plans, notices = {h: HandPlan(h, ()) for h in HANDS}, ()
    for h in played:
        base, (trellis, path) = bases[h], solved[h]
        before = len(free)  # fingers dropped when the trellis was last constrained
        while late := written.unreachable(trellis, path):
            told[h] += written.drop_layers(base, late, dropped[h])
            if len(dropped[h]) == before:  # the same trellis and path again: nothing more to drop
                break
            before = len(dropped[h])
            trellis, more = written.constrain(base, dropped[h])
            told[h] += more
            [(trellis, path)] = _solve([trellis], solver)
        plans[h] = _hand_plan(trellis, path, spans)
        notices += told[h]
    return plans, notices


@contextmanager
def _no_collection():
    """Python's cyclic garbage collector paused (as it was after): a plan makes tens of
    thousands of tuples and objects but no cycles, and each of the collector's passes over
    every live object (Blender's, the caller's) then comes for nothing."""
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()


def plan_fingering(chords: dict, size="M", solver="dp", chord_tolerance: float = CHORD_TOLERANCE) -> FingeringPlan:
    """Fingering of both hands from chord events per hand ("R", "L"), grouped with
    ``chord_tolerance`` (s; notes taken over by the other hand join its chord within it)."""
    with _no_collection():
        return _plan(chords, size, solver, chord_tolerance)


def _plan(chords: dict, size, solver, chord_tolerance: float) -> FingeringPlan:
    size = hand_size(size)
    spans = finger_spans(size)
    chords, reassigned = resolve_overflow(chords, spans, chord_tolerance)
    # A finger written for one hand means nothing to the other.
    moved = [r.played for r in reassigned if r.action == "moved" and r.played is not None and r.played.finger]
    notices = [_notice(r) for r in reassigned]
    notices += [written.moved_notice(n) for n in moved]
    hands, told = plan_hands(chords, spans, solver, frozenset(map(id, moved)))
    return FingeringPlan(hands, size.span_cm, reassigned, tuple(notices) + told)


def plan_performance(performance: Performance, size="M", solver="dp") -> FingeringPlan:
    """Fingering of ``performance``, with the chord tolerance its chords were grouped with."""
    return plan_fingering(performance.chords, size, solver, performance.chord_tolerance)
