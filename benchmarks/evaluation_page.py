"""Regenerate the figures table of docs/evaluation.md (between its GENERATED markers).

    .venv/bin/python benchmarks/evaluation_page.py                       # everything (about 30 min on 2 cores)
    .venv/bin/python benchmarks/evaluation_page.py --reports OUT.json [SCORES.json]  # reuse evaluate_performance.py --json
    .venv/bin/python benchmarks/evaluation_page.py --print               # print the table, leave the page

Figures: fingering against Beringer & Dunhill (closest published alternative), the automatic
hand split against the files' hands, the wrist optimisation on the paper's 28-chord excerpt,
and the performance measured in the evaluated Blender scene (scripts/evaluate_performance.py,
the measures defined in piano_anim.blender.evaluate) over every shared MIDI file, over our
studies (tests/data/studies), with a row for each study, and over the real scores of
music21's corpus where a report has them (``evaluate_performance.py --scores``).
"""

import argparse
import datetime
import json
import os
import platform
import sys
from pathlib import Path

from hand_split_accuracy import measure as hand_split_totals
from synthetic import SHARED_DATA

from piano_anim import pipeline
from piano_anim.assets.hand_size import hand_size
from piano_anim.fingering.evaluate import KNOWN_DEFECTS, corpus_match_rates
from piano_anim.fingering.model import HandPlan
from piano_anim.posing.plan import pose_hand

REPO = Path(__file__).resolve().parent.parent
PAGE = REPO / "docs" / "evaluation.md"
BEGIN = "<!-- BEGIN GENERATED: benchmarks/evaluation_page.py -->"
END = "<!-- END GENERATED -->"
SIZE = hand_size("M")
EXCERPT = "midi/pianoplayer/test_chords.mid"  # the paper's report: the first 28 right-hand chords

sys.path.insert(0, str(REPO / "scripts"))


def _pct(a, b):
    return f"{100 * a / b:.2f}%" if b else "-"


def fingering_rows():
    """Per category, every note of the book and without its known defects (fingering.evaluate.KNOWN_DEFECTS)."""
    book = SHARED_DATA / "beringer" / "fingering"
    rates, kept = corpus_match_rates(book, SIZE), corpus_match_rates(book, SIZE, defects=KNOWN_DEFECTS)
    rows = []
    for category in sorted({c for c, _ in rates}):
        r, l, kr, kl = (table.get((category, hand), (0, 0)) for table in (rates, kept) for hand in ("R", "L"))
        rows.append(
            (
                f"fingering = Beringer & Dunhill, {category.replace('_', ' ')} (R / L; without the book's known defects)",
                f"{_pct(*r)} / {_pct(*l)} ({_pct(*kr)} / {_pct(*kl)})",
            )
        )
    return rows


def hand_split_row():
    totals = hand_split_totals(SHARED_DATA)
    ok, n = sum(v[0] for v in totals.values()), sum(v[1] for v in totals.values())
    return ("automatic hand split = the files' hands", f"{_pct(ok, n)} of {n:,} notes")


def excerpt_row():
    options = pipeline.Options(hand_size=SIZE)
    chords = pipeline.run(SHARED_DATA / EXCERPT, options, until="fingering").fingering.hands["R"].chords
    poses = pose_hand(HandPlan("R", chords[:28]), SIZE)
    before, after = poses.cost_before.total, poses.cost_after.total
    return (
        "wrist optimisation, the paper's 28-chord excerpt: motion cost",
        f"-{_pct(before - after, before)} (paper: -22%)",
    )


def played_reports(paths):
    if paths:
        return [r for path in paths for r in json.loads(Path(path).read_text())]
    from evaluate_performance import evaluate_file, report_json, shared_files, study_files

    return [report_json(evaluate_file(f)) for f in shared_files() + study_files()]


def _summed(reports):
    """The reports' figures together (evaluate.figures over their JSON)."""
    from piano_anim.blender.evaluate import FileReport, figures

    fields = {f for f in FileReport.__dataclass_fields__}
    return figures([FileReport(**{k: v for k, v in r.items() if k in fields}) for r in reports])


def played_rows(reports, label):
    n = sum(r["notes"] for r in reports)
    g = _summed(reports)

    def total(key):
        return sum(r[key] for r in reports)

    def least(key):
        return min(r[key] for r in reports)

    sink = total("sink_samples")
    return [
        (
            f"{label} ({len(reports)} files, {n:,} notes): pad on key at the onset; mid-note; through the hold",
            f"{g['onset_share']:.2%}; {g['mid_share']:.2%}; {g['hold_share']:.2%}",
        ),
        (
            f"{label}: pad on key at mid-note, holdable notes (those not marked not holdable)",
            f"{g['mid_holdable_share']:.2%}" if all("mid_holdable_ok" in r for r in reports) else "-",
        ),
        (
            f"{label}: key-press precision / recall / F1, exact; recall / F1 with 50 ms",
            f"{g['key_precision_exact']:.3f} / {g['key_recall_exact']:.3f} / {g['key_f1_exact']:.3f}; "
            f"{g['key_recall_50ms']:.3f} / {g['key_f1_50ms']:.3f}",
        ),
        (
            f"{label}: the same, the notes not holdable due down until their key rises",
            f"{g['key_precision_exact']:.3f} / {g['key_recall_exact_plan']:.3f} / {g['key_f1_exact_plan']:.3f}; "
            f"{g['key_recall_50ms_plan']:.3f} / {g['key_f1_50ms_plan']:.3f}",
        ),
        (
            f"{label}: keys that start rising before their note's end (the motion's count)",
            f"{total('released_early'):,}",
        ),
        (
            f"{label}: notes the plan marks as not holdable",
            f"{total('not_holdable'):,} ({g['not_holdable_share']:.2%})",
        ),
        (
            f"{label}: samples of a key down without a note; moving with no finger; of a joint beyond its limits by > 1 deg",
            f"{total('keys_without_note')}; {total('keys_moving_alone')}; {total('limit_samples')}",
        ),
        (
            f"{label}: pad samples more than 2 mm inside a key: own key; another key (deepest)",
            f"{sink - total('sink_other_key')}; {total('sink_other_key')} ({max(r['max_sink_mm'] for r in reports):.1f} mm)",
        ),
        (
            f"{label}: closest two pads of a hand; the two hands; lowest palm above the key tops",
            f"{least('min_tip_distance_mm'):.1f} mm; {least('min_between_hands_mm'):.1f} mm; "
            f"{least('min_palm_clearance_mm'):.1f} mm",
        ),
        (f"{label}: median anticipation (pad over its key before the strike)", f"{g['median_lead_ms']:.0f} ms"),
        (
            f"{label}: RMS jerk of the pads; the wrists (m/s^3); fast frames; target jumps; fast turns",
            f"{g['jerk_tip_rms']:,.0f}; {g['jerk_wrist_rms']:,.0f}; {total('fast_frames'):,}; "
            f"{total('target_jumps'):,}; {total('fast_turns'):,}",
        ),
    ]


def played_sets(reports):
    """Rows for the shared files, our studies (tests/data/studies) and music21's scores."""
    from evaluate_performance import collection

    kind = [collection(r["path"]) for r in reports]
    own = ("studies", "music21 scores")
    studies = [r for r, k in zip(reports, kind) if k == "studies"]
    scores = [r for r, k in zip(reports, kind) if k == "music21 scores"]
    shared = [r for r, k in zip(reports, kind) if k not in own]
    rows = []
    for label, rs in (("shared files", shared), ("our studies", studies), ("music21's scores", scores)):
        if rs:
            rows += played_rows(rs, label)
    return rows


STUDY_HEAD = (
    "| study | notes | pad on key: onset / mid / hold | key P / R / F1 exact | R / F1 50 ms "
    "| sinks own / other (mm) | keys moving alone | palm mm | pads mm | lead ms | jerk pads / wrists |"
)


def study_table(reports):
    """One row per study (tests/data/studies) and the studies together."""
    from evaluate_performance import collection

    studies = [r for r in reports if collection(r["path"]) == "studies"]
    if not studies:
        return ""
    lines = ["", STUDY_HEAD, "|---|" + "---:|" * 10]
    for name, rs in [(Path(r["path"]).stem, [r]) for r in studies] + [("all studies", studies)]:
        g = _summed(rs)
        sink, other = sum(r["sink_samples"] for r in rs), sum(r["sink_other_key"] for r in rs)
        lines.append(
            f"| {name} | {sum(r['notes'] for r in rs):,} | {g['onset_share']:.1%} / {g['mid_share']:.1%} / "
            f"{g['hold_share']:.1%} | {g['key_precision_exact']:.3f} / {g['key_recall_exact']:.3f} / "
            f"{g['key_f1_exact']:.3f} | {g['key_recall_50ms']:.3f} / {g['key_f1_50ms']:.3f} | {sink - other} / "
            f"{other} ({max(r['max_sink_mm'] for r in rs):.1f}) | {sum(r['keys_moving_alone'] for r in rs):,} | "
            f"{min(r['min_palm_clearance_mm'] for r in rs):.1f} | {min(r['min_tip_distance_mm'] for r in rs):.1f} | "
            f"{g['median_lead_ms']:.0f} | {g['jerk_tip_rms']:,.0f} / {g['jerk_wrist_rms']:,.0f} |"
        )
    return "\n".join(lines) + "\n"


def table(rows):
    when = datetime.date.today().isoformat()
    head = [
        f"Measured {when} on {os.cpu_count()} cores ({platform.machine()}), hand size M, 30 fps:",
        "",
        "| what | figure |",
        "|---|---|",
    ]
    return "\n".join(head + [f"| {what} | {figure} |" for what, figure in rows]) + "\n"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reports", nargs="*", help="scripts/evaluate_performance.py --json outputs to reuse")
    ap.add_argument("--print", action="store_true", help="print the table instead of writing the page")
    args = ap.parse_args(argv)
    reports = played_reports(args.reports)
    rows = fingering_rows() + [hand_split_row(), excerpt_row()] + played_sets(reports)
    text = table(rows) + study_table(reports)
    if args.print:
        print(text)
        return 0
    page = PAGE.read_text()
    head, rest = page.split(BEGIN, 1)
    _old, tail = rest.split(END, 1)
    PAGE.write_text(f"{head}{BEGIN}\n{text}{END}{tail}")
    print(f"wrote {PAGE}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
