"""How good a fingering plan is: agreement with published fingerings, and playability."""

from collections import Counter
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ..assets.finger_spans import FINGER_REPOSITION_S, finger_spans
from ..score.chords import group_chords
from ..score.constants import CHORD_TOLERANCE
from ..score.model import Note
from .constants import FINGER_LEAVES_S, GAP_TOLERANCE_S, HOLD_ALLOWANCE_S, HOLD_MARGIN_S, LIFT_AND_MOVE_S
from .model import FingeredChord, FingeringPlan
from .pair_cost import beyond_reach
from .pig import PigNote, read_pig
from .planner import plan_fingering
from .trellis import breath_ease, hand_units, reuse_exempt_pitches

CATEGORIES = ("scales", "arpeggios", "broken_chords")
# The Beringer pieces on these keys were held out of the tuning of fingering.constants
# (issue 21: tune on part of the book, check on the rest); docs/tuning-log.md.
HELD_OUT_ROOTS = frozenset({"a", "aflat", "e", "eflat", "fsharp"})


def _key(note):
    return (note.pitch, round(note.start, 4))


def match_counts(plan: FingeringPlan, reference: list[PigNote], left_out=frozenset()) -> dict[str, tuple[int, int]]:
    """Per hand: (notes with the reference's finger, notes with a reference finger), but
    the reference's notes in ``left_out``."""
    given = {(hand, _key(n)): f for n, (hand, f) in plan.finger_of().items()}
    counts = {}
    for hand in ("R", "L"):
        ref = [p for p in reference if p.note.hand == hand and p.finger and p not in left_out]
        hits = sum(given.get((hand, _key(p.note))) == p.finger for p in ref)
        counts[hand] = (hits, len(ref))
    return counts


@dataclass(frozen=True)
class Playability:
    out_of_order: int = 0  # chords whose fingers are not in pitch order
    unfingered: int = 0  # notes of the input neither fingered nor reported as left out
    left_out: int = 0  # notes reported as left out
    moved: int = 0  # notes reported as moved to the other hand
    rolled: int = 0  # notes reported as struck a little after the rest of their chord
    beyond_reach: int = 0  # two fingers of a chord further apart than the hand
    no_time_to_move: int = 0  # a finger on two different keys in a row without time
    # The same chord (two notes or more) or single note struck again right after with
    # other fingers (see repeated_refingered). Not a problem of playability: the
    # planner changes them only where the hand has time, after a longer note or a rest.
    repeated_chords_refingered: int = 0
    repeated_notes_refingered: int = 0
    # A finger on two different keys in a row, faster than it lifts and moves
    # (constants.LIFT_AND_MOVE_S), not a slide off a black key, not a leap of an octave or
    # the hand's span (see same_finger_in_legato). Playable, but a fault in a legato
    # line: a teacher takes a neighbouring finger or passes the thumb.
    same_finger_in_legato: int = 0

    def __add__(self, other):
        return Playability(*(a + b for a, b in zip(vars(self).values(), vars(other).values())))

    @property
    def problems(self) -> int:
        return self.out_of_order + self.unfingered + self.beyond_reach + self.no_time_to_move


@dataclass(frozen=True)
class Refingered:
    """A chord or note struck again right after its first time, with other fingers."""

    hand: str
    before: FingeredChord
    after: FingeredChord
    breath: bool  # after a longer note or a rest (constants.BREATH_RATIO): time to change


def repeated_refingered(plan: FingeringPlan) -> list[Refingered]:
    """Consecutive chord events of one hand on the same keys, fingered differently."""
    out = []
    for hand, hand_plan in plan.hands.items():
        chords = hand_plan.chords
        if len(chords) < 2:
            continue
        ease = breath_ease([fc.chord.start for fc in chords])
        for i, (a, b) in enumerate(zip(chords, chords[1:])):
            if a.chord.pitches == b.chord.pitches and a.fingers != b.fingers:
                out.append(Refingered(hand, a, b, bool(ease[i] < 1)))
    return out


@dataclass(frozen=True)
class SameFinger:
    """One finger on two different keys of consecutive chord events, in a hurry."""

    hand: str
    before: Note
    after: Note
    finger: int

    @property
    def gap(self) -> float:
        return self.after.start - self.before.start


def same_finger_in_legato(plan: FingeringPlan) -> list[SameFinger]:
    """Notes played by the finger that played a different key in the chord event just
    before, less than constants.LIFT_AND_MOVE_S earlier (between the onsets: no time to
    lift the finger and move it), where no rule allows it (see
    trellis.reuse_exempt_pitches): not a slide off a black key to the white key beside
    it, not a leap of an octave or more or wider than the relaxed hand. Onsets further
    apart (a rest, a long note) leave the hand time. What a teacher marks as a fault in
    a legato line."""
    spans = finger_spans(plan.hand_span_cm)
    out = []
    for hand, hand_plan in plan.hands.items():
        chords = hand_plan.chords
        for a, b in zip(chords, chords[1:]):
            if b.chord.start - a.chord.start >= LIFT_AND_MOVE_S - GAP_TOLERANCE_S:
                continue
            old = dict(zip(a.fingers, a.chord.notes))
            for note, f in zip(b.chord.notes, b.fingers):
                if f in old and old[f].pitch != note.pitch:
                    if not reuse_exempt_pitches(old[f].pitch, note.pitch, hand, spans):
                        out.append(SameFinger(hand, old[f], note, f))
    return out


@dataclass(frozen=True)
class CutShort:
    """A note whose finger strikes another key before the note could be held to its end."""

    hand: str
    note: Note
    finger: int
    after: Note  # the finger's next note, on another key

    @property
    def cut(self) -> float:
        """How long before the note's end the finger lets go (FINGER_LEAVES_S before the
        next note's onset)."""
        return self.note.end - (self.after.start - FINGER_LEAVES_S)


def cut_short(plan: FingeringPlan) -> list[CutShort]:
    """Notes the plan cannot hold to their end, by the plan alone: the finger that
    strikes a note strikes another key next, and must let go of this one more than
    HOLD_ALLOWANCE_S before its end (what motion tells as "the finger is needed for its
    next note"). A key struck again is not among them (motion tells it apart)."""
    out = []
    for hand, hand_plan in plan.hands.items():
        by_finger: dict[int, list[Note]] = {}
        for fc in hand_plan.chords:
            for note, f in zip(fc.chord.notes, fc.fingers):
                by_finger.setdefault(f, []).append(note)
        for f, notes in by_finger.items():
            notes.sort(key=lambda n: n.start)
            for a, b in zip(notes, notes[1:]):
                if b.pitch != a.pitch and a.end - (b.start - FINGER_LEAVES_S) > HOLD_ALLOWANCE_S:
                    out.append(CutShort(hand, a, f, b))
    return sorted(out, key=lambda c: (c.note.start, c.note.pitch))


def playability(plan: FingeringPlan, notes) -> Playability:
    spans = finger_spans(plan.hand_span_cm)
    out_of_order = beyond = no_time = 0
    for hand, hand_plan in plan.hands.items():
        previous = None
        for fc in hand_plan.chords:
            pairs = list(zip(fc.chord.notes, fc.fingers)) + list(fc.held)
            pairs.sort(key=lambda nf: float(hand_units(nf[0].pitch, hand)))
            fingers = np.array([f for _, f in pairs])
            u = hand_units([n.pitch for n, _ in pairs], hand)
            if np.any(np.diff(fingers) <= 0):
                out_of_order += 1
            elif len(pairs) > 1:
                i, j = np.triu_indices(len(pairs), 1)  # every two fingers, as the trellis holds them
                beyond += int(beyond_reach(fingers[i], fingers[j], u[j] - u[i], spans).sum())
            if previous is not None:
                before = {f: n for n, f in previous}
                onset = fc.chord.start
                for note, f in zip(fc.chord.notes, fc.fingers):
                    old = before.get(f)
                    if (
                        old is not None
                        and old.pitch != note.pitch
                        and (old.end > onset + HOLD_MARGIN_S or onset - old.start < FINGER_REPOSITION_S)
                    ):
                        no_time += 1
            previous = pairs
    written = {r.played: r.note for r in plan.reassigned if r.played is not None}  # moved or rolled
    fingered = Counter((n.pitch, n.start, n.end) for n in (written.get(n, n) for n in plan.finger_of()))
    left = [r for r in plan.reassigned if r.action == "left_out"]
    fingered.update((r.note.pitch, r.note.start, r.note.end) for r in left)
    wanted = Counter((n.pitch, n.start, n.end) for n in notes)
    unfingered = sum((wanted - fingered).values())
    moved = sum(r.action == "moved" for r in plan.reassigned)
    refingered = repeated_refingered(plan)
    chords = sum(len(r.after.fingers) > 1 for r in refingered)
    return Playability(
        out_of_order,
        unfingered,
        len(left),
        moved,
        sum(r.action == "rolled" for r in plan.reassigned),
        beyond,
        no_time,
        chords,
        len(refingered) - chords,
        len(same_finger_in_legato(plan)),
    )


def chords_of(notes, tolerance=CHORD_TOLERANCE) -> dict:
    """Chord events per hand of notes that already carry their hand."""
    return {hand: group_chords(notes, hand, tolerance) for hand in ("R", "L")}


def beringer_pieces(fingering_dir) -> dict[str, list[Path]]:
    """Piece -> its PIG files, in a folder of ``<category>_<piece>-<n>_fingering.txt``
    such as the Beringer corpus (``-1``, ``-2``...: alternative published fingerings of
    the same notes)."""
    pieces: dict[str, list[Path]] = {}
    for path in sorted(Path(fingering_dir).glob("*_fingering.txt")):
        pieces.setdefault(path.name.rsplit("-", 1)[0], []).append(path)
    return pieces


@dataclass(frozen=True)
class Defect:
    """Published fingers of a Beringer piece that are a defect of the data, not a
    fingering to match: the notes of ``hands`` with onsets from ``start`` to ``end`` (s)."""

    piece: str
    hands: str
    start: float
    end: float
    why: str

    def covers(self, note: PigNote) -> bool:
        onset = note.note.start
        return note.note.hand in self.hands and self.start - 0.01 <= onset <= self.end + 0.01


# Found over the whole book, every alternative (docs/tuning-log.md, branch ber21d): each
# is the only step of its kind in the book's 10,800 notes, against every other occurrence.
KNOWN_DEFECTS = (
    Defect(
        "scales_b_major",
        "L",
        4.0,
        12.0,
        "sections 2 and 3 (both alternatives): the second gives each note the textbook finger of"
        " the degree two above it (B2 2 C#3 1 D#3 4 E3 3: the fingers two notes early), the third"
        " of the degree two below (section 1's 4 3 2 1 4 3 2 1 laid on a line from D#3): the thumb"
        " on C#, G# and D#, the book's only thumbs on black keys in its scales but one",
    ),
    Defect(
        "scales_a_major",
        "L",
        11.5,
        11.5,
        "the last note, C#3 1 after D3 2 (alternatives 1 and 2; 3 in the third): a thumb passage"
        " onto a black key as a line ends, the only other thumb on a black key in the scales",
    ),
    Defect(
        "scales_fsharp_major",
        "R",
        1.88,
        1.88,
        "alternative 1's F5 2 after its top F#5 2, then D#5 3: the book's only slide and only"
        " crossing of its scales, where the same alternative's third section takes F5 1",
    ),
    Defect(
        "arpeggios_dim7_aflat",
        "R",
        5.5,
        5.5,
        "C#5 3 after A#4 3: the book's only finger on two different keys in a row (but a"
        " slide off a black key); the piece's other lines take C#5 4",
    ),
    Defect(
        "arpeggios_dom7_c",
        "L",
        2.0,
        2.0,
        "the first line's last note, G2 1 after B2 4, the thumb passing under: of the book's 98"
        " other left-hand arpeggio lines ending at the bottom on a white key (all alternatives)"
        " 97 end with 5, one with 3 after 2 (F-sharp 7's second), none with the thumb",
    ),
    Defect(
        "arpeggios_dom7_d",
        "L",
        4.0,
        4.0,
        "C#4 2 after E4 3 on the way down: the book's only crossing of two fingers but the thumb",
    ),
    Defect(
        "broken_chords_b_minor",
        "R",
        0.626,
        0.626,
        "F#4 3 before B4 4 (both alternatives, rising D4 F#4 B4 D5): the book's only 3 to 4 on"
        " a rising fourth, where 136 rising fourths take 2 to 4 and the same piece's way down"
        " takes F#4 2",
    ),
    Defect(
        "arpeggios_common_b_major",
        "RL",
        0.0,
        float("inf"),
        "B-flat major's notes and fingers: a copy of arpeggios_common_bflat_major",
    ),
    Defect(
        "broken_chords_f_major",
        "RL",
        0.0,
        float("inf"),
        "F minor's notes (A-flat) and its first alternative's fingers: a copy of broken_chords_f_minor",
    ),
)


def piece_match(paths, size="M", defects=()) -> dict[str, tuple[int, int]]:
    """Per hand: (matching notes, fingered notes) of the plan of one piece against the
    alternative fingerings ``paths`` of its notes, each hand against the alternative it
    agrees with best (the "highest match rate" of Nakamura et al. 2020), the notes the
    ``defects`` cover left out. The plan is made from the notes alone, without the
    fingers the files write."""
    alternatives = [read_pig(p) for p in paths]
    plan = plan_fingering(chords_of([replace(p.note, finger=0) for p in alternatives[0]]), size)
    counts = [
        match_counts(plan, ref, frozenset(p for p in ref if any(d.covers(p) for d in defects))) for ref in alternatives
    ]
    return {hand: max((c[hand] for c in counts), key=lambda ht: ht[0] / max(ht[1], 1)) for hand in ("R", "L")}


def category_of(piece: str) -> str:
    return next(c for c in CATEGORIES if piece.startswith(c))


def held_out(piece: str) -> bool:
    """Is this Beringer piece (``arpeggios_dom7_aflat``, ``scales_a_major``) on a key
    held out of the tuning (HELD_OUT_ROOTS)?"""
    words = piece.removeprefix(category_of(piece)).split("_")
    return bool(HELD_OUT_ROOTS & set(words[1:3]))


def defects_of(piece: str, defects=KNOWN_DEFECTS) -> tuple[Defect, ...]:
    """The ``defects`` of the Beringer piece named ``piece``."""
    return tuple(d for d in defects if d.piece == piece)


def corpus_match_rates(fingering_dir, size="M", pieces=None, defects=()) -> dict[tuple[str, str], tuple[int, int]]:
    """(category, hand) -> (matching notes, fingered notes) over a folder of PIG files
    (see beringer_pieces and piece_match), or over the ``pieces`` of it named; without
    the notes ``defects`` (such as KNOWN_DEFECTS) cover."""
    totals: dict[tuple[str, str], list[int]] = {}
    for piece, paths in beringer_pieces(fingering_dir).items():
        if pieces is not None and piece not in pieces:
            continue
        for hand, (hits, total) in piece_match(paths, size, defects_of(piece, defects)).items():
            entry = totals.setdefault((category_of(piece), hand), [0, 0])
            entry[0] += hits
            entry[1] += total
    return {k: (h, t) for k, (h, t) in totals.items()}
