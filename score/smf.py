"""Read a Standard MIDI File into raw per-track events, with exact times in seconds.

This is the only module that talks to mido. It knows nothing of hands or chords: it
pairs note-ons with note-offs, follows programs and pedals per channel, and converts
ticks to seconds through the whole tempo map (or SMPTE time code).
"""

from collections.abc import Callable
from dataclasses import dataclass

import mido
import numpy as np

from .constants import MAX_NOTES, MAX_ONSETS_PER_TICK
from .errors import MidiImportError
from .files import read_input
from .model import Pedal, TempoChange
from .tempo import tempo_map

DRUM_CHANNEL = 9  # General MIDI channel 10
PIANO_PROGRAMS = range(0, 8)  # GM 1-8: the piano family (acoustic, electric, harpsichord, clavinet)
PEDAL_CONTROLLERS: dict[int, Pedal] = {64: "sustain", 66: "sostenuto", 67: "soft"}
PEDAL_DOWN = 64  # CC value >= 64 is "on" (MIDI 1.0 spec, switch controllers)


@dataclass(frozen=True, slots=True)
class RawNote:
    pitch: int
    start_tick: int
    end_tick: int
    velocity: int
    track: int
    channel: int


@dataclass(frozen=True, slots=True)
class RawPedal:
    pedal: Pedal
    start_tick: int
    end_tick: int
    track: int
    channel: int


@dataclass(frozen=True)
class RawFile:
    smf_type: int
    ticks_per_beat: int  # 0 for SMPTE files
    track_names: tuple[str, ...]
    notes: tuple[RawNote, ...]
    pedals: tuple[RawPedal, ...]
    programs: tuple[tuple[int, int, int], ...]  # (tick, channel, program), time order
    tempo_map: tuple[TempoChange, ...]
    to_seconds: Callable[[object], np.ndarray]  # array of ticks -> array of seconds
    restruck: int  # notes closed early because their key was struck again
    unterminated: int  # notes with no note-off, ended at their track's end
    stray_offs: int  # note-offs with no sounding note


def _open(path) -> mido.MidiFile:
    head = read_input(path, MidiImportError, "a MIDI file", limit=4)
    if head != b"MThd":
        raise MidiImportError(f"{path} is not a MIDI file (it does not start with 'MThd')")
    try:
        # clip=True: tolerate out-of-range data bytes that some writers emit.
        return mido.MidiFile(path, clip=True)
    except EOFError:
        raise MidiImportError(f"{path} is truncated (the file ends inside a track)") from None
    except Exception as exc:  # mido raises many types (ValueError, KeyError, OSError...)
        raise MidiImportError(f"{path} is corrupt: {exc}") from None


def _smpte_seconds_per_tick(division: int):
    raw = division & 0xFFFF
    fps = 256 - (raw >> 8)
    ticks_per_frame = raw & 0xFF
    if fps not in (24, 25, 29, 30) or ticks_per_frame == 0:
        raise MidiImportError(f"invalid SMPTE time division ({fps} fps, {ticks_per_frame} ticks per frame)")
    frame_rate = 30000 / 1001 if fps == 29 else float(fps)  # 29 means 29.97 drop-frame
    return 1.0 / (frame_rate * ticks_per_frame)


def read_smf(path) -> RawFile:
    mid = _open(path)
    if mid.type == 2:
        raise MidiImportError(
            f"{path} is a type 2 MIDI file (independent sequences); only types 0 and 1 hold one performance"
        )
    if mid.type not in (0, 1):
        raise MidiImportError(f"{path} has an unknown MIDI file type {mid.type}")
    if not mid.tracks:
        raise MidiImportError(f"{path} has no tracks")
    division = mid.ticks_per_beat
    if division == 0:
        raise MidiImportError(f"{path} has a time division of 0 ticks per beat")

    notes, pedals, programs, tempo_events = [], [], [], []
    names = []
    restruck = unterminated = stray_offs = 0
    onsets_per_tick: dict[int, int] = {}
    for track_index, track in enumerate(mid.tracks):
        name = ""
        tick = 0
        open_notes: dict[tuple[int, int], tuple[int, int]] = {}  # (channel, pitch) -> (tick, vel)
        pedal_down: dict[tuple[int, Pedal], int] = {}
        for msg in track:
            tick += msg.time
            kind = msg.type
            if kind == "note_on" and msg.velocity > 0:
                key = (msg.channel, msg.note)
                if key in open_notes:  # re-struck before its note-off: the first note ends here
                    t0, v0 = open_notes[key]
                    notes.append(RawNote(msg.note, t0, tick, v0, track_index, msg.channel))
                    restruck += 1
                open_notes[key] = (tick, msg.velocity)
                count = onsets_per_tick.get(tick, 0) + 1
                onsets_per_tick[tick] = count
                if count > MAX_ONSETS_PER_TICK:
                    raise MidiImportError(
                        f"{path} strikes more than {MAX_ONSETS_PER_TICK} notes at one instant (tick {tick}); "
                        "this is not a playable performance"
                    )
            elif kind == "note_off" or kind == "note_on":
                start = open_notes.pop((msg.channel, msg.note), None)
                if start is None:
                    stray_offs += 1
                else:
                    notes.append(RawNote(msg.note, start[0], tick, start[1], track_index, msg.channel))
            elif kind == "control_change" and msg.control in PEDAL_CONTROLLERS:
                key = (msg.channel, PEDAL_CONTROLLERS[msg.control])
                if msg.value >= PEDAL_DOWN:
                    pedal_down.setdefault(key, tick)
                elif key in pedal_down:
                    pedals.append(RawPedal(key[1], pedal_down.pop(key), tick, track_index, key[0]))
            elif kind == "program_change":
                programs.append((tick, msg.channel, msg.program))
            elif kind == "set_tempo":
                tempo_events.append((tick, msg.tempo))
            elif kind == "track_name" and not name:
                name = msg.name.strip()
            if len(notes) > MAX_NOTES:
                raise MidiImportError(f"{path} has more than {MAX_NOTES} notes; refusing to import it")
        for (channel, pitch), (t0, vel) in open_notes.items():
            notes.append(RawNote(pitch, t0, tick, vel, track_index, channel))
            unterminated += 1
        for (channel, pedal), t0 in pedal_down.items():
            pedals.append(RawPedal(pedal, t0, tick, track_index, channel))
        names.append(name)

    if division < 0:  # SMPTE: absolute time, tempo events do not apply
        spt = _smpte_seconds_per_tick(division)
        changes = ()

        def to_seconds(tick_array):
            return np.asarray(tick_array, dtype=np.float64) * spt

        tpb = 0
    else:
        changes, to_seconds = tempo_map(tempo_events, division)
        tpb = division
    programs.sort(key=lambda p: p[0])
    return RawFile(
        smf_type=mid.type,
        ticks_per_beat=tpb,
        track_names=tuple(names),
        notes=tuple(notes),
        pedals=tuple(pedals),
        programs=tuple(programs),
        tempo_map=changes,
        to_seconds=to_seconds,
        restruck=restruck,
        unterminated=unterminated,
        stray_offs=stray_offs,
    )
