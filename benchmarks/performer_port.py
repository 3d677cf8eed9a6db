"""The comparator of bench_fingering.py: a small Python port of the Performer fingerer's
Viterbi search (Blake West, https://github.com/blakewest/performer, JavaScript), as
ported to Python by the piano_fingering package (Kanma, https://github.com/Kanma/piano_fingering,
MIT; ``piano_fingering/cost.py`` and ``fingering.py``). Issue 21 measures "a Python port
of the Performer Viterbi fingerer" against this planner; this file rewrites that port's
algorithm (its cost formulas, tables and search, pure Python, a cost table built once
for every two keys and fingers) so that the benchmark can time both in one run. Not part
of the package: only the benchmark uses it.
"""

import math
from itertools import combinations

LOW, HIGH = 21, 108  # the piano's MIDI range
MOVE_CUTOFF = 7.5
# Semitones between two fingers of the relaxed hand, by how many fingers apart ("3.5:
# either 3 or 4 about half the time").
_DISTANCE = {(a, b): (0, 2, 3.5, 5, 7)[abs(a - b)] for a in range(1, 6) for b in range(1, 6)}
_MOVE = dict(
    zip(range(1, 25), [0, 0.5, 1.8, 3, 5, 7, 8, 8.9, 9.7, 10.5, 11, 11.4, 11.8, 12.2, 12.5, 12.8, 13.1, 13.4, 13.7, 14])
)
_MOVE.update({21: 14.3, 22: 14.6, 23: 14.9, 24: 15.2})
_MOVE = {k: v + 4 for k, v in _MOVE.items()}  # a fixed cost of 4 per move
_BLACK = {1, 3, 6, 8, 10}
_DESC_THUMB = {2: 1, 3: 1, 4: 0.9, 5: 0.95}  # thumb to finger f
_ASC_THUMB = {2: 0.95, 3: 1, 4: 0.95, 5: 0.95}  # finger f to thumb
_STRETCH_ROWS = {
    1: (0.8, 1.15, 1.4, 1.45, 1.6),
    2: (1.15, 0.6, 0.9, 1.15, 1.3),
    3: (1.4, 0.9, 0.6, 0.9, 1.15),
    4: (1.45, 1.15, 0.9, 0.7, 0.7),
    5: (1.6, 1.3, 1.15, 0.8, 0.6),
}


def _black(n):
    return n % 12 in _BLACK


def _colour(n1, n2, f1, f2, fd):
    if not _black(n1) and _black(n2):
        if f2 in (1, 5) or fd == 0:
            return 4
    if _black(n1) and not _black(n2):
        if f1 in (1, 5):
            return 4
        if fd == 0:
            return -1  # a slide off a black key
    return 0


def _move(total, n1, n2, f1, f2, fd):
    total = math.ceil(total)
    if total > 24:
        return _MOVE[24] + (total - 24) / 5
    return _MOVE[total] + _colour(n1, n2, f1, f2, fd)


def _thumb_cross(x):
    coefs = (0.0002185873295, -0.008611946279, 0.1323250066, -1.002729677, 3.884106308, -6.723075747, 1.581196785)
    return sum(c * x ** (7 - i) for i, c in enumerate(coefs)) + 7.711241722


def _no_cross(x):
    coefs = (
        -0.0000006589793725,
        -0.000002336381414,
        0.00009925769823,
        0.0001763353131,
        -0.004660305277,
        -0.004290746384,
        0.06855725903,
        0.03719817227,
        0.4554696705,
        -0.08305450359,
    )
    return sum(c * x ** (10 - i) for i, c in enumerate(coefs)) + 0.3020594956


def _cost(n1, n2, f1, f2, right):
    """The port's cost of going from key n1 with finger f1 to key n2 with finger f2."""
    d, fd, step = abs(n2 - n1), _DISTANCE[f1, f2], n2 - n1
    # The port's cases, in its order; the left hand's mirror the right's, but not exactly
    # (where the step is 0, and its thumb-over case includes it).
    if right:
        over, under = (step >= 0 and f2 < f1 and f2 != 1) or (step < 0 and f2 > f1 and f1 != 1), step >= 0
        thumb_over = step < 0 and f1 == 1 and f2 != 1
    else:
        over, under = (step <= 0 and f2 < f1 and f2 != 1) or (step > 0 and f2 > f1 and f1 != 1), step <= 0
        thumb_over = step >= 0 and f1 == 1 and f2 != 1
    if (d > 0 and f1 == f2) or over:  # the same finger moves, or a finger crosses: the hand lifts
        return _move(d + fd, n1, n2, f1, f2, fd)
    if under and f2 < f1 and f2 == 1:  # the thumb passes under
        x = (d + fd) / _ASC_THUMB[f1]
        if x > 10:
            return _move(d + fd, n1, n2, f1, f2, fd)
        return _thumb_cross(x) + (8 if not _black(n1) and _black(n2) else 0)
    if thumb_over:  # a finger crosses over the thumb
        x = (d + fd) / _DESC_THUMB[f2]
        if x > 10:
            return _move(d + fd, n1, n2, f1, f2, fd)
        return _thumb_cross(x) + (8 if _black(n1) and not _black(n2) else 0)
    x = abs(d - fd) / _STRETCH_ROWS[f1][f2 - 1]
    if x > MOVE_CUTOFF:
        return _move(d - fd, n1, n2, f1, f2, fd)
    if x > 6.8:  # the port's polynomial turns down beyond 6.8
        return _no_cross(6.8) + (x - 6.8) * 3
    return _no_cross(x) + _colour(n1, n2, f1, f2, fd)


def cost_tables():
    """Every move of each hand, keyed (n1, n2, f1, f2), built once as the port does at import."""
    keys = range(LOW, HIGH + 1)
    return {
        right: {
            (n1, n2, f1, f2): _cost(n1, n2, f1, f2, right)
            for n1 in keys
            for n2 in keys
            for f1 in range(1, 6)
            for f2 in range(1, 6)
        }
        for right in (True, False)
    }


def fingering(chords, right, tables):
    """Fingers per chord (tuples of MIDI pitches, low to high) by the port's Viterbi
    search: a node per finger choice (the fingers in pitch order, reversed for the left
    hand), its cost the moves from every note of the previous node to every note of this
    one, plus the moves between neighbouring notes of this one."""
    table = tables[right]
    options = {n: sorted(c if right else c[::-1] for c in combinations(range(1, 6), n)) for n in range(1, 6)}
    prev = [((), (), 0.0, None)]  # (notes, fingers, score, back pointer)
    layers = []
    for notes in chords:
        layer = []
        for fingers in options[len(notes)]:
            own = sum(table[notes[i], notes[i + 1], fingers[i], fingers[i + 1]] for i in range(len(notes) - 1))
            best, back = math.inf, None
            for p in prev:
                total = p[2] + own
                for pn, pf in zip(p[0], p[1]):
                    for n, f in zip(notes, fingers):
                        total += table[pn, n, pf, f]
                if total < best:
                    best, back = total, p
            layer.append((notes, fingers, best, back))
        layers.append(layer)
        prev = layer
    node = min(prev, key=lambda n: n[2])
    out = []
    while node is not None and node[0]:
        out.append(node[1])
        node = node[3]
    return out[::-1]


def fingering_both(chords, tables):
    """Both hands of ``chords`` (score.Chord per hand "R", "L"), as the port fingers them."""
    return {hand: fingering([c.pitches for c in chords[hand]], hand == "R", tables) for hand in ("R", "L")}
