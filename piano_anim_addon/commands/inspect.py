"""piano-anim inspect: what the importer makes of a MIDI file or MusicXML score."""

import json
from collections import Counter

from .midi_options import add_midi_arguments, import_options

HELP = "show tracks, notes per hand, duration, tempo changes, pedals and skipped notes of a MIDI file or MusicXML score"


def add_arguments(parser):
    add_midi_arguments(parser)
    parser.add_argument("--json", action="store_true", help="print JSON instead of text")


def summary(perf) -> dict:
    from ..score.musicxml import is_musicxml

    per_hand = Counter(n.hand for n in perf.notes)
    return {
        "file": perf.source,
        "format": "MusicXML" if is_musicxml(perf.source) else "MIDI",
        "smf_type": perf.smf_type,
        "ticks_per_beat": perf.ticks_per_beat or "SMPTE",
        "duration_s": round(perf.duration, 3),
        "hand_assignment": perf.hand_source,
        "notes": {"total": len(perf.notes), "right": per_hand["R"], "left": per_hand["L"]},
        "chords": {
            "right": len(perf.chords["R"]),
            "left": len(perf.chords["L"]),
            "rolled": sum(c.roll != 0 for h in "RL" for c in perf.chords[h]),
        },
        "tracks": [
            {"index": t.index, "name": t.name, "notes": t.notes, "hand": t.hand, "ignored": t.ignored_because}
            for t in perf.tracks
        ],
        "tempo_changes": [
            {"tick": t.tick, "time_s": round(t.seconds, 6), "bpm": round(t.bpm, 3)} for t in perf.tempo_map
        ],
        "pedals": [{"pedal": p.pedal, "start_s": round(p.start, 6), "end_s": round(p.end, 6)} for p in perf.pedals],
        "notices": [{"kind": n.kind, "count": n.count, "message": n.message} for n in perf.notices],
    }


def run(args) -> int:
    from ..score import load_performance

    info = summary(load_performance(args.midi, import_options(args)))
    if args.json:
        print(json.dumps(info, indent=2))
        return 0
    n = info["notes"]
    if info["format"] == "MusicXML":
        print(f"{info['file']}: MusicXML score, {info['duration_s']:.2f} s as played (repeats expanded)")
    else:
        print(
            f"{info['file']}: SMF type {info['smf_type']}, {info['ticks_per_beat']} ticks per beat, "
            f"{info['duration_s']:.2f} s"
        )
    print(f"notes: {n['total']} (right {n['right']}, left {n['left']}); hands from {info['hand_assignment']}")
    c = info["chords"]
    print(f"chord events: right {c['right']}, left {c['left']}, rolled {c['rolled']}")
    print("parts:" if info["format"] == "MusicXML" else "tracks:")
    for t in info["tracks"]:
        why = f"  ignored: {t['ignored']}" if t["ignored"] else ""
        print(f"  {t['index']:>3}  {t['name'] or '(unnamed)':<28} {t['notes']:>6} notes  hand {t['hand']}{why}")
    tempos = info["tempo_changes"]
    shown = ", ".join(f"{t['bpm']:g} bpm at {t['time_s']:.3f} s" for t in tempos[:8])
    print(f"tempo changes: {len(tempos)}" + (f" ({shown}{', ...' if len(tempos) > 8 else ''})" if tempos else ""))
    pedals = Counter(p["pedal"] for p in info["pedals"])
    print("pedal intervals: " + (", ".join(f"{k} {v}" for k, v in sorted(pedals.items())) or "none"))
    for notice in info["notices"]:
        print(f"note: {notice['message']}")
    return 0
