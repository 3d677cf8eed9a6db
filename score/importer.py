"""MIDI file (or MusicXML score, through musicxml_import) -> Performance: filter to piano
notes, assign hands, group chords, apply the user's fixed fingers."""

import re
from bisect import bisect_left, bisect_right
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..assets.keyboard import HIGHEST_PITCH, LOWEST_PITCH, MIDDLE_C, pitch_name
from .chords import group_chords
from .constants import CHORD_TOLERANCE, ROLL_TOLERANCE, UNISON_CONTEXT
from .errors import MidiImportError, OptionsError
from .fixes import FingerFix, apply_fixes
from .hand_split import split_hands
from .model import HANDS, Chord, Hand, Note, Notice, Pedal, PedalInterval, Performance, TrackInfo
from .smf import DRUM_CHANNEL, PIANO_PROGRAMS, read_smf

_RIGHT_NAME = re.compile(r"(^|[^a-z])(right|rh|r\.?h\.?|treble|piano\s*r|rechts|droite|upper)([^a-z]|$)", re.I)
_LEFT_NAME = re.compile(r"(^|[^a-z])(left|lh|l\.?h\.?|bass|piano\s*l|links|gauche|lower)([^a-z]|$)", re.I)


@dataclass(frozen=True)
class ImportOptions:
    """How to read a file. ``hands`` overrides the file: ((kind, number, hand), ...) with
    kind "track" or "channel" (numbers as ``inspect`` prints them: tracks from 0, channels
    from 1); ``split_pitch`` sends notes at or above it to the right hand; ``tracks``
    keeps only these tracks and admits their notes whatever their program; ``fingers``
    fixes the finger (and hand) of single notes (see parse_fixes). For a MusicXML score
    a track is a part (from 1) and a channel a staff (counting every part's staves from 1)."""

    hands: tuple[tuple[str, int, str], ...] = ()
    split_pitch: int | None = None
    tracks: tuple[int, ...] | None = None
    chord_tolerance: float = CHORD_TOLERANCE
    roll_tolerance: float = ROLL_TOLERANCE
    fingers: tuple[FingerFix, ...] = ()


def parse_hands(spec: str) -> dict:
    """'track:1=R,track:2=L' or 'channel:1=R,...' or 'split:60' / 'split:C4' -> ImportOptions fields."""
    spec = spec.strip()
    if spec.lower().startswith("split:"):
        return {"split_pitch": parse_pitch(spec[6:])}
    items = []
    for part in filter(None, (p.strip() for p in spec.split(","))):
        m = re.fullmatch(r"(track|channel):(\d+)=([RLrl])", part)
        if not m:
            raise OptionsError(f"bad hand assignment {part!r}: expected track:N=R|L, channel:N=R|L or split:PITCH")
        items.append((m[1], int(m[2]), m[3].upper()))
    if not items:
        raise OptionsError("empty hand assignment")
    return {"hands": tuple(items)}


_FIX = re.compile(r"(?:([RLrl]):)?([^@=]+)@([0-9.]+)=([1-5])")


def parse_fixes(spec: str) -> tuple[FingerFix, ...]:
    """'R:C4@0.5=1,L:48@1.5=5' (hand optional, pitch a MIDI number or a name, the onset in
    seconds as the file plays it before any tempo scale, the finger 1 thumb .. 5 little)."""
    fixes = []
    for part in filter(None, (p.strip() for p in spec.split(","))):
        m = _FIX.fullmatch(part.replace(" ", ""))
        if not m:
            raise OptionsError(f"bad fixed finger {part!r}: expected [R:|L:]PITCH@SECONDS=FINGER, such as R:C4@1.5=1")
        hand: Hand | None = "R" if m[1] in ("R", "r") else "L" if m[1] else None
        fixes.append(FingerFix(hand, parse_pitch(m[2]), float(m[3]), int(m[4]), part))
    return tuple(fixes)


def parse_import_options(hands="", tracks="", chord_tolerance=CHORD_TOLERANCE, fingers="") -> ImportOptions:
    """ImportOptions from the text of the options: ``hands`` (see parse_hands),
    ``tracks`` ('1,2'; spaces allowed), ``chord_tolerance`` (s) and ``fingers`` (see
    parse_fixes). Empty text: not given."""
    fields = parse_hands(hands) if hands and hands.strip() else {}
    if fingers and fingers.strip():
        fields["fingers"] = parse_fixes(fingers)
    if tracks and tracks.strip():
        try:
            fields["tracks"] = tuple(int(t) for t in tracks.split(",") if t.strip())
        except ValueError:
            fields["tracks"] = ()
        if not fields["tracks"]:
            raise OptionsError(f"tracks must be track numbers separated by commas, not {tracks!r}")
    if not 0 <= chord_tolerance <= 0.5:
        raise OptionsError("the chord tolerance must be between 0 and 0.5 s")
    return ImportOptions(chord_tolerance=chord_tolerance, **fields)


_NAME_TO_PC = {"C": 0, "D": 2, "E": 4, "F": 5, "G": 7, "A": 9, "B": 11}


def parse_pitch(text: str) -> int:
    """MIDI number ('60') or scientific pitch name ('C4', 'F#3', 'Bb2')."""
    text = text.strip()
    if text.isdigit():
        pitch = int(text)
    else:
        m = re.fullmatch(r"([A-Ga-g])([#b]?)(-?\d)", text)
        if not m:
            raise OptionsError(f"not a pitch: {text!r} (use a MIDI number or a name like C4)")
        pitch = (int(m[3]) + 1) * 12 + _NAME_TO_PC[m[1].upper()] + {"#": 1, "b": -1, "": 0}[m[2]]
    if not 0 <= pitch <= 127:
        raise OptionsError(f"pitch {text!r} is outside MIDI's 0-127")
    return pitch


def _program_lookup(programs) -> Callable[[int, int], int]:
    by_channel: dict[int, tuple[np.ndarray, np.ndarray]] = {}
    for ch in {c for _, c, _ in programs}:
        ticks = np.array([t for t, c, _ in programs if c == ch])
        progs = np.array([p for _, c, p in programs if c == ch])
        by_channel[ch] = (ticks, progs)

    def program_at(channel, tick):
        if channel not in by_channel:
            return 0  # GM default: acoustic grand piano
        ticks, progs = by_channel[channel]
        i = np.searchsorted(ticks, tick, side="right") - 1
        return int(progs[i]) if i >= 0 else 0

    return program_at


def _file_hands(raw, kept, options):
    """Hand per kept note from the override or the file itself; None where the file is silent."""
    if options.split_pitch is not None:
        return ["R" if n.pitch >= options.split_pitch else "L" for n in kept], "override"
    if options.hands:
        table = {(kind, num): hand for kind, num, hand in options.hands}
        hands = [table.get(("track", n.track)) or table.get(("channel", n.channel + 1)) for n in kept]
        missing = sum(h is None for h in hands)
        if missing:
            raise MidiImportError(
                f"the hand assignment leaves {missing} notes without a hand; name every track or channel that has notes"
            )
        return hands, "override"
    tracks = sorted({n.track for n in kept})
    named = {
        t: ("R" if _RIGHT_NAME.search(raw.track_names[t]) else "L" if _LEFT_NAME.search(raw.track_names[t]) else None)
        for t in tracks
    }
    if all(named.values()):
        return [named[n.track] for n in kept], "track names"
    for kind, key in (("tracks", lambda n: n.track), ("channels", lambda n: (n.track, n.channel))):
        parts = sorted({key(n) for n in kept})
        if len(parts) == 2:
            mean = {p: np.mean([n.pitch for n in kept if key(n) == p]) for p in parts}
            high = max(parts, key=mean.get)
            return ["R" if key(n) == high else "L" for n in kept], kind
    return None, "automatic split"


def _hand_distance(note, hand, notes, starts, tolerance, window=UNISON_CONTEXT):
    """How far (semitones) ``note``'s key is from the nearest key ``hand`` strikes within
    ``window`` seconds of it, the doubled strike itself apart (inf if none); ``starts``:
    the notes' onsets, sorted."""
    lo, hi = bisect_left(starts, note.start - window), bisect_right(starts, note.start + window)
    near = [
        abs(n.pitch - note.pitch)
        for n in notes[lo:hi]
        if n.hand == hand and not (n.pitch == note.pitch and abs(n.start - note.start) <= tolerance)
    ]
    return min(near, default=float("inf"))


def merge_unisons(notes, tolerance) -> tuple[list[Note], int]:
    """(notes, count): notes of one key struck together (onsets within ``tolerance``: two
    tracks doubling a voice, or both hands' parts meeting on a key) are one note, held to
    the latest end, at the loudest velocity; a key has room for one finger. Where the
    two came from both hands, the hand that plays nearer keys around it keeps it (the
    other would reach into it), the right one on a tie from middle C up."""
    out: list[Note] = []
    merged = 0
    starts = [n.start for n in notes]
    by_key: dict[int, int] = {}  # pitch -> index in out of its latest note
    for n in notes:  # in onset order
        k = by_key.get(n.pitch)
        if k is not None and n.start - out[k].start <= tolerance:
            first = out[k]
            hand = first.hand
            if n.hand != first.hand:
                d = {h: _hand_distance(first, h, notes, starts, tolerance) for h in HANDS}
                hand = min(HANDS, key=lambda h: (d[h], h != ("R" if first.pitch >= MIDDLE_C else "L")))
            keep = first if hand == first.hand else n
            out[k] = Note(
                first.pitch,
                first.start,
                max(first.end, n.end),
                max(first.velocity, n.velocity),
                hand,
                keep.track,
                keep.channel,
                keep.finger or (n.finger if keep is first else first.finger),
            )
            merged += 1
            continue
        by_key[n.pitch] = len(out)
        out.append(n)
    return out, merged


def _merge_intervals(intervals):
    merged = []
    for start, end in sorted(intervals):
        if merged and start <= merged[-1][1]:
            merged[-1][1] = max(merged[-1][1], end)
        else:
            merged.append([start, end])
    return merged


def out_of_range_notice(out_of_range: Counter) -> Notice:
    names = ", ".join(f"{pitch_name(p)} (MIDI {p}) x{c}" for p, c in sorted(out_of_range.items()))
    count = sum(out_of_range.values())
    return Notice("out_of_range", f"{count} notes outside A0-C8 skipped: {names}", count)


def load_performance(path, options: ImportOptions = ImportOptions()) -> Performance:
    """Read a type 0 or 1 MIDI file, or a MusicXML score (.musicxml, .xml, .mxl: by the
    file's content, musicxml.is_musicxml), into a hand-assigned Performance.

    Raises MidiImportError (musicxml.ScoreImportError for a score) with a message for the
    user when the file cannot give one.
    """
    from .musicxml import is_musicxml

    if is_musicxml(path):
        from .musicxml_import import load_score

        return load_score(path, options).performance
    raw = read_smf(path)
    notices: list[Notice] = []
    program_at = _program_lookup(raw.programs)
    n_tracks = len(raw.track_names)
    if options.tracks is not None:
        bad = [t for t in options.tracks if not 0 <= t < n_tracks]
        if bad:
            raise MidiImportError(f"{path} has tracks 0-{n_tracks - 1}; there is no track {bad[0]}")

    ignored: dict[int, Counter] = {t: Counter() for t in range(n_tracks)}
    programs_ignored: dict[int, set] = {t: set() for t in range(n_tracks)}
    kept = []
    out_of_range: Counter[int] = Counter()
    for note in raw.notes:
        if options.tracks is not None:
            if note.track not in options.tracks:
                ignored[note.track]["not selected"] += 1
                continue
        elif note.channel == DRUM_CHANNEL:
            ignored[note.track]["drums (channel 10)"] += 1
            continue
        elif (program := program_at(note.channel, note.start_tick)) not in PIANO_PROGRAMS:
            ignored[note.track]["non-piano program"] += 1
            programs_ignored[note.track].add(program + 1)  # GM numbers programs from 1
            continue
        if not LOWEST_PITCH <= note.pitch <= HIGHEST_PITCH:
            out_of_range[note.pitch] += 1
            continue
        kept.append(note)

    # A file that names its hand tracks plays only those; the rest is accompaniment.
    if options.tracks is None and not options.hands:
        hand_named = {
            n.track
            for n in kept
            if _RIGHT_NAME.search(raw.track_names[n.track]) or _LEFT_NAME.search(raw.track_names[n.track])
        }
        if hand_named:
            for note in kept:
                if note.track not in hand_named:
                    ignored[note.track]["not a hand track (the file names its hand tracks)"] += 1
            kept = [n for n in kept if n.track in hand_named]

    for track, reasons in ignored.items():
        if programs_ignored[track]:
            listed = ", ".join(map(str, sorted(programs_ignored[track])))
            reasons[f"non-piano program (GM {listed})"] = reasons.pop("non-piano program")
        for reason, count in reasons.items():
            name = raw.track_names[track] or "unnamed"
            notices.append(Notice("ignored", f"track {track} ({name}): {count} notes ignored: {reason}", count))
    if out_of_range:
        notices.append(out_of_range_notice(out_of_range))
    if not kept:
        why = "; ".join(n.message for n in notices) or "the file has no notes"
        raise MidiImportError(f"{path} has no piano notes to play ({why})")

    for count, kind, text in (
        (raw.restruck, "restruck", "notes re-struck before their note-off (closed at the new strike)"),
        (raw.unterminated, "unterminated", "notes with no note-off (ended at their track's end)"),
        (raw.stray_offs, "stray_off", "note-offs with no sounding note (ignored)"),
        (sum(n.start_tick == n.end_tick for n in kept), "zero_length", "zero-length notes (kept, as a bare strike)"),
    ):
        if count:
            notices.append(Notice(kind, f"{count} {text}", count))

    starts = raw.to_seconds([n.start_tick for n in kept])
    ends = raw.to_seconds([n.end_tick for n in kept])
    hands, hand_source = _file_hands(raw, kept, options)
    if hands is None:
        hands = split_hands([n.pitch for n in kept], starts, ends, options.chord_tolerance)
    notes = sorted(
        (
            Note(n.pitch, float(s), float(e), n.velocity, h, n.track, n.channel)
            for n, s, e, h in zip(kept, starts, ends, hands)
        ),
        key=lambda n: (n.start, n.pitch, n.hand),
    )
    # Pedals count on the channels that play piano notes, from whichever track sends them.
    piano_channels = {n.channel for n in kept}
    played = [p for p in raw.pedals if p.channel in piano_channels]
    seconds = raw.to_seconds([t for p in played for t in (p.start_tick, p.end_tick)])
    pedal_spans: dict[Pedal, list] = {}
    for i, p in enumerate(played):
        pedal_spans.setdefault(p.pedal, []).append((float(seconds[2 * i]), float(seconds[2 * i + 1])))
    return finish_performance(
        notes,
        pedal_spans,
        {t: (raw.track_names[t], "; ".join(ignored[t])) for t in range(n_tracks)},
        notices,
        options,
        tempo_map=raw.tempo_map,
        hand_source=hand_source,
        source=str(path),
        ticks_per_beat=raw.ticks_per_beat,
        smf_type=raw.smf_type,
    )


def finish_performance(notes, pedal_spans, tracks, notices, options, **fields) -> Performance:
    """The Performance of hand-assigned ``notes`` (sorted by onset): unisons merged, the
    fixed fingers applied, chords grouped. ``pedal_spans``: pedal -> [(start, end) s];
    ``tracks``: index -> (name, why its notes were ignored); ``fields``: the rest of the
    Performance's."""
    notes, doubled = merge_unisons(notes, options.chord_tolerance)
    if doubled:
        notices.append(
            Notice(
                "unison",
                f"{doubled} doubled notes (a key struck twice at once, by two tracks or "
                "both hands' parts) played as one",
                doubled,
            )
        )
    notes = apply_fixes(notes, options.fingers)
    pedals = [
        PedalInterval(pedal, start, end)
        for pedal, spans in pedal_spans.items()
        for start, end in _merge_intervals(spans)
    ]
    pedals.sort(key=lambda p: (p.start, p.pedal))

    track_hands: dict[int, set] = {}
    counts: Counter[int] = Counter()
    for n in notes:
        track_hands.setdefault(n.track, set()).add(n.hand)
        counts[n.track] += 1
    track_info = tuple(
        TrackInfo(
            t,
            name,
            counts[t],
            "+".join(sorted(track_hands[t], reverse=True)) if t in track_hands else "-",
            ignored if t not in track_hands else "",
        )
        for t, (name, ignored) in tracks.items()
    )
    chords: dict[str, tuple[Chord, ...]] = {
        h: group_chords(notes, h, options.chord_tolerance, options.roll_tolerance) for h in HANDS
    }
    return Performance(
        notes=tuple(notes),
        chords=chords,
        pedals=tuple(pedals),
        tracks=track_info,
        notices=tuple(notices),
        chord_tolerance=options.chord_tolerance,
        **fields,
    )
