"""The immutable data model that flows from the MIDI importer to every later stage."""

from dataclasses import dataclass
from typing import Literal

from .constants import CHORD_TOLERANCE

Hand = Literal["R", "L"]
HANDS: tuple[Hand, Hand] = ("R", "L")
Pedal = Literal["sustain", "sostenuto", "soft"]


@dataclass(frozen=True, slots=True)
class Note:
    pitch: int  # MIDI number, 21 (A0) .. 108 (C8)
    start: float  # seconds
    end: float  # seconds, >= start
    velocity: int  # 1 .. 127
    hand: Hand
    track: int  # index of the source track in the file
    channel: int  # 0-based MIDI channel
    finger: int = 0  # written in the score or fixed by the user (1 thumb .. 5 little); 0: the planner chooses

    @property
    def duration(self) -> float:
        return self.end - self.start


@dataclass(frozen=True, slots=True)
class Chord:
    """Notes of one hand struck together (onsets within the chord tolerance).

    ``notes`` are in pitch order. A rolled chord (onsets spread up to the roll tolerance,
    in pitch order) has ``roll`` = +1 (upwards) or -1 (downwards); 0 means struck at once.
    ``continues``: the upper part of a chord the fingering rolls because the hand cannot
    span it, struck just after the hand's previous chord (its lower part), as part of it.
    """

    hand: Hand
    notes: tuple[Note, ...]
    roll: int = 0
    continues: bool = False

    @property
    def start(self) -> float:
        return min(n.start for n in self.notes)

    @property
    def end(self) -> float:
        return max(n.end for n in self.notes)

    @property
    def pitches(self) -> tuple[int, ...]:
        return tuple(n.pitch for n in self.notes)


@dataclass(frozen=True, slots=True)
class PedalInterval:
    pedal: Pedal
    start: float
    end: float


@dataclass(frozen=True, slots=True)
class TempoChange:
    tick: int
    seconds: float
    tempo: int  # microseconds per beat

    @property
    def bpm(self) -> float:
        return 60_000_000 / self.tempo


@dataclass(frozen=True, slots=True)
class TrackInfo:
    index: int
    name: str
    notes: int  # notes kept from this track
    hand: str  # "R", "L", "R+L" (split) or "-" (ignored)
    ignored_because: str = ""


@dataclass(frozen=True, slots=True)
class Notice:
    """Something the importer left out or decided, for the user to read."""

    kind: str  # e.g. "out_of_range", "drums", "non_piano", "unterminated", "split"
    message: str
    count: int = 1


@dataclass(frozen=True)
class Performance:
    notes: tuple[Note, ...]  # sorted by (start, pitch)
    chords: dict[str, tuple[Chord, ...]]  # per hand, in time order
    pedals: tuple[PedalInterval, ...]
    tempo_map: tuple[TempoChange, ...]
    tracks: tuple[TrackInfo, ...]
    notices: tuple[Notice, ...] = ()
    hand_source: str = ""  # how hands were assigned: "tracks", "channels", "override", "split"
    source: str = ""
    ticks_per_beat: int = 0
    smf_type: int = 1
    chord_tolerance: float = CHORD_TOLERANCE  # s: what ``chords`` were grouped with; the fingering uses it too

    @property
    def duration(self) -> float:
        return max((n.end for n in self.notes), default=0.0)

    def hand_notes(self, hand: Hand) -> tuple[Note, ...]:
        return tuple(n for n in self.notes if n.hand == hand)
