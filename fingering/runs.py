"""Costs over whole runs of single notes (scales, arpeggios, broken chords), which a
trellis of neighbouring chords cannot see: how a run is anchored on the keyboard, and
that it repeats one pattern each octave."""

from dataclasses import replace
from functools import cache

import numpy as np

from ..assets import keyboard
from ..assets.finger_spans import WHITE_KEYS_PER_SEMITONE
from ..assets.keyboard import OCTAVE
from .constants import (
    ANCHOR,
    BLACK_KEY_CORNER,
    CHORD_FIGURE_PASSAGE,
    CHORD_SHAPE,
    FIFTH_ON_BLACK,
    OCTAVE_FIGURE_SHAPE,
    RUN_BREAK_RATIO,
    SAME_KEY_OTHER_FINGER,
    SCALE_GROUP,
    THUMB_ON_BLACK,
    WEAK_FINGER,
)
from .trellis import Trellis, hand_units

MAJOR_SCALE = np.array([0, 2, 4, 5, 7, 9, 11])
_MAJOR_KEYS = [frozenset(((MAJOR_SCALE + t) % OCTAVE).tolist()) for t in range(OCTAVE)]  # pitch classes per tonic
_BLACK = keyboard.is_black(np.arange(128))


def _black(pitch) -> bool:
    return bool(_BLACK[pitch])


def runs(trellis: Trellis) -> list[np.ndarray]:
    """Layer indices of the runs: single notes in an even flow, ending at a chord or
    where the next onset comes much later than the last ones did (a held note, a rest)."""
    single = trellis.sizes == 1
    ioi = np.diff(trellis.onsets)
    ends = ~single | np.append(~single[1:], True)  # a run ends after this layer
    ends[1:-1] |= ioi[1:] > RUN_BREAK_RATIO * ioi[:-1]
    last = np.flatnonzero(ends)
    first = np.concatenate([[0], last[:-1] + 1]).astype(int)
    # a chord ends the run before it and its own: every run is single notes or one chord
    keep = single[first]
    return [np.arange(a, b + 1) for a, b in zip(first[keep].tolist(), last[keep].tolist())]


_SINGLE_FINGERS = np.arange(1, 6)  # the finger of each node of a single note (runs are single notes)


def _pitches(trellis: Trellis, run: np.ndarray) -> np.ndarray:
    return trellis.pitches[run, 0]  # a single note's


def _one_after_another(trellis: Trellis, lines: list[np.ndarray]):
    """The layers of the runs ``lines`` one after another: (layers, the run of each, where
    each run begins among them, the runs' lengths, the pitches, and whether each note is
    one of its run's ends or a turning point)."""
    at = np.concatenate(lines)
    count = np.array([len(r) for r in lines])
    begin = np.concatenate([[0], np.cumsum(count)[:-1]])
    pitches = _pitches(trellis, at)
    steps = np.diff(pitches)
    outer = np.zeros(len(at), bool)
    outer[1:-1] = steps[:-1] * steps[1:] < 0
    outer[begin] = outer[begin + count - 1] = True
    return at, np.repeat(np.arange(len(lines)), count), begin, count, pitches, outer


_MAJOR_MASKS = [sum(1 << pc for pc in key) for key in _MAJOR_KEYS]


@cache
def _key(pcs: int) -> int | None:
    """The one major key whose pitch classes hold all of ``pcs`` (a mask, bit per pitch
    class), or None: a scale passage's key (it is fingered as that scale)."""
    keys = [t for t in range(OCTAVE) if pcs & ~_MAJOR_MASKS[t] == 0]
    return keys[0] if len(keys) == 1 else None


@cache
def _anchor(start: int, pcs: int, hand: str) -> int | None:
    """Pitch class the thumb returns to in a run: ``start``, the tonic of a scale
    passage, else the pitch class the run starts from (an arpeggio is fingered from the
    chord note it starts on); if that is a black key, the first white key of the figure
    (``pcs``, a mask) after it in the hand's direction (A-flat major: C; the inversion of
    E7 from G-sharp up: B). None if the figure has no white key."""
    if not _black(start):
        return start
    step = 1 if hand == "R" else -1
    for k in range(1, OCTAVE):
        pc = (start + step * k) % OCTAVE
        if pcs >> pc & 1 and not _black(pc):
            return pc
    return None


@cache
def scale_groups(tonic: int, hand: str) -> np.ndarray | None:
    """Finger of each pitch class (0 = not in the scale) in the textbook fingering of a
    major scale, for either hand. Every octave is a group of three fingers (1 2 3) and
    one of four (1 2 3 4), each begun by the thumb in the hand's direction (upwards for
    the right hand, downwards for the left), and the thumb plays white keys only. Of the
    groupings that allow:

    - on a white tonic the thumb takes the tonic, with the group of three starting there
      (right hand C D E | F G A B, left hand C B A | G F E D), or the group of four if
      the other thumb would land on a black key (right hand F G A B-flat | C D E, left
      hand B A# G# F# | E D# C#);
    - on a black tonic the group of four ends on a black key, the ring finger's
      (right hand: 4 on B-flat in every flat key, left hand E-flat in B-flat major).

    None if no grouping fits (not the case for any major key).
    """
    # Degrees from the tonic on, in the hand's direction.
    order = MAJOR_SCALE if hand == "R" else np.roll(MAJOR_SCALE[::-1], 1)
    pcs = (order + tonic) % OCTAVE
    group_fingers = np.array([1, 2, 3, 1, 2, 3, 4])  # from the start of the group of three
    fits = []
    for start in range(7):  # degree where the group of three starts
        degrees = (start + np.arange(7)) % 7
        if _black(pcs[degrees[0]]) or _black(pcs[degrees[3]]):
            continue  # a thumb on a black key
        fingers = np.zeros(OCTAVE, int)
        fingers[pcs[degrees]] = group_fingers
        fits.append((start, fingers, bool(_black(pcs[degrees[6]]))))
    if not _black(tonic):
        for start, fingers, _ in fits:
            if start == 0:
                return fingers
        for start, fingers, _ in fits:
            if start == 4:  # the group of four starts on the tonic
                return fingers
        return None
    ring_on_black = [fingers for _, fingers, black in fits if black]
    return ring_on_black[0] if len(ring_on_black) == 1 else None


def _scale_fingers(groups, pitches, outer, hand) -> np.ndarray:
    """Finger per note of a scale passage (0 = free): the scale's groups, except where
    the passage starts, turns or ends. There the hand takes the key with the finger next
    to its neighbour's, without a thumb passage (the left hand starts C major upwards
    with the little finger, B major with the ring finger, the right hand ends it on top
    with the little finger), unless no finger is left on that side."""
    # (the rules below read and set single notes: on lists, numpy's scalars are slow)
    want = groups[pitches % OCTAVE].tolist()
    towards = np.sign(np.diff(hand_units(pitches, hand)))  # +1 away from the thumb
    towards_little, keys = towards.tolist(), pitches.tolist()
    # No thumb passage for the last note before a turn or the end if the fingers can go
    # on, the little finger staying off black keys (E-flat major at the top, right hand:
    # D 2 E-flat 3 F 4 G 5, not F 1 G 2; F-sharp major at the bottom, left hand: C# 3 B 1
    # A# 2).
    for i in (np.flatnonzero(outer[2:]) + 2).tolist():
        if towards_little[i - 2] > 0 and towards_little[i - 1] > 0 and want[i - 1] == 1:
            last = want[i - 2] + 2
            if last < 5 or (last == 5 and not _black(keys[i])):
                want[i - 1] = want[i - 2] + 1
    # A turn just after a finger crossed over the thumb: the fingers count down to the
    # index at the turn and back (left hand, F major at the top: F 1 G 3 A 2 G 3 F 1).
    for i in (np.flatnonzero(outer[1:-1]) + 1).tolist():
        j = i - 1
        while j > 0 and want[j] != 1 and towards_little[j - 1] < 0:
            j -= 1
        k = i - j
        if want[i] != 1 and want[j] == 1 and 1 <= k <= 3 and all(t < 0 for t in towards_little[j:i]):
            want[j + 1 : i + 1] = range(k + 1, 1, -1)
            for m in range(1, k):
                if i + m < len(keys) and keys[i + m] == keys[i - m]:
                    want[i + m] = want[i - m]
    want = np.array(want)
    # The first note leads into the second; a turn or the last note follows the one before.
    lead = np.zeros(len(pitches), int)
    lead[0] = want[1] - towards[0]
    lead[1:] = want[:-1] + towards
    lead = np.where((lead >= 1) & (lead <= 5), lead, 0)
    fingers = np.where(outer, lead, want)
    if hand == "R":
        _black_ends(fingers, want, pitches)
    return fingers


def _black_ends(fingers, want, pitches) -> None:
    """A right-hand scale passage that begins on black keys takes the index on the first
    and counts up to the thumb on the first white key (E-flat major: E-flat 2 F 1, A-flat
    major: A-flat 2 B-flat 3 C 1, not the scale's 3 and 3 4), and ends on black keys the
    same way back (... F 1 E-flat 2; ... C 1 B-flat 3 A-flat 2), as the right hand begins
    an arpeggio on a black key (runs._black_lead_in). In place, on ``fingers``."""
    black = _BLACK[pitches]
    n = len(pitches)
    j = int(np.argmin(black))  # the first white key (0 if there is none)
    if 0 < j <= 3 and not black[j] and want[j] == 1 and (np.diff(pitches[: j + 1]) > 0).all():
        fingers[:j] = np.arange(2, 2 + j)
    k = n - 1 - int(np.argmin(black[::-1]))  # the last white key
    if 0 < n - 1 - k <= 3 and not black[k] and want[k] == 1 and (np.diff(pitches[k:]) < 0).all():
        fingers[k + 1 :] = np.arange(n - k, 1, -1)


def run_costs(trellis: Trellis, lines: list[np.ndarray]) -> Trellis:
    """Node costs of the rules for runs that travel further than an octave one way
    (a broken chord turns within the hand's reach and keeps its chord shape instead):

    - a scale passage in one major key takes the fingering of that scale, whichever
      note it starts from (see scale_groups and _scale_fingers);
    - in other runs the thumb comes back to the run's anchor key (see _anchor) in every
      octave; the little finger may take it where the run starts, ends or turns;
    - in a scale passage the ring finger, the weakest, plays once an octave
      (Parncutt et al. 1997, rule 5, applied to runs of steps).

    A scale passage is one whose median step is at most a tone. The runs' figures are
    found for all runs at once; only scale passages in a key go one by one.
    """
    node = trellis.node.copy()
    lines = [r for r in lines if len(r) >= 3]
    if not lines:
        return trellis
    at, run, begin, count, pitches, outer = _one_after_another(trellis, lines)
    steps = np.diff(pitches)
    # The travel one way: the largest step between ends and turns.
    turns = np.flatnonzero(outer)
    travel = np.zeros(len(lines), int)
    same_run = run[turns[1:]] == run[turns[:-1]]
    np.maximum.at(travel, run[turns[1:]][same_run], np.abs(np.diff(pitches[turns]))[same_run])
    # The median step (the steps of each run sorted, as np.median on each).
    within = np.flatnonzero(run[1:] == run[:-1])  # steps inside a run, in run order
    size = np.abs(steps[within])[np.lexsort((np.abs(steps[within]), run[within]))]
    first_step = begin - np.arange(len(lines))  # each run's first step in ``size``
    half = (count - 1) // 2
    odd = (count - 1) % 2 == 1
    middle = size[first_step + half]
    below = size[first_step + np.maximum(half - 1, 0)]
    stepwise = np.where(odd, middle, (below + middle) / 2) <= 2
    pcs = np.bitwise_or.reduceat(1 << (pitches % OCTAVE), begin)
    far = travel > OCTAVE
    weak = (far & stepwise)[run]
    node[at[weak], :5] += WEAK_FINGER * (_SINGLE_FINGERS == 4)
    written = trellis.written[at, 0]
    anchors = np.full(len(lines), -1)
    for r in np.flatnonzero(far).tolist():
        key = _key(int(pcs[r])) if stepwise[r] else None
        groups = None if key is None else scale_groups(key, trellis.hand)
        if groups is not None:
            i, j = begin[r], begin[r] + count[r]
            want = _scale_fingers(groups, pitches[i:j], outer[i:j], trellis.hand)
            if not ((written[i:j] > 0) & (want > 0) & (written[i:j] != want)).any():
                node[lines[r], :5] += SCALE_GROUP * ((want[:, None] > 0) & (_SINGLE_FINGERS != want[:, None]))
            continue
        start = int(pitches[begin[r]] % OCTAVE) if key is None else key
        anchor = _anchor(start, int(pcs[r]), trellis.hand)
        if anchor is not None:  # all black keys: the black-key rules place the thumb
            anchors[r] = anchor
    # In the other runs, the thumb on the anchor key (or the little finger at a turn or
    # an end), unless a written finger there says otherwise.
    same = pitches % OCTAVE == anchors[run]
    f = _SINGLE_FINGERS
    off = (f != 1) & ~(outer[same][:, None] & (f == 5))  # (notes, 5)
    w = written[same]
    against = off[np.arange(len(w)), np.maximum(w - 1, 0)] & (w > 0)
    kept = ~np.bincount(run[same][against], minlength=len(lines)).astype(bool)[run[same]]
    node[at[same][kept], :5] += ANCHOR * off[kept]
    return replace(trellis, node=node)


def _ways(run, pitches, outer) -> tuple[np.ndarray, np.ndarray]:
    """Of runs one after another (_one_after_another's ``run``, ``pitches`` and
    ``outer``), per note whether it ends an arpeggio's way from the end or turn before it
    in its run, and whether it begins one to the next: more than an octave, over five
    notes or more, beyond one hand position (a broken chord of four notes is not one)."""
    corners = np.flatnonzero(outer)
    idx = np.arange(len(pitches))
    k = np.searchsorted(corners, idx)  # a corner's own place among them
    before = corners[np.maximum(k - 1, 0)]
    after = corners[np.minimum(np.where(outer, k + 1, k), len(corners) - 1)]
    back = (run[before] == run) & (np.abs(pitches - pitches[before]) > OCTAVE) & (idx - before >= 4)
    on = (run[after] == run) & (np.abs(pitches[after] - pitches) > OCTAVE) & (after - idx >= 4)
    return back, on


def _black_lead_in(hand, begin, count, pitches, far_from, far_to, thumb) -> np.ndarray:
    """Of runs one after another (_one_after_another's ``begin``, ``count``,
    ``pitches``), the notes a right-hand arpeggio (``far_to`` its first note: _ways)
    rising from a black key plays before its first white key,
    reached by a leap, where the first plan puts the thumb there (``thumb``, per note):
    the first with the index (2), the others with the finger their spans give (-1); and
    the same way back, from a falling arpeggio's last white key to its end on a black key
    (``far_from`` that end), the last with the index; 0 for every other note."""
    lead = np.zeros(len(pitches), int)
    if hand != "R":
        return lead
    black = _BLACK[pitches]
    ends_black = black[begin] | black[begin + count - 1]  # only those runs have such notes
    for i, n in zip(begin[ends_black].tolist(), count[ends_black].tolist()):
        j = i
        while j < i + n and black[j]:
            j += 1
        if i < j < i + n and far_to[i] and thumb[j] and pitches[i + 1] > pitches[i] and pitches[j] - pitches[j - 1] > 2:
            lead[i:j] = -1
            lead[i] = 2
        end = k = i + n - 1
        while k >= i and black[k]:
            k -= 1
        if i <= k < end and far_from[end] and thumb[k] and pitches[k] - pitches[k + 1] > 2:
            lead[k + 1 : end + 1] = -1
            lead[end] = 2
    return lead


def _far_corners(same_before, same_after, pitches, outer, units, back, on) -> np.ndarray:
    """Of runs one after another (``same_before``, ``same_after``: whether a note's run
    goes on before and after it; _one_after_another's ``pitches`` and ``outer``;
    ``units``: hand units; ``back``, ``on``: _ways), the ends and turns on the
    side of their neighbours in the run that ``units`` grow to, an arpeggio's: at the
    end of its way from the corner before (the first note: of the way after), reached by
    a leap. A broken chord turns within its hand shape, the little finger on a black key
    as in its block chord."""
    far = np.where(same_after, np.append(units[1:], 0.0), -np.inf) < units  # beyond the next note
    far &= np.where(same_before, np.append(0.0, units[:-1]), -np.inf) < units  # ... and the one before
    far &= same_before | same_after
    # reached by a leap: a scale turns with the fingers it has left
    leap = np.abs(np.where(same_before, np.diff(pitches, prepend=0), np.append(np.diff(pitches), 0))) > 2
    return outer & far & leap & np.where(same_before, back, on)


def keep_fingers_in_runs(trellis: Trellis, lines: list[np.ndarray], path) -> Trellis:
    """Node costs that favour, within each run, the finger a first plan (``path``) gave
    most often to the same pitch class: a run is learnt as one pattern that repeats at
    the octave, the same key taking the same finger every time. The pattern is what the
    run's inner notes take; its ends and turns, where the hand starts, turns or stops,
    count only for keys the inner notes do not have. On a black key they weigh
    BLACK_KEY_CORNER: an arpeggio's corners on the little finger's side keep the pattern
    and its turns on the thumb's side take the index (_far_corners), a note between that
    index and a thumb the finger its interval to the index gives, and a right-hand
    arpeggio begins and ends on black keys with the index, the thumb on the white key
    next to them (_black_lead_in)."""
    node = trellis.node.copy()
    if not lines:
        return trellis
    first = trellis.fingers[np.arange(len(path)), path, 0]
    at, run, begin, count, pitches, outer = _one_after_another(trellis, lines)
    pcs = pitches % OCTAVE
    inner = ~outer
    # Per note, how often its run gives each finger to its pitch class (the inner notes
    # outweigh), counted by one bincount (whole numbers as floats: exact).
    cell = (run * OCTAVE + pcs) * 6 + first[at]
    counts = np.bincount(cell, np.where(inner, len(at) + 1, 1), len(lines) * OCTAVE * 6).reshape(-1, 6)[cell // 6]
    usual = counts.argmax(axis=1)  # ties: the lowest finger, as np.bincount's argmax
    back, on = _ways(run, pitches, outer)
    lead = _black_lead_in(trellis.hand, begin, count, pitches, back, on, first[at] == 1)
    usual = np.where(lead > 0, lead, usual)
    # An arpeggio's corner on a black key on the little finger's side keeps the pattern's
    # finger (D7 from G, top: ... A 3 C-sharp 4 A 3, not C-sharp 5 on the black key);
    # where it turns on the thumb's side, the index takes the black key (B7, left hand,
    # top: ... A-sharp 3 C-sharp 2 A-sharp 3, not the thumb on C-sharp).
    units = hand_units(pitches, trellis.hand)
    same_before = np.append(False, run[1:] == run[:-1])
    same_after = np.append(run[:-1] == run[1:], False)
    turn = _far_corners(same_before, same_after, pitches, outer, units, back, on) & _BLACK[pitches]
    turn &= counts.sum(axis=1) >= len(at)  # the inner notes have the key
    inside = same_before & same_after
    thumb_turn = _far_corners(same_before, same_after, pitches, outer, -units, back, on) & _BLACK[pitches]
    thumb_turn &= inside & (lead == 0)
    usual = np.where(thumb_turn, 2, usual)
    # ... and a note between the thumb and that index takes the middle finger for a third
    # or less to it, the ring finger for a fourth (B7: E 1 F-sharp 3 A-sharp 2; A-flat
    # major: C 1 E-flat 4 A-flat 2), as RING_BY_LITTLE by the little finger.
    by_index = np.zeros(len(at), bool)
    turns = np.flatnonzero(thumb_turn)
    for side in (-1, 1):  # the way up to the turn and the way down from it
        t = turns[(turns + 2 * side >= 0) & (turns + 2 * side < len(at))]
        t = t[(same_before if side < 0 else same_after)[t + side] & (first[at][t + 2 * side] == 1)]
        by_index[t + side] = True
        usual[t + side] = np.where(np.abs(pitches[t] - pitches[t + side]) > 4, 4, 3)
    off = (_SINGLE_FINGERS != usual[:, None]) & (lead >= 0)[:, None]
    weight = np.where(turn | thumb_turn | by_index | (lead > 0), BLACK_KEY_CORNER, SAME_KEY_OTHER_FINGER)
    node[at, :5] += weight[:, None] * off
    return replace(trellis, node=node)


def chord_figure_costs(trellis: Trellis, lines: list[np.ndarray]) -> Trellis:
    """Edge costs of a thumb passage (or a finger over it) within a chord figure: a run's
    notes going one way, at most five within an octave, as in a broken chord, are taken
    by one hand shape (B major, right hand, D-sharp F-sharp B D-sharp: 1 2 4 5 with the
    thumb on the black key, not 2 3 1 4). Added into ``trellis.edge`` in place (a copy of
    the edges of a long piece costs more than the rest)."""
    lines = [r for r in lines if len(r) >= 3]
    if not lines:
        return trellis
    layers, run, _, _, pitches, outer = _one_after_another(trellis, lines)
    # Each way of a run: from an end or a turn to the next.
    turns = np.flatnonzero(outer)
    start, end = turns[:-1], turns[1:]
    figure = (run[start] == run[end]) & (end - start >= 2) & (end - start <= 4)
    figure &= np.abs(pitches[end] - pitches[start]) <= OCTAVE
    start, end = start[figure], end[figure]
    if not len(start):
        return trellis
    steps = end - start
    # the transitions out of each figure's notes but its last
    out_of = np.repeat(start, steps) + np.arange(steps.sum()) - np.repeat(np.cumsum(steps) - steps, steps)
    at = layers[out_of]
    # A triad's shape is the five-finger position's; over an octave (C E G C) the
    # stretches of the fingers by the little finger decide as much (RING_BY_LITTLE).
    weight = np.repeat(np.where(steps == 2, CHORD_SHAPE, CHORD_SHAPE * OCTAVE_FIGURE_SHAPE), steps)
    before, after = _pitches(trellis, at), _pitches(trellis, at + 1)
    towards_little = np.sign(hand_units(after, trellis.hand) - hand_units(before, trellis.hand))
    finger = np.arange(1, 6)
    order = finger[None, :] - finger[:, None]  # later finger minus earlier, per (earlier, later)
    crossed = order[None] * towards_little[:, None, None] < 0
    # ... in the five-finger position, as trellis.node_costs places a chord
    apart = np.abs(after - before) * WHITE_KEYS_PER_SEMITONE
    shape = np.abs(apart[:, None, None] - np.abs(order)[None])
    edge = trellis.edge  # in place: the planner's trellises own their edges (planner._solve)
    edge[at, :5, :5] += CHORD_FIGURE_PASSAGE * crossed + weight[:, None, None] * np.where(crossed, 0.0, shape)
    # ... with the thumb or the little finger on a black key as freely as in a chord of
    # three notes (trellis.node_costs)
    notes = np.unique(np.concatenate([at, layers[end]]))
    black = notes[_BLACK[_pitches(trellis, notes)]]
    node = trellis.node.copy()
    node[black, 0] -= THUMB_ON_BLACK
    node[black, 4] -= FIFTH_ON_BLACK
    return replace(trellis, edge=edge, node=node)
