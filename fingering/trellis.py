"""The trellis of one hand (paper section 3.1): one layer per chord event, one node per
finger choice, node costs by eq. 1 and edge costs by eq. 2, all as numpy arrays.

Positions are in "hand units": white-key widths along the keyboard, mirrored for the
left hand (u = x / white key width for the right hand, -x / width for the left), so
that for both hands the fingers 1..5 lie in increasing u and one set of rules serves
both. A layer's notes are sorted by u; a node assigns them increasing fingers, which is
the pitch order of the brief (right thumb lowest, left hand mirrored).

Notes still held down from earlier chords join the later layers as held notes, so one
finger cannot play two keys at once and a held key keeps its finger (edges that change
it cost a substitution). A key struck again in the next chord keeps its finger too
(edges that change it cost C_keep, KEEP_FINGER_COST), so repeated notes and chords keep
their fingering. A finger that strikes another key while the note it played still sounds
cuts that note short (C_cut, cut_short_costs), so a free finger takes the new key where
the hand could hold both.
"""

from dataclasses import dataclass
from functools import partial
from itertools import chain, combinations, repeat
from operator import attrgetter
from typing import Any, NamedTuple

import numpy as np

from ..assets import keyboard
from ..assets.finger_spans import (
    FINGER_REPOSITION_S,
    RELAXED_FINGER_OFFSET,
    WHITE_KEYS_PER_SEMITONE,
    FingerSpans,
)
from ..assets.keyboard import OCTAVE
from ..score.model import Chord, Note
from .constants import (
    BREATH_RATIO,
    CHORD_SHAPE,
    CROSS_COST,
    CROSS_PER_FINGER,
    CROSS_SAME_LEVEL,
    CROSS_WIDER,
    CUT_SHORT_COST,
    FIFTH_ON_BLACK,
    FINGER_LEAVES_S,
    HOLD_ALLOWANCE_S,
    HOLD_MARGIN_S,
    JUMP_COST,
    KEEP_FINGER_COST,
    LIFT_AND_MOVE_S,
    REUSE_COST,
    REUSE_HASTE,
    RING_BY_LITTLE,
    STRETCH_WITHIN_SEMITONES,
    SUBSTITUTION_COST,
    THUMB_ON_BLACK,
    THUMB_ON_BLACK_BESIDE_WHITE,
    THUMB_PASSAGE_SHAPE,
    TRANSITION_SPAN_WEIGHT,
    TRAVEL_PER_KEY,
    UNPLAYABLE,
)
from .free_fingers import finger_set
from .pair_cost import beyond_reach, pair_cost

MAX_CHOICES = 10  # C(5, 2) = C(5, 3): the widest layer
COMBOS = {n: np.array(list(combinations(range(1, 6), n))) for n in range(1, 6)}
# Per finger and chord size n, the note each combination gives that finger (n: none)
_SLOT_OF = {
    f: {n: np.where((c == f).any(axis=1), (c == f).argmax(axis=1), n) for n, c in COMBOS.items()} for f in (1, 5)
}


class Layer(NamedTuple):  # a tuple: one is made per chord, and a dataclass takes five times as long
    chord: Chord
    notes: tuple[Note, ...]  # the chord's notes and the held ones, sorted by hand units u
    held: tuple[bool, ...]  # per note: held from an earlier chord (not struck here)
    onset: float
    released: bool  # notes still sounding were let go early: more than the hand can hold

    @property
    def continues(self) -> bool:  # the upper part of a rolled chord (Chord.continues)
        return self.chord.continues


_new_layer = partial(tuple.__new__, Layer)  # a Layer from a tuple of its fields, without Python calls


@dataclass(frozen=True)
class Trellis:
    hand: str
    layers: tuple[Layer, ...]
    fingers: np.ndarray  # (L, M, 5) finger of each note slot, 0 = padding
    valid: np.ndarray  # (L, M) a real finger choice
    node: np.ndarray  # (L, M) eq. 1 plus key-colour costs, inf where not valid
    edge: np.ndarray  # (L-1, M, M) eq. 2, inf where either end is not valid
    layer_state: dict  # per-finger arrays of the nodes of each distinct layer, see _finger_state
    kind: np.ndarray  # (L,) each layer's distinct layer in layer_state
    onsets: np.ndarray  # (L,) the layers' onsets
    sizes: np.ndarray  # (L,) notes per layer
    written: np.ndarray  # (L, 5) written finger of each note slot (Note.finger), 0 = none
    moves: np.ndarray  # (T, M, M) MOVE_* bits of each distinct transition
    move_of: np.ndarray  # (L-1,) the distinct transition of each
    pitches: np.ndarray  # (L, 5) the layers' notes' pitches in layer order, -1 past them
    held: np.ndarray  # (L, 5) and whether each is held from an earlier chord

    @property
    def state(self) -> dict:
        """The per-finger arrays (L, M, 5) of every layer's nodes (_finger_state)."""
        return {key: np.take(v, self.kind, axis=0) for key, v in self.layer_state.items()}


# Bits of Trellis.moves, of transition_costs' components.
MOVE_THUMB_UNDER, MOVE_FINGER_OVER, MOVE_JUMP, MOVE_SUBSTITUTION, MOVE_UNPLAYABLE = 1, 2, 4, 8, 16

_UNITS = keyboard.key_centre_x(np.arange(128)) / keyboard.WHITE_KEY_WIDTH
_BLACK = keyboard.is_black(np.arange(128))
_PITCH, _FINGER, _START, _END = attrgetter("pitch"), attrgetter("finger"), attrgetter("start"), attrgetter("end")
_NOTES, _CONTINUES = attrgetter("notes"), attrgetter("continues")


def hand_units(pitches, hand) -> np.ndarray:
    return (1.0 if hand == "R" else -1.0) * _UNITS[np.asarray(pitches)]


def in_hand_order(notes, hand) -> list[Note]:
    """Notes from the thumb's side to the little finger's (key centres rise with pitch)."""
    return sorted(notes, key=lambda n: n.pitch, reverse=hand == "L")


def node_costs(u: np.ndarray, black: np.ndarray, spans: FingerSpans, pitches=None) -> np.ndarray:
    """Pose costs (G, C(5, n)) of G chords of n notes each, given as (G, n) arrays (hand
    units ``u``, black keys, and the MIDI ``pitches`` for the chord's shape; without them
    the shape is judged by the key centres)."""
    combos = COMBOS[u.shape[1]]
    gaps = np.diff(u, axis=1)[:, None, :]
    # The chord's steps in Parncutt's semitones (7/12 of a white key each: the key centres
    # of black keys would make F A-flat C a cramped third and a wide one).
    steps = gaps if pitches is None else np.abs(np.diff(pitches, axis=1))[:, None, :] * WHITE_KEYS_PER_SEMITONE
    cost = pair_cost(combos[:, :-1], combos[:, 1:], gaps, spans).sum(axis=2)
    # Within the relaxed ranges, the five-finger position: a finger a scale step each.
    cost += CHORD_SHAPE * np.abs(steps - spans.scale * np.diff(combos, axis=1)).sum(axis=2)
    # Eq. 1 sums the cost over neighbouring fingers, but what a hand can hold at all
    # holds for every two fingers of the chord: the practical maximum (1-5 on a tenth is
    # out of reach even when 1-2 and 2-5 are not) and the rig's minimum.
    for i, j in combinations(range(u.shape[1]), 2):
        a, b = combos[:, i], combos[:, j]
        d = u[:, None, j] - u[:, None, i]
        out = d < spans.min_rig[a, b] - 1e-9
        if j > i + 1:  # neighbours' maximum is in pair_cost already
            out |= beyond_reach(a, b, d, spans)
        cost += UNPLAYABLE * out
    # The short fingers on black keys (Parncutt's rules 9 and 11, for lines), save in a
    # chord of three notes or more, fingered by its shape (B-flat major: 1 3 5 with the
    # thumb on B-flat, B minor with the little finger on F-sharp), and in one that has
    # another black key: that pushes the hand in anyway (C-sharp A-sharp, a sixth: 1 5).
    alone = black & (black.sum(axis=1, keepdims=True) - black == 0) & (black.shape[1] < 3)
    alone = np.concatenate([alone, np.zeros((len(alone), 1), bool)], axis=1)  # and a note none plays
    cost += THUMB_ON_BLACK * alone[:, _SLOT_OF[1][u.shape[1]]]
    cost += FIFTH_ON_BLACK * alone[:, _SLOT_OF[5][u.shape[1]]]
    return cost


def playable_each(note_sets, hand, spans: FingerSpans) -> np.ndarray:
    """Per set of notes: can one hand hold them at once (at most 5, within reach)?"""
    sizes = np.fromiter(map(len, note_sets), int, len(note_sets))
    ok = sizes <= 1
    for n in range(2, 6):
        idx = np.flatnonzero(sizes == n)
        if not len(idx):
            continue
        # in_hand_order's pitches: sorted, from the thumb's side
        chords = map(note_sets.__getitem__, idx.tolist())
        pitches = np.sort(np.reshape(list(map(_PITCH, chain.from_iterable(chords))), (-1, n)))
        if hand == "L":
            pitches = pitches[:, ::-1]
        one, kind = _first_of_each(pitches)  # each distinct chord once
        pitches = pitches[one]
        costs = node_costs(hand_units(pitches, hand), _BLACK[pitches], spans, pitches)
        ok[idx] = (costs.min(axis=1) < UNPLAYABLE)[kind]
    return ok


def playable(notes, hand, spans: FingerSpans) -> bool:
    return bool(playable_each([tuple(notes)], hand, spans)[0])


class _ChordNotes(NamedTuple):
    """The notes of chords, chord after chord, each chord's in pitch order, read once."""

    sizes: np.ndarray  # notes per chord
    notes: list[Note]
    starts: np.ndarray  # per note
    ends: np.ndarray


def _chord_notes(chords) -> _ChordNotes:
    by_chord = list(map(_NOTES, chords))
    notes = list(chain.from_iterable(by_chord))  # (map and attrgetter: no Python frame a note)
    return _ChordNotes(
        np.fromiter(map(len, by_chord), int, len(chords)),
        notes,
        np.fromiter(map(_START, notes), float, len(notes)),
        np.fromiter(map(_END, notes), float, len(notes)),
    )


def chord_times(chords, notes: _ChordNotes | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Chord.start and the last of its notes' ends, of all ``chords`` at once (a min()
    per chord is a Python frame per note); ``notes``: their _chord_notes, if read."""
    if not chords:
        return np.zeros(0), np.zeros(0)
    notes = notes or _chord_notes(chords)
    first = np.cumsum(notes.sizes) - notes.sizes
    return np.minimum.reduceat(notes.starts, first), np.maximum.reduceat(notes.ends, first)


def build_layers(
    chords: tuple[Chord, ...], hand: str, spans: FingerSpans, notes: _ChordNotes
) -> tuple[tuple[Layer, ...], list[int]]:
    """The layers of ``chords`` (their _chord_notes ``notes``), and the indices of those
    that hold notes of earlier chords."""
    onsets, last = chord_times(chords, notes)
    # A layer is its chord (in hand order, nothing held) unless a note of the last layer
    # sounds on into it (or the last one holds notes of earlier ones): made all at once,
    # then the others one by one, from the first on.
    own = [c.notes for c in chords] if hand == "R" else [c.notes[::-1] for c in chords]
    layers = list(map(_new_layer, zip(chords, own, [(False,) * len(n) for n in own], onsets.tolist(), repeat(False))))
    limits = (onsets + HOLD_MARGIN_S).tolist()
    sounds_on = np.flatnonzero(last[:-1] > onsets[1:] + HOLD_MARGIN_S) + 1
    fits = _fits_held(chords, own, limits, sounds_on.tolist(), hand, spans)
    done = 0  # the layers before it are made
    holding = []
    for i in sounds_on.tolist():
        if i < done:
            continue
        carried = True
        while carried and i < len(chords):  # the layer after one that holds notes too
            chord, limit = chords[i], limits[i]
            struck = {n.pitch for n in chord.notes}
            sounding = [n for n in layers[i - 1].notes if n.end > limit and n.pitch not in struck]
            if chord.continues:
                held = _still_held(sounding, chord.notes, hand, spans)
            elif sounding:
                both = tuple(sorted(n.pitch for n in sounding + list(chord.notes)))
                if both not in fits:  # the same notes held under the same chord come back often
                    fits[both] = playable(sounding + list(chord.notes), hand, spans)
                held = sounding if fits[both] else []
            else:
                held = []
            if held:
                both = tuple(in_hand_order(held + list(chord.notes), hand))
                held_ids = {id(n) for n in held}
                flags = tuple(id(n) in held_ids for n in both)
                holding.append(i)
            else:  # the chord's notes are in pitch order already
                both, flags = own[i], (False,) * len(own[i])
            layers[i] = _new_layer((chord, both, flags, layers[i].onset, len(held) < len(sounding)))
            carried = bool(held)
            i += 1
        done = i
    return tuple(layers), holding


def _fits_held(chords, own, limits, sounds_on, hand, spans: FingerSpans) -> dict[tuple[int, ...], bool]:
    """For build_layers, whether the hand holds the notes that sound on into each chord
    of ``sounds_on`` (indices) with the chord, for each distinct set of keys (sorted
    pitches): all at once, for the notes the last chord's own layer (``own``) would hold;
    build_layers asks playable of the others as it meets them."""
    sets: dict[tuple[int, ...], list[Note]] = {}
    for i in sounds_on:
        chord, limit = chords[i], limits[i]
        if chord.continues:
            continue
        struck = {n.pitch for n in chord.notes}
        sounding = [n for n in own[i - 1] if n.end > limit and n.pitch not in struck]
        if sounding:
            sets.setdefault(tuple(sorted(n.pitch for n in sounding + list(chord.notes))), sounding + list(chord.notes))
    return dict(zip(sets, playable_each(list(sets.values()), hand, spans).tolist()))


def one_hand_shape(parts, hand, spans: FingerSpans) -> bool:
    """Does one order of the fingers over all the notes of ``parts`` (sequences of
    notes, which may share notes; at most five in all) span each part? So a rolled
    chord is played: one hand shape, no finger striking twice."""
    everything = in_hand_order({id(n): n for part in parts for n in part}.values(), hand)
    if len(everything) > 5:
        return False
    slot = {id(n): i for i, n in enumerate(everything)}
    combos = COMBOS[len(everything)]
    fits = np.ones(len(combos), bool)
    for part in parts:
        cols = sorted({slot[id(n)] for n in part})
        if len(cols) < 2:
            continue
        pitches = np.array([[everything[c].pitch for c in cols]])
        cost = node_costs(hand_units(pitches, hand), _BLACK[pitches], spans, pitches)[0]  # per COMBOS[len(cols)]
        # each order of all the notes gives this part one of its own orders
        choice = (combos[:, None, cols] == COMBOS[len(cols)][None]).all(axis=2).argmax(axis=1)
        fits &= cost[choice] < UNPLAYABLE
    return bool(fits.any())


def _still_held(sounding, notes, hand, spans: FingerSpans) -> list[Note]:
    """Of the notes ``sounding`` (a rolled chord's lower part), those the hand holds on
    while it strikes ``notes`` (the upper part): nearest those first, as many as one
    hand shape spans with the lower part as it was struck."""
    held: list[Note] = []
    for n in sorted(sounding, key=lambda h: min(abs(h.pitch - m.pitch) for m in notes)):
        if one_hand_shape((sounding, held + [n] + list(notes)), hand, spans):
            held.append(n)
    return held


def _layer_notes(
    layers, holding: list[int], notes: _ChordNotes, hand: str
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Per layer: its number of notes (L,), their pitches (L, 5), held flags (L, 5),
    written fingers (L, 5) and ends (L, 5), in the layer's note order, padded with -1,
    False, 0 and -inf: the chords' ``notes`` (_chord_notes) in hand order, but for the
    layers in ``holding`` (build_layers), which hold earlier notes too."""
    L, n = len(layers), len(notes.notes)
    sizes = notes.sizes.copy()
    order = np.arange(n)
    if hand == "L":  # each chord's notes from the top
        first = np.cumsum(sizes) - sizes
        order = np.repeat(2 * first + sizes - 1, sizes) - order
    pitch, held = np.full((L, 5), -1), np.zeros((L, 5), bool)
    written, ends = np.zeros((L, 5), int), np.full((L, 5), -np.inf)
    filled = np.arange(5) < sizes[:, None]
    pitch[filled] = np.fromiter(map(_PITCH, notes.notes), int, n)[order]
    written[filled] = np.fromiter(map(_FINGER, notes.notes), int, n)[order]
    ends[filled] = notes.ends[order]
    if holding:
        by_layer = [layers[i].notes for i in holding]
        sizes[holding] = list(map(len, by_layer))
        filled = np.arange(5) < sizes[holding, None]
        more = list(chain.from_iterable(by_layer))
        for out, pad, values in (
            (pitch, -1, np.fromiter(map(_PITCH, more), int, len(more))),
            (
                held,
                False,
                np.fromiter(chain.from_iterable(layers[i].held for i in holding), bool, len(more)),
            ),
            (written, 0, np.fromiter(map(_FINGER, more), int, len(more))),
            (ends, -np.inf, np.fromiter(map(_END, more), float, len(more))),
        ):
            rows = np.full((len(holding), 5), pad, out.dtype)
            rows[filled] = values
            out[holding] = rows
    return sizes, pitch, held, written, ends


def _finger_state(sizes, pitches, held_notes, shape, hand):
    """Per node and finger 1..5 (index 0..4): key position, pitch, held, and the position
    of every fingertip with the idle ones relaxed around the playing ones (from the
    layers' _layer_notes)."""
    L, M = shape
    pos = np.full((L, M, 5), np.nan)
    pitch = np.full((L, M, 5), -1)
    held = np.zeros((L, M, 5), bool)
    for n in range(1, 6):
        idx = np.flatnonzero(sizes == n)
        if not len(idx):
            continue
        m = len(COMBOS[n])
        p = pitches[idx, :n]
        u = hand_units(p, hand)  # (G, n)
        h = held_notes[idx, :n]
        slot = COMBOS[n] - 1  # (m, n) finger index of each note
        rows = idx[:, None, None]
        cols = np.arange(m)[None, :, None]
        pos[rows, cols, slot[None]] = u[:, None, :]
        pitch[rows, cols, slot[None]] = p[:, None, :]
        held[rows, cols, slot[None]] = h[:, None, :]
    # The hand's place: where the relaxed hand would put the thumb, from the fingers down.
    playing = ~np.isnan(pos)
    with np.errstate(invalid="ignore"):  # padding nodes have no playing finger
        # (np.nansum's sum, without its copies)
        anchor = np.where(playing, pos - RELAXED_FINGER_OFFSET, 0.0).sum(axis=2) / playing.sum(axis=2)
    tips = np.where(np.isnan(pos), anchor[..., None] + RELAXED_FINGER_OFFSET, pos)
    black = _BLACK[pitch] & (pitch >= 0)
    return {"pos": pos, "pitch": pitch, "held": held, "tips": tips, "black": black}


def _count(flags: np.ndarray) -> np.ndarray:
    """flags.sum(axis=-1) over the five fingers: numpy reduces so short an axis ten times
    slower than it adds five slices."""
    return flags[..., 0].astype(int) + flags[..., 1] + flags[..., 2] + flags[..., 3] + flags[..., 4]


def _total(x: np.ndarray) -> np.ndarray:
    """x.sum(axis=-1) over the five fingers, as _count, added in the same order (from the
    thumb on, as numpy adds so short an axis)."""
    return (((x[..., 0] + x[..., 1]) + x[..., 2]) + x[..., 3]) + x[..., 4]


def _any(flags: np.ndarray) -> np.ndarray:
    """flags.any(axis=-1) over the five fingers, as _count."""
    return flags[..., 0] | flags[..., 1] | flags[..., 2] | flags[..., 3] | flags[..., 4]


def _thumb_black_by_white_step(thumb_black, thumb_pitch, other_pitch, other_black):
    """Where the thumb is on a black key a step (at most a tone) from a white key the
    other chord plays: the line makes the hand reach in for nothing. In a broken chord
    the neighbours are leaps and the hand keeps its chord shape. Shapes broadcast to
    (T, m, k) for the thumb and (T, m, k, 5) for the other chord."""
    white = (other_pitch >= 0) & ~other_black
    step = np.abs(other_pitch - thumb_pitch[..., None]) <= 2
    return (thumb_black & _any(white & step)).astype(float)


def _crossing_cost(p_black, n_black, a, b, interval):
    """C_c of finger a (prev, on a black key where ``p_black``) and finger b (next, on
    one where ``n_black``), one of them the thumb, passing; ``interval``: semitones
    between their keys."""
    finger = a if b == 0 else b  # 0-based: 1 index, 2 middle, 3 ring
    # The thumb passes most easily from or to a long finger on a black key, which
    # leaves it room under the hand (Parncutt et al. 1997, rule 12); on one level, or
    # with the thumb on the black key, it costs more.
    finger_on_black = p_black if finger == a else n_black
    thumb_on_black = n_black if finger == a else p_black
    level = np.where(finger_on_black & ~thumb_on_black, 0.0, CROSS_SAME_LEVEL)
    # It also passes most easily across a semitone (E-F, B-C), which key centres, a
    # white key apart either way, do not show.
    base = CROSS_COST + CROSS_PER_FINGER * (finger - 1)
    return np.minimum(base + level + CROSS_WIDER * (interval > 1), JUMP_COST)


def _hurry_exempt(p_pitch, n_pitch, p_black, n_black, p_pos, n_pos, spans: FingerSpans):
    """A finger going from key ``p_pitch`` (black ``p_black``, hand units ``p_pos``) to
    ``n_pitch`` may do so in a hurry (see LIFT_AND_MOVE_S): it slides off a black key to
    the white key a semitone away, or it leaps an octave or more, or further than the
    relaxed hand spans from thumb to little finger: the hand moves anyway (octave leaps
    5-5 or 1-1 in the bass, and for any hand size). Broadcasting arrays; pitch -1 (and
    position NaN) where a finger does not play."""
    interval = np.abs(n_pitch - p_pitch)
    slide = p_black & ~n_black & (interval == 1)
    with np.errstate(invalid="ignore"):  # NaN where a finger does not play
        leap = np.abs(n_pos - p_pos) > spans.max_rel[1, 5]
    octave = (p_pitch >= 0) & (n_pitch >= 0) & (interval >= OCTAVE)
    return slide | leap | octave


def reuse_exempt_pitches(before: int, after: int, hand: str, spans: FingerSpans) -> bool:
    """_hurry_exempt for one finger going from key ``before`` to key ``after``."""
    return bool(
        _hurry_exempt(
            np.int64(before),
            np.int64(after),
            _BLACK[before],
            _BLACK[after],
            hand_units(before, hand),
            hand_units(after, hand),
            spans,
        )
    )


def _off_chord_shape(ring, interval, black):
    """Where the ring finger (``ring``, else the middle finger) is not the one a broken
    chord puts next to the little finger ``interval`` semitones on: the ring finger
    takes a third, the middle finger a fourth or more, either a major third with a black
    key (RING_BY_LITTLE)."""
    return ((interval >= 5) if ring else (interval <= 4)) & ~((interval == 4) & black)


def _passage_terms(p_pitch, n_pitch, p_black, n_black, p_pos, n_pos):
    """THUMB_PASSAGE_SHAPE where the thumb passes under the ring finger, or the ring
    finger crosses over the thumb, a fourth or more: a broken chord takes that with the
    middle finger by the little one (_off_chord_shape), and an arpeggio is its broken
    chord, the thumb passing to where the little finger would play. (The ring finger on a
    third is left to the spans: the book begins lines on black keys 2 3 1, B-flat C-sharp
    E.) Per move (a, b, its cost) in the order shape_costs adds them."""
    for a, b in ((3, 0), (0, 3)):  # 0-based: the ring finger and the thumb
        inverted = (b - a) * (n_pos[..., b] - p_pos[..., a]) < 0
        interval = np.abs(n_pitch[..., b] - p_pitch[..., a])
        wrong = _off_chord_shape(True, interval, p_black[..., a] | n_black[..., b])
        yield a, b, THUMB_PASSAGE_SHAPE * (inverted & wrong)


def _finger_moves(p_pitch, n_pitch, p_black, n_black, p_pos, n_pos, spans: FingerSpans):
    """The moves of a finger a that played at ``p_*`` to another finger b that now plays
    at ``n_*`` (0-based; pitch -1 and position NaN where a finger does not play), in the
    order shape_costs adds them: per move (a, b, the terms it adds to the stretch in turn,
    its crossing cost, its MOVE_* bit where the two pass)."""
    for a in range(5):
        for b in range(5):
            if a == b:
                continue
            # Finger a played at p, finger b now plays at q.
            step = n_pos[..., b] - p_pos[..., a]
            inverted = (b - a) * step < 0
            lo, hi = min(a, b) + 1, max(a, b) + 1
            # In order: for a legato move the hand spans both keys for a moment, as a
            # chord (Parncutt et al.'s consecutive-note stretch rules); a leap too wide
            # for that is a shift of the hand, no worse than a jump.
            span = pair_cost(lo, hi, np.where(np.isnan(step), spans.min_rel[lo, hi], np.abs(step)), spans)
            # Whether the fingers reach is Parncutt et al.'s test, in semitones: key
            # centres overstate a step to a black key (E-G-sharp, a major third, is
            # within 3-4's practical span: arpeggios of dominant sevenths).
            interval = np.abs(n_pitch[..., b] - p_pitch[..., a])
            reach = interval * WHITE_KEYS_PER_SEMITONE * spans.scale <= spans.max_prac[lo, hi] + 1e-9
            span = np.where(reach & (span >= UNPLAYABLE), span - UNPLAYABLE + STRETCH_WITHIN_SEMITONES, span)
            span = np.minimum(span, JUMP_COST)
            stretch = [np.where(inverted, 0, span)]
            if (lo, hi) in ((3, 5), (4, 5)):
                # Ring finger for a third next to the little finger (RING_BY_LITTLE); either
                # for a major third with a black key, which the book takes with both (D F# A D,
                # left hand: 5 3 2 1; A C# E A, right hand, C# E A C#: 1 2 4 5).
                wrong = _off_chord_shape(lo == 4, interval, p_black[..., a] | n_black[..., b])
                stretch.append(np.where(inverted | np.isnan(step), 0, RING_BY_LITTLE * wrong))
            if lo == 1 and hi < 5:
                cross = np.where(inverted, _crossing_cost(p_black[..., a], n_black[..., b], a, b, interval), 0)
                bit = MOVE_THUMB_UNDER if b == 0 else MOVE_FINGER_OVER
            else:
                cross = np.where(inverted, JUMP_COST, 0)
                bit = MOVE_JUMP
            yield a, b, stretch, cross, bit * inverted


class _MoveTables(NamedTuple):
    # Flat, indexed by _move_index: per move of finger a (that played the first key) to
    # finger b (that plays the second) of _finger_moves, its terms: the stretch's first
    # (real part) with its crossing cost (imaginary part), the stretch's second
    # (RING_BY_LITTLE, 0 but for the ring and little fingers), the thumb passage's shape
    # (_passage_terms, 0 but for the ring finger and the thumb), its MOVE_* and _THUMB_*
    # bits; 0 where a == b (but the thumb's bits on both) or a finger plays nothing.
    terms: np.ndarray
    ring: np.ndarray
    passage: np.ndarray
    bits: np.ndarray
    hurry_exempt: np.ndarray  # _hurry_exempt of one finger, indexed by the two keys alone


# The keys a table covers: pitch -1 (a finger that does not play), then MIDI's 0..127.
_GRID = np.arange(-1, 128)
_KEY_PAIRS = len(_GRID) ** 2
# Bits of _MoveTables.bits beside the MOVE_* ones: _thumb_black_by_white_step with the
# next chord's thumb, and with the previous chord's
_THUMB_NEXT, _THUMB_BEFORE = 32, 64
_TABLES: dict[tuple, _MoveTables] = {}
_KEPT_TABLES = 3  # three hand sizes (some 28 MB each, both hands): the oldest go first
# The moves with a second stretch term (ring and little fingers) and a passage's shape
_RING_MOVES = {(2, 4), (4, 2), (3, 4), (4, 3)}
_PASSAGE_MOVES = {(0, 3), (3, 0)}


def _move_index(a, b, first, second):
    """Place in _MoveTables' arrays of finger a's move from key ``first`` to finger b's
    on ``second`` (0-based fingers, pitches -1..127): the move's block of _KEY_PAIRS,
    then the first key's place in _GRID times len(_GRID) plus the second's."""
    return (5 * np.asarray(a) + b) * _KEY_PAIRS + (np.asarray(first) + 1) * len(_GRID) + np.asarray(second) + 1


def _move_tables(hand: str | None, spans: FingerSpans) -> _MoveTables:
    """_finger_moves and _passage_terms of every two fingers and every two keys (see
    _MoveTables), computed by the same arithmetic as on the trellis's arrays, so the
    same floats; made once a hand size, for both hands: ``hand`` None gives both, the
    right hand's then the left's (each array the two one after another; views of them
    for "R" and "L")."""
    key = tuple(np.asarray(v).tobytes() for v in vars(spans).values())
    if key not in _TABLES:
        both = [_hand_tables(h, spans) for h in ("R", "L")]
        if len(_TABLES) >= _KEPT_TABLES:
            del _TABLES[next(iter(_TABLES))]
        _TABLES[key] = _MoveTables(*(np.concatenate(arrays) for arrays in zip(*both)))
    tables = _TABLES[key]
    if hand is None:
        return tables
    return _MoveTables(*(a[: len(a) // 2] if hand == "R" else a[len(a) // 2 :] for a in tables))


def _hand_tables(hand: str, spans: FingerSpans) -> _MoveTables:
    """_move_tables of one hand."""
    n = len(_GRID)
    p_pitch = np.broadcast_to(_GRID[:, None, None], (n, n, 5))
    n_pitch = np.broadcast_to(_GRID[None, :, None], (n, n, 5))
    black = _BLACK[_GRID] & (_GRID >= 0)
    pos = np.where(_GRID >= 0, hand_units(np.maximum(_GRID, 0), hand), np.nan)
    p_black, n_black = (
        np.broadcast_to(black[i], (n, n, 5)) for i in ((slice(None), None, None), (None, slice(None), None))
    )
    p_pos, n_pos = (np.broadcast_to(pos[i], (n, n, 5)) for i in ((slice(None), None, None), (None, slice(None), None)))
    args = (p_pitch, n_pitch, p_black, n_black, p_pos, n_pos)
    terms, ring = np.zeros((25, n * n), complex), np.zeros((25, n * n))
    passage, bits = np.zeros((25, n * n)), np.zeros((25, n * n), np.uint8)
    for a, b, t in _passage_terms(*args):
        passage[5 * a + b] = np.ravel(t)
    p_pitch, n_pitch, p_black, n_black, p_pos, n_pos = (x[..., 0] for x in args)  # one finger
    # the thumb's test of each finger's key (the same for all five columns of args)
    thumb_next = _thumb_black_by_white_step(n_black, n_pitch, args[0], args[2]).ravel() > 0
    thumb_before = _thumb_black_by_white_step(p_black, p_pitch, args[1], args[3]).ravel() > 0

    def thumb_bits(a, b):
        return _THUMB_NEXT * (thumb_next & (b == 0)) | _THUMB_BEFORE * (thumb_before & (a == 0))

    bits[0] = thumb_bits(0, 0)  # the thumb on both
    for a, b, stretch, cross, bit in _finger_moves(*args, spans):
        terms[5 * a + b].real = np.ravel(stretch[0])
        terms[5 * a + b].imag = np.ravel(cross)
        if len(stretch) > 1:
            ring[5 * a + b] = np.ravel(stretch[1])
        bits[5 * a + b] = np.ravel(bit) | thumb_bits(a, b)
    exempt = _hurry_exempt(p_pitch, n_pitch, p_black, n_black, p_pos, n_pos, spans).ravel()
    return _MoveTables(terms.ravel(), ring.ravel(), passage.ravel(), bits.ravel(), exempt)


# Per set of fingers that play (bit f for finger f, 0-based), those fingers in order,
# then 5 (no finger) up to five slots
_SLOT_FINGERS = np.array([[f for f in range(5) if code >> f & 1] + [5] * (5 - code.bit_count()) for code in range(32)])


def _playing_slots(playing: np.ndarray, offset: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per node (T, m) of ``playing`` fingers (T, m, 5): how many play, and ``offset``
    (T, m, 5) of the fingers that play, in finger order, then 0 (a key -1's, see
    _moves_added) up to five slots."""
    code = finger_set(playing)
    padded = np.concatenate([offset, np.zeros(offset.shape[:2] + (1,), offset.dtype)], axis=2)
    node = 6 * np.arange(code.size).reshape(code.shape + (1,))  # each node's six in ``padded``, flat
    return _count(playing), padded.reshape(-1).take(node + _SLOT_FINGERS[code])


def _moves_added(p_pitch, n_pitch, tables: _MoveTables, bits_only: np.ndarray, none: np.ndarray, moves=0):
    """The looked-up moves of every finger that plays in the previous node (``p_pitch``,
    (T, m, 5)) to every one that plays in the next (``n_pitch``, (T, k, 5)), added per
    node pair in the order of _finger_moves (the finger before, then the finger after,
    both from the thumb on; a float sum is only exact in its order): (the stretch plus
    the crossing cost times 1j, the passages' shapes, the bits or-ed), each (T, m, k).
    A move from or to a finger that plays nothing adds 0 (its keys' entries are 0), so
    only the fingers that play are looked up: the rows are taken by how many play. Rows
    in ``bits_only`` (T,) get only their bits (the sums 0): every node pair of them is a
    hand shift, which takes no stretch nor crossing cost (shape_costs); rows in ``none``
    nothing (all 0). ``moves``: per row (T, 1, 1), or 0, where its hand's moves begin in
    ``tables`` (shape_costs)."""
    T, m, k = p_pitch.shape[0], p_pitch.shape[1], n_pitch.shape[1]
    both, passage, bits = np.zeros((T, m, k), complex), np.zeros((T, m, k)), np.zeros((T, m, k), np.uint8)
    p_at = _move_index(np.arange(5), 0, p_pitch, -1) + moves  # the first finger's and key's part of the index
    n_at = _move_index(0, np.arange(5), -1, n_pitch)  # ... the second's (in the same block)
    (p_count, p_slots), (n_count, n_slots) = _playing_slots(p_pitch >= 0, p_at), _playing_slots(n_pitch >= 0, n_at)
    # (the fewest fingers a node plays, if it plays any: where the s-th can be)
    p_least, n_least = np.where(p_count > 0, p_count, 5).min(axis=1), np.where(n_count > 0, n_count, 5).min(axis=1)
    p_count, n_count = p_count.max(axis=1), n_count.max(axis=1)
    # Rows grouped by how many fingers play on each side and whether the sums are needed:
    # a node pair adds the moves of the fingers that play, single notes one.
    kind = np.where(none, -1, 72 * (p_count == 1) * (n_count == 1) + 36 * bits_only + 6 * p_count + n_count)
    kinds = np.unique(kind).tolist()
    if kinds == [-1]:
        return both, passage, bits
    for code in kinds:
        if code < 0:
            continue
        rows = slice(None) if len(kinds) == 1 else np.flatnonzero(kind == code)
        sums, f, g = code % 72 < 36, code % 36 // 6, code % 6
        f_least, g_least = int(p_least[rows].min()), int(n_least[rows].min())
        a, b = p_slots[rows], n_slots[rows]  # (t, m, 5), (t, k, 5)
        t = a.shape[0]
        acc, cost, bit = np.zeros((t, m, k), complex), np.zeros((t, m, k)), np.zeros((t, m, k), np.uint8)
        term, value, flag = np.empty((t, m, k), complex), np.empty((t, m, k)), np.empty((t, m, k), np.uint8)
        real = acc.real
        for s in range(f):
            fingers_a = range(s, 5 - f_least + s + 1)  # the fingers the s-th playing finger can be
            for u in range(g):
                fingers_b = range(u, 5 - g_least + u + 1)
                at = a[:, :, None, s] + b[:, None, :, u]
                bit |= np.take(tables.bits, at, out=flag, mode="clip")
                if not sums:
                    continue
                acc += np.take(tables.terms, at, out=term, mode="clip")
                if any((x, y) in _RING_MOVES for x in fingers_a for y in fingers_b):
                    real += np.take(tables.ring, at, out=value, mode="clip")
                if any((x, y) in _PASSAGE_MOVES for x in fingers_a for y in fingers_b):
                    cost += np.take(tables.passage, at, out=value, mode="clip")
        if isinstance(rows, slice):
            return acc, cost, bit
        both[rows], passage[rows], bits[rows] = acc, cost, bit
    return both, passage, bits


def _again(p_pitch, n_pitch, shape) -> np.ndarray:
    """Per node pair and finger (``shape``: (T, m, k, 5)), whether the next node's finger
    strikes a key the previous node played or held (of _finger_state's pitches)."""
    played = np.sort(p_pitch, axis=2)
    if (played == played[:, :1]).all():  # every node plays its layer's keys (valid nodes do)
        keys = p_pitch[:, 0, None, :]  # (T, 1, 5)
        hit = np.zeros(n_pitch.shape, bool)
        for a in range(5):
            hit |= (n_pitch == keys[..., a : a + 1]) & (keys[..., a : a + 1] >= 0)
        return np.ascontiguousarray(np.broadcast_to(hit[:, None], shape))
    p_full = np.ascontiguousarray(np.broadcast_to(p_pitch[:, :, None, :], shape))
    n_full = np.ascontiguousarray(np.broadcast_to(n_pitch[:, None, :, :], shape))
    again = np.zeros(shape, bool)
    for a in range(5):
        again |= (n_full == p_full[..., a : a + 1]) & (p_full[..., a : a + 1] >= 0)
    return again


def _keys_struck(prev: dict, nxt: dict, tables: _MoveTables, keys) -> tuple:
    """shape_costs' terms of the keys struck, per node pair (T, m, k): fingers moved
    (``reused``), lifted (``lifts``), C_keep, fingers hurried, substitutions and the hand
    shifts (``shift``), from the fingers' state ``prev`` (T, m, 5) and ``nxt`` (T, k, 5);
    ``keys``: per row (T, 1, 1), or 0, where its hand's hurry_exempt begins in ``tables``."""
    # (T, m, k, 5): per (prev, next) node pair and finger. numpy broadcasts over so short
    # a last axis (5 fingers) many times slower than it works on whole arrays: arrays
    # used more than once are made whole.
    shape = prev["pitch"].shape[:2] + nxt["pitch"].shape[1:2] + (5,)
    other_key = prev["pitch"][:, :, None, :] != nxt["pitch"][:, None, :, :]
    p_plays, n_held = (prev["pitch"] >= 0)[:, :, None], nxt["held"][:, None]
    struck_here = (nxt["pitch"] >= 0) & ~nxt["held"]  # (T, k, 5)
    struck = np.ascontiguousarray(np.broadcast_to(struck_here[:, None], shape))
    moved = struck & p_plays & other_key
    reused = _count(moved)
    # C_keep: keys of the previous chord (played or held) struck again by another finger.
    struck_again = struck & _again(prev["pitch"], nxt["pitch"], shape)
    keep = KEEP_FINGER_COST * _count(struck_again & other_key)
    # ... not where the key joins a fuller chord: that is fingered as a whole (A4 with 2,
    # then A4 D5 F#5 with 1 2 4, not with 2 4 5 at the edge of the 4-5 span)
    keep = np.where(_count(nxt["pitch"] >= 0)[:, None, :] > _count(prev["pitch"] >= 0)[:, :, None], 0.0, keep)
    # From chord to chord the hand moves as one (a shift, not a legato line): one C_f for
    # a new chord, whichever fingers move; no finger passes or stretches between the two;
    # its position fingers the notes the chords share.
    n_struck = _count(struck_here)[:, None, :]
    n_was_struck = _count((prev["pitch"] >= 0) & ~prev["held"])[:, :, None]
    shift = (n_struck > 1) & (n_was_struck > 1)
    same_chord = (_count(struck_again) == n_struck) & (n_struck == n_was_struck)
    keep = np.where(shift & ~same_chord, 0.0, keep)
    # A chord struck again with another hand shape costs C_keep for each of its keys.
    keep = np.where(shift & same_chord & (keep > 0), KEEP_FINGER_COST * n_struck, keep)
    lifts = np.where(shift, ~same_chord, reused)
    # Each move of a finger depends on the two keys alone: looked up (_move_tables).
    row, col = (prev["pitch"] + 1) * len(_GRID) + keys, nxt["pitch"] + 1
    hurried = _count(moved & ~np.take(tables.hurry_exempt, row[:, :, None, :] + col[:, None, :, :], mode="clip"))
    hurried = np.where(shift, np.minimum(hurried, 1), hurried)

    substitution = SUBSTITUTION_COST * _any(n_held & other_key)
    return reused, lifts, keep, hurried, substitution, shift


def _single_notes(p_pitch: np.ndarray, n_pitch: np.ndarray) -> bool:
    """Whether every row of both is a single note (five nodes, one finger each): node 0
    plays the thumb alone (a chord of four notes, five nodes too, plays 1 2 3 4 there)."""
    return p_pitch.shape[1] == n_pitch.shape[1] == 5 and bool(
        (p_pitch[:, 0, 1:] < 0).all() & (n_pitch[:, 0, 1:] < 0).all()
    )


_SAME_NODE = np.eye(5, dtype=bool)  # of two single notes' nodes: the same finger


def _one_note_keys(prev: dict, nxt: dict, tables: _MoveTables, keys) -> tuple:
    """_keys_struck of single notes to single notes (_single_notes), on (T, 5, 5) arrays
    rather than (T, 5, 5, 5): node c plays finger c. The finger moves only if it is the
    same and the key another; the key struck again by another finger costs C_keep;
    nothing is held and no hand shifts. The same values and types as _keys_struck (a
    test compares them on every pair of single notes)."""
    p, q = prev["pitch"][:, 0, 0], nxt["pitch"][:, 0, 0]  # node 0: the thumb on the note
    same_key = (p == q)[:, None, None]
    reused = (_SAME_NODE & ~same_key).astype(int)
    keep = KEEP_FINGER_COST * (~_SAME_NODE & same_key).astype(int)
    exempt = np.take(tables.hurry_exempt, ((p + 1) * len(_GRID) + q + 1)[:, None, None] + keys, mode="clip")
    hurried = (_SAME_NODE & ~same_key & ~exempt).astype(int)
    shape = reused.shape
    return reused, reused, keep, hurried, np.zeros(shape), np.zeros(shape, bool)


def transition_costs(prev: dict, nxt: dict, gap: np.ndarray, spans: FingerSpans, hand: str) -> dict:
    """Eq. 2 between every node pair of consecutive layers, by component.

    ``prev`` and ``nxt`` hold _finger_state arrays of shape (T, m, 5) and (T, k, 5);
    ``gap`` (T,) is the time between the onsets; ``hand`` "R" or "L". Returns (T, m, k) arrays.
    """
    return timed_costs(shape_costs(prev, nxt, spans, hand), gap)


def timed_costs(shape: dict, gap: np.ndarray) -> dict:
    """transition_costs from shape_costs' components and the times between the onsets:
    a finger reused faster than it can move is as unplayable as a span beyond reach, and
    C_f grows with the haste (REUSE_HASTE)."""
    too_fast = (gap < FINGER_REPOSITION_S)[:, None, None]
    haste = REUSE_HASTE * np.clip(1 - gap / LIFT_AND_MOVE_S, 0, 1)[:, None, None]
    reuse = np.where(too_fast, UNPLAYABLE * shape["moved"], REUSE_COST * shape["lifts"])
    hurry = np.where(too_fast, 0.0, REUSE_COST * haste * shape["hurried"])
    return {"reuse": reuse, "hurry": hurry, **{k: v for k, v in shape.items() if k not in ("lifts", "hurried")}}


def shape_costs(
    prev: dict, nxt: dict, spans: FingerSpans, hand: str | np.ndarray, rolls: np.ndarray | None = None
) -> dict:
    """The components of transition_costs that the keys alone decide (all but the time
    between the onsets), and the fingers lifted (``lifts``) and hurried (``hurried``)
    that timed_costs weighs by it: the same two chords cost the same at any tempo.
    ``rolls`` (T,): the rows that may go into a roll's upper part, where _breaks_roll
    reads ``inverted``; in the others' hand shifts, which take no move of a finger to
    another, ``inverted`` is left False (None: all rows). ``hand``: "R", "L", or per row
    (T,) True for the left hand (build_trellises costs both hands together)."""
    keys: int | np.ndarray = 0
    moves: int | np.ndarray = 0
    if isinstance(hand, str):
        tables = _move_tables(hand, spans)
    else:  # the left hand's rows look up the second half of both hands' tables
        tables = _move_tables(None, spans)
        keys = np.where(hand, _KEY_PAIRS, 0)[:, None, None]
        moves = 25 * keys
    single = _single_notes(prev["pitch"], nxt["pitch"])
    parts = (_one_note_keys if single else _keys_struck)(prev, nxt, tables, keys)
    reused, lifts, keep, hurried, substitution, shift = parts

    # (finger by finger, added in _total's order: whole (T, m, k) arrays)
    p_tips, n_tips = prev["tips"][:, :, None, :], nxt["tips"][:, None, :, :]
    travel = np.abs(p_tips[..., 0] - n_tips[..., 0])
    for f in range(1, 5):
        travel += np.abs(p_tips[..., f] - n_tips[..., f])
    travel = TRAVEL_PER_KEY * travel
    travel = np.where(shift, travel / 5, travel)  # a hand shift moves the five as one: their mean

    shifts = shift.all(axis=(1, 2))
    unread = np.zeros_like(shifts) if rolls is None else shifts & ~rolls  # hand shifts into no roll
    both, passage, bits = _moves_added(prev["pitch"], nxt["pitch"], tables, shifts, unread, moves)
    stretch, cross = both.real, both.imag
    # _thumb_black_by_white_step: any finger's key against the thumb's, either way
    thumb_black = THUMB_ON_BLACK_BESIDE_WHITE * (
        ((bits & _THUMB_NEXT) > 0).astype(float) + ((bits & _THUMB_BEFORE) > 0)
    )
    thumb_under, finger_over = (bits & MOVE_THUMB_UNDER) > 0, (bits & MOVE_FINGER_OVER) > 0
    jump = (bits & MOVE_JUMP) > 0
    return {
        "lifts": lifts,
        "hurried": hurried,
        "substitution": substitution,
        "keep": keep,
        "travel": travel,
        "cross": np.where(shift, 0.0, cross + passage),
        "thumb_black": np.where(shift, 0.0, thumb_black),  # a line's rule, not a hand shift's
        "stretch": TRANSITION_SPAN_WEIGHT * np.where(shift, 0.0, stretch),
        "thumb_under": thumb_under & ~shift,
        "finger_over": finger_over & ~shift,
        "jump": jump & ~shift,
        # for rolls (_breaks_roll), shift or not: fingers moved, fingers out of order
        "moved": reused,
        "inverted": thumb_under | finger_over | jump,
    }


def edge_total(components: dict, ease=1.0) -> np.ndarray:
    """Eq. 2 from its components; ``ease`` (broadcasting) scales the costs of lifting
    the hand or a finger (a finger reused, a passage or a jump) and of moving it (C_r),
    where there is time for it (see BREATH_RATIO). A key struck again keeps its finger
    all the same (C_keep is not eased), and a finger in a hurry is in a hurry (the haste
    of C_f, from the time between the onsets, is not eased either)."""
    lift = components["reuse"] + components["cross"] + components["travel"]
    lift = np.where(lift >= UNPLAYABLE, lift, ease * lift)
    return lift + sum(components[k] for k in ("hurry", "substitution", "keep", "thumb_black", "stretch"))


def breath_ease(onsets) -> np.ndarray:
    """Per transition, the share of the lifting costs (see BREATH_RATIO): 1 in an even
    flow, the ratio of the previous gap to this one after a longer note."""
    gap = np.diff(np.asarray(onsets, float))
    ease = np.ones(len(gap))
    if len(gap) > 1:
        before, now = gap[:-1], gap[1:]
        longer = now > BREATH_RATIO * before
        ease[1:][longer] = before[longer] / now[longer]
    return ease


def _breaks_roll(parts: dict) -> np.ndarray:
    """Transitions (of transition_costs' components) that no roll plays: a rolled chord
    is one hand shape, its upper part struck by fingers the lower part left free, in
    order (no finger reused or changed on a held key, no passage)."""
    return (parts["moved"] > 0) | (parts["substitution"] > 0) | parts["inverted"]


# Odd multipliers of _first_of_each's hash, one per column.
_MIX = np.random.default_rng(0).integers(1, 2**63, 64, dtype=np.uint64) | np.uint64(1)


def _first_of_each(rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(index of the first of each distinct row, and per row the number of its distinct
    row in the order they first come), as np.unique(axis=0) gives them, rows equal when
    their bytes are. Each row is hashed to one number (np.unique sorts numbers fast, rows
    slowly) and checked against the first of its hash; should two rows share one, the
    rows' bytes are told apart in a dict."""
    if len(rows) < 2:  # (the sets playable() asks of one at a time)
        return np.arange(len(rows)), np.zeros(len(rows), int)
    bits = np.ascontiguousarray(rows, np.float64).view(np.uint64)
    # (the high half folded onto the low one first: the bits of small whole numbers, as
    # floats, are all in the high half, which the products would mostly carry out)
    mixed = bits ^ (bits >> np.uint64(32))
    _, at, number = np.unique(mixed @ _MIX[: bits.shape[1]], return_index=True, return_inverse=True)
    order = np.argsort(at)  # the hashes in the order they first come
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    first, inverse = at[order], rank[number]
    if not np.array_equal(bits[first[inverse]], bits):
        seen: dict[bytes, int] = {}
        raw = bits.view(np.dtype((np.void, 8 * bits.shape[1])))
        inverse = np.array([seen.setdefault(row, len(seen)) for row in raw.ravel().tolist()], int)
        first = np.flatnonzero(np.diff(np.maximum.accumulate(inverse), prepend=-1) > 0)
    return first, inverse


def build_trellis(chords: tuple[Chord, ...], hand: str, spans: FingerSpans) -> Trellis:
    """The trellis of one hand's ``chords``."""
    return build_trellises([(chords, hand)], spans)[0]


def build_trellises(hands: list[tuple[tuple[Chord, ...], str]], spans: FingerSpans) -> list[Trellis]:
    """The trellises of several hands' chords ((chords, hand) each), their transitions
    costed together: one round of shape_costs and the costs after it per pair of layer
    widths for all hands (numpy's per-call overhead is much of a small group's cost)."""
    built = [_layers_and_nodes(chords, hand, spans) for chords, hand in hands]
    _transitions(built, spans)
    return [_trellis(b, spans) for b in built]


def _layers_and_nodes(chords: tuple[Chord, ...], hand: str, spans: FingerSpans) -> dict:
    """build_trellises' work on one hand before the transitions' costs: its layers, their
    notes, node costs and finger state, and its distinct transitions (a dict of them)."""
    notes = _chord_notes(chords)
    layers, holding = build_layers(chords, hand, spans, notes)
    L = len(layers)
    sizes, layer_pitches, layer_held, written, ends = _layer_notes(layers, holding, notes, hand)
    # Music repeats itself: each distinct layer (its keys and held notes) and each
    # distinct transition between two (the keys and held notes of both, the time between
    # them, the ease, a roll) is costed once.
    filled = np.arange(5) < sizes[:, None]
    keys = np.column_stack([layer_pitches, np.where(filled, layer_held, -1)]).astype(float)
    one, kind = _first_of_each(keys)
    fingers = np.zeros((len(one), MAX_CHOICES, 5), int)
    valid = np.zeros((len(one), MAX_CHOICES), bool)
    node = np.full((len(one), MAX_CHOICES), np.inf)
    for n in range(1, 6):
        idx = np.flatnonzero(sizes[one] == n)
        if not len(idx):
            continue
        m = len(COMBOS[n])
        pitches = layer_pitches[one[idx], :n]
        node[idx, :m] = node_costs(hand_units(pitches, hand), _BLACK[pitches], spans, pitches)
        valid[idx, :m] = True
        fingers[idx, :m, :n] = COMBOS[n]
    width = valid.sum(axis=1)[kind]
    fingers, valid, node = (np.take(v, kind, axis=0) for v in (fingers, valid, node))
    state = _finger_state(sizes[one], layer_pitches[one], layer_held[one], (len(one), MAX_CHOICES), hand)
    continues = np.fromiter(map(_CONTINUES, chords), bool, len(chords))
    onsets = chord_times(chords, notes)[0]  # the layers' onsets
    b: dict[str, Any] = dict(hand=hand, layers=layers, sizes=sizes, pitches=layer_pitches, held=layer_held)
    b.update(written=written)
    b.update(ends=ends, kind=kind, fingers=fingers, valid=valid, node=node, state=state, onsets=onsets)
    b.update(continues=continues, width=width, inverse=np.zeros(max(L - 1, 0), int))
    b.update(first=np.zeros(0, int), one_pair=np.zeros(0, int), pair_of=np.zeros(0, int), rolls=np.zeros(0, bool))
    b.update(gap=np.diff(onsets), ease=breath_ease(onsets))
    if L > 1:
        # (two layers' keys by their distinct layers' numbers: the same rows alike)
        signature = np.column_stack([kind[:-1], kind[1:], b["gap"], b["ease"], continues[1:]])
        first, b["inverse"] = _first_of_each(signature)
        # ... and the shape of each distinct pair of layers once, whatever the time between
        one_pair, pair_of = _first_of_each((kind[first] * len(one) + kind[first + 1])[:, None])
        rolls = np.zeros(len(one_pair), bool)  # the pairs of layers that go into a roll's upper part
        rolls[pair_of[continues[first + 1]]] = True
        b.update(first=first, one_pair=one_pair, pair_of=pair_of, rolls=rolls)
    return b


def _transitions(built: list[dict], spans: FingerSpans) -> None:
    """The costs and MOVE_* bits (``costs``, ``moves``: (T, M, M)) of each distinct
    transition of every hand of ``built`` (_layers_and_nodes), the hands' transitions
    one after another: grouped by the number of choices on each side, so that single
    notes (5 choices) do not pay for the padding of the widest layers."""
    # The hands' layers, distinct layers, transitions and pairs of layers one after another
    at_layer = np.cumsum([0] + [len(b["layers"]) for b in built])
    at_kind = np.cumsum([0] + [len(b["state"]["pos"]) for b in built])
    at_first = np.cumsum([0] + [len(b["first"]) for b in built])
    at_pair = np.cumsum([0] + [len(b["one_pair"]) for b in built])

    def joined(key, shift=None):
        return np.concatenate([b[key] if shift is None else b[key] + shift[h] for h, b in enumerate(built)])

    def per_layer(key, pad):  # (per transition: one fewer than the layers)
        return np.concatenate([np.append(b[key], pad)[: len(b["layers"])] for b in built])

    kind, first = joined("kind", at_kind), joined("first", at_layer)
    one_pair, pair_of = joined("one_pair", at_first), joined("pair_of", at_pair)
    width, sizes, continues, rolls = joined("width"), joined("sizes"), joined("continues"), joined("rolls")
    gap, ease = per_layer("gap", np.inf), per_layer("ease", 1.0)
    state = {key: np.concatenate([b["state"][key] for b in built]) for key in built[0]["state"]}
    hands = {b["hand"] for b in built}
    left = np.concatenate([np.full(len(b["layers"]), b["hand"] == "L") for b in built])
    moves = np.zeros((len(first), MAX_CHOICES, MAX_CHOICES), np.uint8)
    costs = np.full((len(first), MAX_CHOICES, MAX_CHOICES), np.inf)  # of each distinct transition
    if len(first):
        begins, ends = width[first[one_pair]], width[first[one_pair] + 1]
        # (single notes on both sides apart from chords of four, five choices too:
        # shape_costs takes them by _one_note_keys)
        single = (sizes[first[one_pair]] == 1) & (sizes[first[one_pair] + 1] == 1)
        group = 16 * begins + ends + 256 * single
        for code in np.unique(group).tolist():
            pairs = np.flatnonzero(group == code)
            m, k = code // 16 % 16, code % 16
            at = first[one_pair[pairs]]
            prev = {key: v[kind[at], :m] for key, v in state.items()}
            nxt = {key: v[kind[at + 1], :k] for key, v in state.items()}
            hand = next(iter(hands)) if len(hands) == 1 else left[at]
            shape = shape_costs(prev, nxt, spans, hand, rolls[pairs])
            slot = np.full(len(one_pair), -1)
            slot[pairs] = np.arange(len(pairs))
            rows = np.flatnonzero(slot[pair_of] >= 0)  # the distinct transitions of these pairs
            idx = first[rows]
            parts = timed_costs({key: v[slot[pair_of[rows]]] for key, v in shape.items()}, gap[idx])
            total = edge_total(parts, ease[idx][:, None, None])
            total += UNPLAYABLE * (continues[idx + 1][:, None, None] & _breaks_roll(parts))
            costs[rows, :m, :k] = total
            moves[rows, :m, :k] = _move_bits(parts)
    for h, b in enumerate(built):
        b["costs"], b["moves"] = costs[at_first[h] : at_first[h + 1]], moves[at_first[h] : at_first[h + 1]]


def _trellis(b: dict, spans: FingerSpans) -> Trellis:
    """The Trellis of one hand of build_trellises (``b``: _layers_and_nodes, costed by
    _transitions), with C_cut added into its edges."""
    edge = np.full((0, MAX_CHOICES, MAX_CHOICES), np.inf)
    if len(b["layers"]) > 1:
        edge = np.take(b["costs"], b["inverse"], axis=0)
        add_cut_short_costs(edge, b["pitches"], b["held"], b["ends"], b["onsets"], b["hand"], spans)
    return Trellis(
        b["hand"],
        b["layers"],
        b["fingers"],
        b["valid"],
        b["node"],
        edge,
        b["state"],
        b["kind"],
        b["onsets"],
        b["sizes"],
        b["written"],
        b["moves"],
        b["inverse"],
        b["pitches"],
        b["held"],
    )


# (n * k, C(5, n) * C(5, k)): for a layer of n notes and the next of k, which note slots
# (s, t) a node pair (c, d) gives the same finger
_SAME_FINGER = {
    (n, k): (COMBOS[n][:, None, :, None] == COMBOS[k][None, :, None, :])
    .reshape(len(COMBOS[n]) * len(COMBOS[k]), n * k)
    .T.astype(float)
    for n in range(1, 6)
    for k in range(1, 6)
}


def add_cut_short_costs(edge, pitches, held, ends, onsets, hand, spans: FingerSpans) -> None:
    """C_cut added to every edge (``edge``, (L - 1, M, M), in place): per finger that strikes another key in the
    next layer while the note it plays or holds in this one sounds, the time that note
    is cut short (from FINGER_LEAVES_S before the onset to the note's end, where that is
    more than HOLD_ALLOWANCE_S) times CUT_SHORT_COST. None where the hand could not hold
    the note with the next layer's (more than five, or wider than the hand spans): it
    lets go whatever the fingers; nor after a longer note (BREATH_RATIO, see
    breath_ease), where the hand lifts at the end of a phrase (Beringer's arpeggios
    start again on the finger that ended them); nor from chord to chord, where the hand
    moves as one (shape_costs' shift: triads stay 1-3-5, and a free finger could not
    follow the old key as the hand sets off for the new chord). ``pitches``, ``held`` and ``ends``: the
    layers' (L, 5) note slots, as _layer_notes gives them."""
    if len(pitches) < 2:
        return
    filled = pitches >= 0
    u = hand_units(np.maximum(pitches, 0), hand)
    # (reductions over the five slots as slices: numpy reduces so short an axis slowly)
    lo, hi = np.where(filled, u, np.inf), np.where(filled, u, -np.inf)
    lo = np.minimum(np.minimum(np.minimum(np.minimum(lo[:, 0], lo[:, 1]), lo[:, 2]), lo[:, 3]), lo[:, 4])
    hi = np.maximum(np.maximum(np.maximum(np.maximum(hi[:, 0], hi[:, 1]), hi[:, 2]), hi[:, 3]), hi[:, 4])
    width = np.maximum(hi[1:, None], u[:-1]) - np.minimum(lo[1:, None], u[:-1])  # (L - 1, 5)
    sizes = _count(filled)
    holdable = (width <= spans.max_prac[1, 5]) & (sizes[1:] < 5)[:, None]
    holdable &= (breath_ease(onsets) == 1)[:, None]
    struck = _count(filled & ~held)
    holdable &= ~((struck[:-1] > 1) & (struck[1:] > 1))[:, None]
    # per note slot: how long before its end the note is let go if its finger strikes next
    cut = ends[:-1] - (onsets[1:, None] - FINGER_LEAVES_S)
    cut = np.where(holdable & (cut > HOLD_ALLOWANCE_S), cut, 0.0)
    # per slot pair (s, t): the note of s cut short if t's finger is s's, t struck (not
    # held) on another key (the same key struck again is motion's "struck again")
    rows = np.flatnonzero(_any(cut > 0))  # the others cost nothing
    kind = 6 * sizes[rows] + sizes[rows + 1]
    order = np.argsort(kind, kind="stable")
    kinds, starts = np.unique(kind[order], return_index=True)
    # a view, indexed by a layer pair's place times MAX_CHOICES ** 2 plus a node pair's
    # (one index is faster than two)
    flat = edge.reshape(-1)
    for code, at in zip(kinds.tolist(), np.split(rows[order], starts[1:])):
        n, k = divmod(code, 6)
        m, q = len(COMBOS[n]), len(COMBOS[k])
        other = (filled & ~held)[at + 1, None, :k] & (pitches[at, :n, None] != pitches[at + 1, None, :k])
        some = (other & (cut[at, :n, None] > 0)).reshape(len(at), n * k).any(axis=1)
        at, other = at[some], other[some]
        if n == k == 1:  # one finger a node: the same finger on the diagonal (p * 1.0 is p)
            flat[MAX_CHOICES**2 * at[:, None] + np.arange(5) * (MAX_CHOICES + 1)] += CUT_SHORT_COST * cut[at, :1]
            continue
        pairs = CUT_SHORT_COST * cut[at, :n, None] * other  # (rows, n, k)
        cost = pairs.reshape(len(at), n * k) @ _SAME_FINGER[n, k]
        flat[MAX_CHOICES**2 * at[:, None] + (MAX_CHOICES * np.arange(m)[:, None] + np.arange(q)).ravel()] += cost


def _move_bits(parts: dict) -> np.ndarray:
    """transition_costs' components as MOVE_* bits (what the plan's flags tell)."""
    return (
        MOVE_THUMB_UNDER * parts["thumb_under"]
        | MOVE_FINGER_OVER * parts["finger_over"]
        | MOVE_JUMP * parts["jump"]
        | MOVE_SUBSTITUTION * (parts["substitution"] > 0)
        | MOVE_UNPLAYABLE * (parts["reuse"] >= UNPLAYABLE)
    ).astype(np.uint8)
