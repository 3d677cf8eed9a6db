"""piano-anim finger: choose a finger for every note and write the plan (or the fingered score)."""

import json
import sys
from pathlib import Path

from .midi_options import add_hand_size_argument, add_midi_arguments, import_options

HELP = (
    "Choose a finger for every note (MIDI, MusicXML or PIG in) and write PIG or JSON, or the score "
    "with its fingers (-o OUT.musicxml or .mxl), optionally a chart"
)
SCORE_SUFFIXES = (".musicxml", ".xml", ".mxl")  # score.musicxml.SUFFIXES, without loading the score package


def add_arguments(parser):
    add_midi_arguments(parser)  # the file may also be a PIG .txt file: its notes are fingered, its fingers kept
    parser.add_argument(
        "-o",
        "--output",
        type=Path,
        help="where to write (default: standard output); OUT.musicxml, OUT.xml or OUT.mxl for a MusicXML "
        "input: the same score with every played note's finger written in it",
    )
    parser.add_argument(
        "--format",
        choices=("pig", "json"),
        default="pig",
        help="pig: one line per note; json: the full plan with idle-finger positions",
    )
    add_hand_size_argument(parser)
    parser.add_argument("--chart", type=Path, help="also draw a piano roll with fingers to this PNG")
    parser.add_argument(
        "--solver",
        default="dp",
        metavar="dp|dijkstra",
        help="dp (fast) or dijkstra (networkx, the paper's reference)",
    )


def _read(args, score_out: bool):
    """The chords per hand of the file, the importer's notices (none for PIG) and, for a
    fingered score to write, the score as read (musicxml_import.ScoreImport)."""
    import dataclasses

    from ..fingering.evaluate import chords_of
    from ..fingering.pig import read_pig
    from ..score import OptionsError, load_performance
    from ..score.fixes import apply_fixes
    from ..score.musicxml import is_musicxml

    path = Path(args.midi)
    options = import_options(args)
    if path.suffix.lower() == ".txt":
        if score_out:
            raise OptionsError("a fingered score needs a MusicXML input; a PIG file is written as PIG or JSON")
        notes = sorted((dataclasses.replace(p.note, finger=p.finger) for p in read_pig(path)), key=lambda n: n.start)
        return chords_of(apply_fixes(notes, options.fingers), args.chord_tolerance), (), None
    if score_out:
        if not is_musicxml(path):
            raise OptionsError(f"a fingered score needs a MusicXML input; {path.name} is read as MIDI")
        from ..score.musicxml_import import load_score

        imported = load_score(path, options)
        return imported.performance.chords, imported.performance.notices, imported
    perf = load_performance(path, options)
    return perf.chords, perf.notices, None


def run(args) -> int:
    from ..fingering.pig import plan_to_pig
    from ..fingering.planner import SOLVERS, plan_fingering
    from ..notices import log_notices
    from ..score import OptionsError

    if args.solver not in SOLVERS:  # checked here: the solvers' module loads networkx
        raise OptionsError(f"the solver must be {' or '.join(sorted(SOLVERS))}, not {args.solver!r}")
    score_out = args.output is not None and args.output.suffix.lower() in SCORE_SUFFIXES
    chords, notices, imported = _read(args, score_out)
    plan = plan_fingering(chords, args.hand_size, args.solver, args.chord_tolerance)
    if imported is not None:
        from ..score.fingered_score import mark_fingers, write_score, written_fingers

        changed = mark_fingers(imported, written_fingers(plan))
        write_score(imported, args.output)
        print(f"wrote {args.output}: {changed} notes' fingerings added or changed")
    else:
        text = plan_to_pig(plan) if args.format == "pig" else json.dumps(plan.to_dict(), indent=1)
        if args.output:
            args.output.write_text(text)
        else:
            sys.stdout.write(text)
    if args.chart:
        from ..fingering.chart import write_chart

        write_chart(plan, args.chart, title=Path(args.midi).name)
    log_notices(notices + plan.notices, "in the output's notices" if args.format == "json" and not imported else "")
    return 0
