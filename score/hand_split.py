"""Automatic left/right hand assignment for music that does not say which hand plays what.

A Viterbi search over onset groups: at each group (notes struck together, in pitch order)
the lowest k notes go to the left hand and the rest to the right. A choice costs

- the travel of each hand beyond the reach of its fingers from where it is (the nearer hand
  takes the note, a line stays in the hand that plays it); a hand's position follows the
  centres of its notes, weighted towards the last (a hand leaping between a bass note and
  a chord stays in between);
- the stretch of each hand beyond a five-finger position, counting the notes it still
  holds, and a large penalty when it would span more than a ninth or hold more than five
  notes (the other hand takes them instead);
- the free hand: each note a hand still holds makes each new note dearer for it (its
  fingers are busy; the other hand is free);
- a penalty when a hand's new notes lie beyond the other hand's position (crossing);
- the texture: where both hands played the group before, each note that passes from one
  hand to the other (one hand striking more notes than then, the other fewer) costs; a
  score's voices keep to their hands (two voices a hand each, a chord and its bass) while
  the music moves, and this follows them through the middle register, where either hand
  reaches as easily;
- a quick run (single notes close on one another: a trill, a fast figure) stays in the
  hand playing it: a price for each of its notes the other hand takes, free as it may be;
- a hand playing octaves: an octave right after the hand's last octave costs no stretch
  (a bass in octaves stays in the left hand), unless the octaves are quick (a scale or an
  arpeggio in octaves is the two hands' parallel lines);
- a weak pull of each hand towards its home register (left below, right above middle C);
- where a score tells the hands (``hints``, e.g. its staves), a price for each note put
  in the other hand.

Each state carries its own path's hand positions and held notes, so the costs see the
real context of that path; the best ``BEAM`` paths into each split are kept, since a
held note's price comes only later. What a split of a group costs apart from that
context (its notes' span, centre, home and hint costs) is worked out for every group at
once with prefix sums.
"""

import numpy as np

from ..assets.keyboard import OCTAVE
from .constants import (
    BEAM,
    BUSY_COST,
    CHORD_TOLERANCE,
    COMFORT_SPAN,
    COUNT_PENALTY,
    CROSS_PENALTY,
    FOLLOW,
    HINT_COST,
    HOME,
    HOME_PULL,
    MAX_NOTES_PER_HAND,
    MAX_SPAN,
    OCTAVE_HOLD,
    REACH,
    RUN_COST,
    RUN_GAP,
    SPAN_PENALTY,
    STRETCH_COST,
    TEXTURE_COST,
    TRAVEL_COST,
)

_NOWHERE = float("nan")  # the position of a hand that has not played yet


def _reach_cost(lo, hi, count):
    """Stretch, span and count costs of one hand holding ``count`` keys from lo to hi."""
    span = hi - lo
    cost = STRETCH_COST * (span - COMFORT_SPAN) if span > COMFORT_SPAN else 0.0
    if span > MAX_SPAN:
        cost += SPAN_PENALTY * (span - MAX_SPAN)
    if count > MAX_NOTES_PER_HAND:
        cost += COUNT_PENALTY * (count - MAX_NOTES_PER_HAND)
    return cost


def _hand_cost(lo, hi, count, centre, held, pos, octaves):
    """Cost of ``count`` new notes from lo to hi (centre ``centre``) for a hand last at
    ``pos`` that still holds ``held`` (lo, hi, count; count 0: nothing); ``octaves``: these
    notes are an octave, held long enough to be a hand's next after its last octave."""
    if held[2]:
        cost = _reach_cost(min(lo, held[0]), max(hi, held[1]), count + held[2]) + BUSY_COST * held[2] * count
    elif octaves:
        cost = 0.0
    else:
        cost = _reach_cost(lo, hi, count)
    if pos == pos:  # not _NOWHERE
        travel = abs(centre - pos) - REACH
        if travel > 0:
            cost += TRAVEL_COST * travel
    return cost


def _groups(pitches, starts, tolerance):
    """The notes' order (by onset group, then pitch) and where each onset group begins in
    it: a group is the notes struck within ``tolerance`` of its first."""
    order = np.argsort(starts, kind="stable")
    s = starts[order]
    firsts = [0]
    for i in range(1, len(s)):
        if s[i] - s[firsts[-1]] > tolerance:
            firsts.append(i)
    group = np.zeros(len(s), dtype=int)
    group[firsts[1:]] = 1
    group = np.cumsum(group)
    order = order[np.lexsort((pitches[order], group))]
    return order, firsts + [len(s)]


def split_hands(pitches, starts, ends, tolerance=CHORD_TOLERANCE, hints=None) -> np.ndarray:
    """Hand ('L' or 'R') for every note, given arrays of pitch, start and end seconds;
    onsets within ``tolerance`` are struck together.

    ``hints`` (optional): what a score tells, a hand per note ('L', 'R', or '' where it
    does not say; a MusicXML reader passes each note's staff); a note goes against its
    hint only where that saves more than ``HINT_COST`` (a hand cannot reach it)."""
    pitches = np.asarray(pitches, dtype=int)
    starts = np.asarray(starts, dtype=float)
    ends = np.asarray(ends, dtype=float)
    n = len(pitches)
    hands = np.empty(n, dtype="<U1")
    if n == 0:
        return hands
    order, bounds = _groups(pitches, starts, tolerance)
    p_sorted = pitches[order]
    hint = np.asarray(hints, dtype=object)[order] if hints is not None else np.full(n, "", dtype=object)

    def prefix(values):
        return np.concatenate(([0.0], np.cumsum(values))).tolist()

    # Prefix sums over the sorted notes: a split's sums are two look-ups.
    pitch_sum = prefix(p_sorted)
    home_l = prefix(HOME_PULL * np.abs(p_sorted - HOME["L"]))
    home_r = prefix(HOME_PULL * np.abs(p_sorted - HOME["R"]))
    against_l = prefix(HINT_COST * (hint == "R"))  # a note hinted right, played left
    against_r = prefix(HINT_COST * (hint == "L"))
    p = p_sorted.tolist()
    e = ends[order].tolist()
    t_of = starts[order].tolist()

    # A state: (cost, left position, right position, left held, right held, notes the left
    # and the right hand struck in the group before, the hand of a quick run: 1 left, 0
    # right, -1 none, whether the left and the right hand's last notes were an octave),
    # held a tuple of (pitch, end). Only the current layer keeps states; the trace keeps
    # (back, k).
    no_keys: tuple[tuple[int, float], ...] = ()
    current = [(0.0, _NOWHERE, _NOWHERE, no_keys, no_keys, 0, 0, -1, False, False)]
    trace: list[list[tuple[int, int]]] = []
    for a, b in zip(bounds[:-1], bounds[1:]):
        t = t_of[a]
        m = b - a
        quick = m == 1 and a > 0 and t - t_of[a - 1] <= RUN_GAP  # a single note close on the last
        held_long = min(e[a:b]) - t >= OCTAVE_HOLD  # the group's notes, if octaves, are no quick run
        contexts: list[list[tuple[tuple[tuple[int, float], ...], tuple[int, int, int]]]] = []
        for _, _, _, held_l, held_r, *_ in current:
            still = []
            for held in (held_l, held_r):
                kept = tuple(x for x in held if x[1] > t + 1e-9)
                keys = [x[0] for x in kept]
                still.append((kept, (min(keys), max(keys), len(keys)) if keys else (0, 0, 0)))
            contexts.append(still)
        layer = []
        steps = []
        for k in range(m + 1):
            # The split's own figures: left a..a+k, right a+k..b.
            base = against_l[a + k] - against_l[a] + against_r[b] - against_r[a + k]
            base += home_l[a + k] - home_l[a] + home_r[b] - home_r[a + k]
            centre_l = (pitch_sum[a + k] - pitch_sum[a]) / k if k else _NOWHERE
            centre_r = (pitch_sum[b] - pitch_sum[a + k]) / (m - k) if k < m else _NOWHERE
            octave_k_l = k == 2 and p[a + 1] - p[a] == OCTAVE  # the left hand's notes an octave
            octave_k_r = m - k == 2 and p[b - 1] - p[b - 2] == OCTAVE
            again_l, again_r = octave_k_l and held_long, octave_k_r and held_long
            options = []
            for back, (cost, pos_l, pos_r, _, _, last_l, last_r, run, octave_l, octave_r) in enumerate(current):
                (_, held_at_l), (_, held_at_r) = contexts[back]
                cost += base
                if k:
                    c = _hand_cost(p[a], p[a + k - 1], k, centre_l, held_at_l, pos_l, again_l and octave_l)
                    right_at = centre_r if k < m else pos_r
                    if right_at == right_at and p[a + k - 1] > right_at:  # crossing over
                        c += CROSS_PENALTY * (p[a + k - 1] - right_at)
                    cost += c
                if k < m:
                    c = _hand_cost(p[a + k], p[b - 1], m - k, centre_r, held_at_r, pos_r, again_r and octave_r)
                    left_at = centre_l if k else pos_l
                    if left_at == left_at and p[a + k] < left_at:
                        c += CROSS_PENALTY * (left_at - p[a + k])
                    cost += c
                more_l, more_r = k - last_l, m - k - last_r
                if quick and run != k and run >= 0:  # a run goes on in the hand playing it
                    cost += RUN_COST
                if last_l and last_r and more_l * more_r < 0:  # notes pass from one hand to the other
                    cost += TEXTURE_COST * min(abs(more_l), abs(more_r))
                options.append((cost, back))
            options.sort(key=lambda o: o[0])  # stable: the first of equal costs
            for cost, back in options[:BEAM]:
                _, pos_l, pos_r, *_ = current[back]
                (kept_l, _), (kept_r, _) = contexts[back]
                if k:
                    pos_l = centre_l if pos_l != pos_l else FOLLOW * centre_l + (1 - FOLLOW) * pos_l
                    kept_l += tuple(zip(p[a : a + k], e[a : a + k]))
                if k < m:
                    pos_r = centre_r if pos_r != pos_r else FOLLOW * centre_r + (1 - FOLLOW) * pos_r
                    kept_r += tuple(zip(p[a + k : b], e[a + k : b]))
                last_l, last_r, _, octave_l, octave_r = current[back][5:]
                run = k if quick and last_l + last_r == 1 and last_l == k else -1
                if k:
                    octave_l = octave_k_l
                if k < m:
                    octave_r = octave_k_r
                layer.append((cost, pos_l, pos_r, kept_l, kept_r, k, m - k, run, octave_l, octave_r))
                steps.append((back, k))
        trace.append(steps)
        current = layer

    index = int(np.argmin([s[0] for s in current]))
    for a, b, steps in zip(reversed(bounds[:-1]), reversed(bounds[1:]), reversed(trace)):
        back, k = steps[index]
        hands[order[a : a + k]] = "L"
        hands[order[a + k : b]] = "R"
        index = back
    return hands


def split_agreement(notes) -> int:
    """How many of these hand-assigned notes the automatic split puts in the same hand."""
    hands = split_hands([n.pitch for n in notes], [n.start for n in notes], [n.end for n in notes])
    return int(sum(h == n.hand for h, n in zip(hands, notes)))
