"""What the fingering planner hands to the posing stage."""

from collections import deque
from dataclasses import dataclass, field, replace
from itertools import repeat

from ..score.model import Chord, Note, Notice, Performance

# Flags a FingeredChord can carry, for posing and for reports.
THUMB_UNDER = "thumb_under"  # the thumb passes under a finger to reach this chord
FINGER_OVER = "finger_over"  # a finger (2, 3 or 4) crosses over the thumb
JUMP = "jump"  # fingers out of order with the previous chord: the hand lifts and moves
SUBSTITUTION = "substitution"  # a held key changes finger
RELEASED = "released"  # held keys let go early (more than the hand can hold)
UNPLAYABLE_SPAN = "unplayable_span"  # a span beyond the practical maximum (reported)


@dataclass(frozen=True, slots=True)
class FingeredChord:
    """One chord event of one hand, with every fingertip placed.

    ``fingers`` are 1 (thumb) .. 5 (little finger) for both hands, aligned with
    ``chord.notes``. ``held`` are earlier notes still held down through this chord, with
    the finger holding each. ``finger_x`` is the x (metres, assets.keyboard frame) of the
    fingertips 1..5 while this chord sounds: on their keys for the fingers that play or
    hold, pre-placed for the next chords (paper section 3.2) for the others.
    """

    chord: Chord
    fingers: tuple[int, ...]
    finger_x: tuple[float, float, float, float, float]
    cost: float  # pose cost (with the run preferences) plus the cost of the motion into it
    flags: frozenset[str] = frozenset()
    held: tuple[tuple[Note, int], ...] = ()

    @property
    def instructed(self) -> frozenset[int]:
        return frozenset(self.fingers) | {f for _, f in self.held}


_SET_FIELDS = tuple(getattr(FingeredChord, name).__set__ for name in FingeredChord.__dataclass_fields__)


def fingered_chords(*columns) -> tuple[FingeredChord, ...]:
    """FingeredChords from columns of their fields in order (chord, fingers, finger_x,
    cost, flags, held), made empty and set slot by slot, each slot of all at once (map
    runs the slots' setters without a Python frame a chord): the dataclass's frozen
    __init__ takes several times as long, which tells for the 10,000 chords of a long
    piece."""
    n = len(columns[0])
    if any(len(column) != n for column in columns):
        raise ValueError("fingered_chords: columns of different lengths")
    out = list(map(object.__new__, repeat(FingeredChord, n)))
    for set_slot, column in zip(_SET_FIELDS, columns, strict=True):
        deque(map(set_slot, out, column), maxlen=0)
    return tuple(out)


@dataclass(frozen=True, slots=True)
class HandPlan:
    hand: str
    chords: tuple[FingeredChord, ...]  # in time order

    @property
    def cost(self) -> float:
        return sum(c.cost for c in self.chords)


@dataclass(frozen=True, slots=True)
class Reassignment:
    """A note the planner could not give its hand as written."""

    note: Note  # as written in the performance
    # "moved" (to the other hand, see new_hand), "rolled" (struck a little after the rest
    # of its chord, see played) or "left_out"
    action: str
    reason: str
    new_hand: str = ""
    played: Note | None = None  # the note as the plan plays it (moved or rolled)


@dataclass(frozen=True)
class FingeringPlan:
    hands: dict[str, HandPlan]  # "R" and "L"
    hand_span_cm: float
    reassigned: tuple[Reassignment, ...] = ()
    # one per reassignment, of its action's kind, and one per written finger dropped (fingering.written)
    notices: tuple[Notice, ...] = field(default=())

    def finger_of(self) -> dict[Note, tuple[str, int]]:
        """Every fingered note (as the plan's chords hold it) -> (hand, finger)."""
        return {
            note: (hand, finger)
            for hand, plan in self.hands.items()
            for fc in plan.chords
            for note, finger in zip(fc.chord.notes, fc.fingers)
        }

    def played(self, performance: Performance) -> Performance:
        """``performance`` as this plan plays it: its notes moved to the other hand or
        rolled replaced by the plan's (what the posing and motion stages play)."""
        new = {r.note: r.played for r in self.reassigned if r.played is not None}
        if not new:
            return performance
        notes = sorted((new.get(n, n) for n in performance.notes), key=lambda n: (n.start, n.pitch))
        chords = {hand: tuple(fc.chord for fc in plan.chords) for hand, plan in self.hands.items()}
        return replace(performance, notes=tuple(notes), chords=chords)

    def to_dict(self) -> dict:
        """The whole plan as plain data (the JSON of ``piano-anim finger --format json``)."""

        def chord(fc: FingeredChord):
            return {
                "start": fc.chord.start,
                "end": fc.chord.end,
                "pitches": list(fc.chord.pitches),
                "fingers": list(fc.fingers),
                "roll": fc.chord.roll,
                "held": [[n.pitch, f] for n, f in fc.held],
                "finger_x": list(fc.finger_x),
                "cost": fc.cost,
                "flags": sorted(fc.flags),
            }

        return {
            "hand_span_cm": self.hand_span_cm,
            "hands": {
                hand: {"cost": plan.cost, "chords": [chord(fc) for fc in plan.chords]}
                for hand, plan in self.hands.items()
            },
            "reassigned": [
                {
                    "pitch": r.note.pitch,
                    "start": r.note.start,
                    "hand": r.note.hand,
                    "action": r.action,
                    "new_hand": r.new_hand,
                    "reason": r.reason,
                    "played_start": r.played.start if r.played is not None else None,
                }
                for r in self.reassigned
            ],
            "notices": [n.message for n in self.notices],
        }
