"""Is the performance played correctly? Checked in the evaluated Blender scene (after IK).

    .venv/bin/python scripts/evaluate_performance.py FILE.mid [FILE.mid ...]
    .venv/bin/python scripts/evaluate_performance.py --all          # the shared MIDI files and our studies
    .venv/bin/python scripts/evaluate_performance.py --studies      # our studies only (tests/data/studies)
    .venv/bin/python scripts/evaluate_performance.py --scores [DIR] # real piano scores of music21's corpus
    .venv/bin/python scripts/evaluate_performance.py OUT.blend      # a saved scene (piano-anim animate -o)
    options: --hand-size M  --fps 30  --no-optimise  --json OUT.json  --grid-step 1  --subframes 4  --details

Each file is animated with ``piano_anim.blender.performance.load`` (the whole pipeline, as
the add-on runs it) in an empty scene and measured by ``piano_anim.blender.evaluate``,
whose docstring defines every measure (pad on key at the onset, mid-note and through the
hold; per-frame key-press precision, recall and F1, exact and with 50 ms tolerance; keys
down without a note; pads sunk into keys, own and other; palms; pads of a hand; joint
limits; keys moving with no finger on them; anticipation; jerk; fast frames, target jumps,
fast turns; notes the plan marks as not holdable). Prints one row per file, totals per
collection and overall, and whether each of issue 17's targets is reached; ``--json``
writes every report with its derived figures (benchmarks/evaluation_page.py reads it).
"""

import argparse
import glob
import importlib.util
import json
import os
import sys
from dataclasses import asdict

from piano_anim.blender.evaluate import (  # noqa: F401  (the tests use these through this script)
    MIN_PALM_CLEARANCE,
    MIN_SHARE,
    MIN_TIP_DISTANCE,
    FileReport,
    _Sampler,
    animate_file,
    evaluate_blend,
    evaluate_file,
    evaluate_loaded,
    figures,
)
from piano_anim.blender.evaluate_character import evaluate_character  # noqa: F401  (tests/test_character.py)

HERE = os.path.dirname(os.path.abspath(__file__))
SHARED = os.path.normpath(os.path.join(HERE, "..", "..", "shared", "data"))
STUDIES = os.path.normpath(os.path.join(HERE, "..", "tests", "data", "studies"))


# Real piano scores (MusicXML) of music21's corpus: a prelude, a sonata movement, ornamented
# C. P. E. Bach, a rag's leaps, polonaises (one in tremolos), free atonality. Not shipped with
# piano-anim (the encodings have their own licences): `pip install music21`, or give the corpus.
REAL_SCORES = (
    "bach/bwv846.mxl",
    "mozart/k545/movement1_exposition.mxl",
    "cpebach/h186.mxl",
    "joplin/maple_leaf_rag.mxl",
    "schumann_clara/polonaise_op1n1.mxl",
    "schumann_clara/polonaise_op1n4.mxl",
    "schoenberg/opus19/movement2.mxl",
)


def score_files(corpus=""):
    """REAL_SCORES in ``corpus`` (a music21/corpus folder; "": the installed music21's)."""
    if not corpus:
        spec = importlib.util.find_spec("music21")
        if spec is None or not spec.submodule_search_locations:
            sys.exit("--scores needs music21's corpus: pip install music21, or give its corpus folder")
        corpus = os.path.join(list(spec.submodule_search_locations)[0], "corpus")
    return [os.path.join(corpus, name) for name in REAL_SCORES]


def shared_files():
    return sorted(glob.glob(os.path.join(SHARED, "**", "*.mid"), recursive=True))


def study_files():
    return sorted(glob.glob(os.path.join(STUDIES, "*.mid")))


def collection(path):
    base = os.path.basename(path)
    if os.path.dirname(os.path.abspath(path)) == STUDIES:
        return "studies"
    if "beringer" in path:
        for kind in ("arpeggios", "broken_chords", "scales"):
            if base.startswith(kind):
                return f"Beringer {kind.replace('_', ' ')}"
        return "Beringer"
    if "pianobooster" in path:
        return "Piano Booster"
    if "pianoplayer" in path:
        return "pianoplayer"
    if "corpus" in path and path.endswith(REAL_SCORES):
        return "music21 scores"
    return "other"


def report_json(r: FileReport) -> dict:
    """A report as --json writes it: its fields, ``share`` and its derived figures."""
    return {**asdict(r), "share": r.share, **r.figures()}


def _mm(v):
    return "-" if v == float("inf") else f"{v:.1f}"


COLUMNS = (
    f"{'notes':>6s} {'onset':>7s} {'mid':>7s} {'hold':>7s} {'unhld':>5s} {'P':>6s} {'R':>6s} {'F1':>6s} "
    f"{'R50':>6s} {'F1_50':>6s} {'keyNoN':>6s} {'alone':>5s} {'sinkO':>5s} {'sinkX':>5s} {'sinkmm':>6s} "
    f"{'limit':>5s} {'tipmm':>6s} {'LRmm':>6s} {'palmmm':>6s} {'leadms':>6s} {'jerkT':>6s} {'jerkW':>6s} "
    f"{'fast':>5s} {'jumps':>5s} {'turns':>5s}"
)


def _row(rs):
    g = figures(rs)
    sink = sum(r.sink_samples for r in rs)
    other = sum(r.sink_other_key for r in rs)
    return (
        f"{sum(r.notes for r in rs):6d} {g['onset_share']:7.2%} {g['mid_share']:7.2%} {g['hold_share']:7.2%} "
        f"{sum(r.not_holdable for r in rs):5d} {g['key_precision_exact']:6.3f} {g['key_recall_exact']:6.3f} "
        f"{g['key_f1_exact']:6.3f} {g['key_recall_50ms']:6.3f} {g['key_f1_50ms']:6.3f} "
        f"{sum(r.keys_without_note for r in rs):6d} {sum(r.keys_moving_alone for r in rs):5d} "
        f"{sink - other:5d} {other:5d} {max(r.max_sink_mm for r in rs):6.1f} {sum(r.limit_samples for r in rs):5d} "
        f"{_mm(min(r.min_tip_distance_mm for r in rs)):>6s} {_mm(min(r.min_between_hands_mm for r in rs)):>6s} "
        f"{_mm(min(r.min_palm_clearance_mm for r in rs)):>6s} {g['median_lead_ms']:6.0f} "
        f"{g['jerk_tip_rms']:6.0f} {g['jerk_wrist_rms']:6.0f} {sum(r.fast_frames for r in rs):5d} "
        f"{sum(r.target_jumps for r in rs):5d} {sum(r.fast_turns for r in rs):5d}"
    )


def targets(rs) -> list:
    """Issue 17's targets over reports ``rs``: (what, figure, reached)."""
    g = figures(rs)
    tip = min(r.min_tip_distance_mm for r in rs)
    palm = min(r.min_palm_clearance_mm for r in rs)
    return [
        ("pad on key at the onset", f"{g['onset_share']:.2%}", g["onset_share"] >= MIN_SHARE),
        ("pad on key at mid-note", f"{g['mid_share']:.2%}", g["mid_share"] >= MIN_SHARE),
        (
            "pad on key at mid-note, holdable notes",
            f"{g['mid_holdable_share']:.2%}",
            g["mid_holdable_share"] >= MIN_SHARE,
        ),
        ("pad on key through the hold", f"{g['hold_share']:.2%}", g["hold_share"] >= MIN_SHARE),
        ("key recall with 50 ms tolerance", f"{g['key_recall_50ms']:.3f}", g["key_recall_50ms"] >= 0.995),
        (
            "... notes not holdable due until their key rises",
            f"{g['key_recall_50ms_plan']:.3f}",
            g["key_recall_50ms_plan"] >= 0.995,
        ),
        ("key F1 exact", f"{g['key_f1_exact']:.3f}", g["key_f1_exact"] >= 0.95),
        (
            "... notes not holdable due until their key rises",
            f"{g['key_f1_exact_plan']:.3f}",
            g["key_f1_exact_plan"] >= 0.95,
        ),
        (
            "keys down without a note",
            str(sum(r.keys_without_note for r in rs)),
            not any(r.keys_without_note for r in rs),
        ),
        ("pad samples > 2 mm into a key", str(sum(r.sink_samples for r in rs)), not any(r.sink_samples for r in rs)),
        ("lowest palm above the key tops (mm)", _mm(palm), palm >= MIN_PALM_CLEARANCE),
        ("closest pads of a hand (mm)", _mm(tip), tip >= MIN_TIP_DISTANCE),
        ("joint samples beyond limits", str(sum(r.limit_samples for r in rs)), not any(r.limit_samples for r in rs)),
        ("key samples moving with no finger", str(sum(r.keys_moving_alone for r in rs)), True),
    ]


def print_table(reports, out=sys.stdout):
    print(f"{'file':40s} {COLUMNS} {'s':>5s}", file=out)
    for r in reports:
        print(f"{os.path.basename(r.path)[:40]:40s} {_row([r])} {sum(r.seconds.values()):5.1f}", file=out)
    print(file=out)
    groups: dict = {}
    for r in reports:
        groups.setdefault(collection(r.path), []).append(r)
    groups["all"] = list(reports)
    print(f"{'collection':34s} {'files':>5s} {COLUMNS}", file=out)
    for name, rs in groups.items():
        print(f"{name:34s} {len(rs):5d} {_row(rs)}", file=out)
    print(file=out)
    for name, rs in groups.items():
        line = "; ".join(f"{what} {fig}{'' if ok else ' (NOT REACHED)'}" for what, fig, ok in targets(rs))
        print(f"{name}: {line}", file=out)


def _details(rep):
    err = sys.stderr
    for fn in rep.failed_notes:
        print("   onset", fn, file=err)
    for fh in rep.failed_holds:
        print("   hold ", fh, file=err)
    for sk in rep.sinks[:6]:
        print("   sink ", sk, file=err)
    print("   closest pads", f"{rep.min_tip_distance_mm:.1f} mm", rep.min_tip_pair, file=err)
    print("   lowest palm", f"{rep.min_palm_clearance_mm:.1f} mm", rep.min_palm_at, file=err)
    if rep.limit_worst:
        print("   worst joint", rep.limit_worst, file=err)
    if rep.keys_without_note_pitches:
        print("   keys down without a note:", rep.keys_without_note_pitches, file=err)
    if rep.keys_moving_alone_pitches:
        print("   keys moving alone:", rep.keys_moving_alone_pitches, "first", rep.keys_moving_alone_at, file=err)
    if rep.not_holdable_reasons:
        print("   not holdable:", rep.not_holdable_reasons, file=err)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("files", nargs="*")
    ap.add_argument(
        "--all", action="store_true", help="every shared MIDI file (../shared/data/**/*.mid) and the studies"
    )
    ap.add_argument("--studies", action="store_true", help="our studies (tests/data/studies/*.mid)")
    ap.add_argument(
        "--scores", nargs="?", const="", metavar="DIR", help="real piano scores of music21's corpus (REAL_SCORES)"
    )
    ap.add_argument("--hand-size", default="M")
    ap.add_argument("--fps", type=int, default=30)
    ap.add_argument("--grid-step", type=int, default=1, help="frames between grid samples")
    ap.add_argument("--subframes", type=int, default=4, help="grid samples a grid step")
    ap.add_argument("--no-optimise", action="store_true", help="skip the key-pose optimisation (faster)")
    ap.add_argument("--json", help="write the reports here")
    ap.add_argument("--details", action="store_true", help="print failed notes, sinks and limits per file")
    args = ap.parse_args(argv)
    files = (
        list(args.files)
        + (shared_files() if args.all else [])
        + (study_files() if args.all or args.studies else [])
        + (score_files(args.scores) if args.scores is not None else [])
    )
    if not files:
        ap.error("give MIDI files, --all, --studies or --scores")
    reports = []
    for path in files:
        if path.endswith(".blend"):
            rep = evaluate_blend(path, args.grid_step, args.subframes)
        else:
            rep = evaluate_file(path, args.hand_size, args.fps, args.grid_step, not args.no_optimise, args.subframes)
        reports.append(rep)
        g = rep.figures()
        print(
            f"{os.path.basename(path)}: onset {rep.correct}/{rep.notes} {rep.failures or ''} "
            f"hold {g['hold_share']:.2%} F1 {g['key_f1_exact']:.3f} R50 {g['key_recall_50ms']:.3f} "
            f"keys-without-note {rep.keys_without_note} alone {rep.keys_moving_alone} sink {rep.sink_samples} "
            f"limit {rep.limit_samples} ({sum(rep.seconds.values()):.1f} s)",
            file=sys.stderr,
            flush=True,
        )
        if args.details:
            _details(rep)
    print_table(reports)
    if args.json:
        with open(args.json, "w") as fh:
            json.dump([report_json(r) for r in reports], fh, indent=1, default=str)
    return reports


if __name__ == "__main__":
    main()
