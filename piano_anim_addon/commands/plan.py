"""piano-anim plan: key poses of both hands and the wrist optimisation (paper sections 4-5)."""

import json
import os

from .midi_options import add_hand_size_argument, add_midi_arguments

HELP = "key poses and wrist optimisation: motion cost before and after, infeasible chords"


def add_arguments(parser):
    add_midi_arguments(parser)
    add_hand_size_argument(parser)
    parser.add_argument("--json", action="store_true", help="print the figures as JSON")
    parser.add_argument(
        "--plot", metavar="OUT.png", help="draw the wrist curves before and after optimisation (paper fig. 15)"
    )


def run(args) -> int:
    from .. import pipeline
    from ..notices import log_notices

    options = pipeline.Options(
        hand_size=args.hand_size,
        hands=args.hands or "",
        tracks=args.tracks or "",
        chord_tolerance=args.chord_tolerance,
        fingers=args.fix or "",
    )
    result = pipeline.run(args.midi, options, until="poses")
    log_notices(result.notices)
    plan = result.poses
    figures = {"file": plan.performance.source, "hand_span_cm": plan.hand_span_cm, **plan.figures()}
    if args.plot:
        from ..posing.plot import plot_plan

        plot_plan(plan, args.plot, os.path.basename(args.midi))
    if args.json:
        print(json.dumps(figures, indent=2))
        return 0
    f = figures
    print(
        f"{f['file']}: chords right {f['chords'].get('R', 0)}, left {f['chords'].get('L', 0)}; posed in {f['seconds']:.2f} s"
    )
    print(
        f"translation {f['translation_cm_before']:.1f} -> {f['translation_cm_after']:.1f} cm ({f['translation_reduction_pct']:.1f}% less)"
    )
    print(
        f"rotation    {f['rotation_deg_before']:.1f} -> {f['rotation_deg_after']:.1f} deg ({f['rotation_reduction_pct']:.1f}% less)"
    )
    print(
        f"total cost  {f['total_cost_before']:.1f} -> {f['total_cost_after']:.1f} ({f['total_cost_reduction_pct']:.1f}% less)"
    )
    for c in f["infeasible_chords"]:
        print(
            f"infeasible: {c['hand']} chord {c['index']} at {c['time_s']:.3f} s, pitches {c['pitches']} (closest pose kept)"
        )
    if args.plot:
        print(f"plot: {args.plot}")
    return 0
