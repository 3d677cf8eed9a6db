"""Command-line options shared by every subcommand that reads a MIDI file or a MusicXML
score (their text is
parsed by score.importer.parse_import_options, which the add-on's ``blender.performance``
uses too; bpy-free). Light to import: the parser is built without the stages."""

import argparse

from ..score.constants import CHORD_TOLERANCE


def add_midi_arguments(parser):
    parser.add_argument(
        "midi", metavar="FILE", help="MIDI file (.mid, SMF type 0 or 1) or MusicXML score (.musicxml, .xml, .mxl)"
    )
    parser.add_argument(
        "--hands",
        metavar="SPEC",
        help="override the hand assignment: 'track:1=R,track:2=L', 'channel:1=R,channel:2=L' or 'split:C4' "
        "(in a MusicXML score a track is a part, a channel a staff: by default staff 1 is R, staff 2 L)",
    )
    parser.add_argument(
        "--tracks", metavar="N,N", help="only these tracks (as inspect numbers them; MusicXML: parts), any instrument"
    )
    parser.add_argument(
        "--fix",
        metavar="FIXES",
        help="fix the finger of single notes, which the fingering keeps: '[R:|L:]PITCH@SECONDS=FINGER,...' "
        "such as 'R:C4@0.5=1,L:48@1.5=5' (the note of that pitch struck nearest that time, as the file "
        "plays it; the hand, when given, plays it too; fingers 1 thumb .. 5 little)",
    )
    parser.add_argument(
        "--chord-tolerance",
        type=float,
        default=CHORD_TOLERANCE,
        metavar="S",
        help=f"onsets this close form one chord (default {CHORD_TOLERANCE:g} s)",
    )


def _hand_size_arg(text):
    # Imported when an argument is parsed: hand_size's error type loads the score package (numpy).
    from ..assets.hand_size import hand_size
    from ..score.errors import OptionsError

    try:
        return hand_size(text)
    except OptionsError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def add_hand_size_argument(parser):
    """``--hand-size``: S, M, L or a span in cm; ``args.hand_size`` is an assets.hand_size.HandSize."""
    parser.add_argument(
        "--hand-size",
        default="M",
        type=_hand_size_arg,
        metavar="S|M|L|CM",
        help="S, M, L or the thumb-to-little-finger span in cm (default M)",
    )


def import_options(args):
    """The score.ImportOptions of ``args``' --hands, --tracks, --chord-tolerance and --fix."""
    from ..score.importer import parse_import_options

    return parse_import_options(args.hands, args.tracks, args.chord_tolerance, args.fix)


def add_view_arguments(parser):
    """``--view`` (a camera preset of blender.views) and ``--finger-numbers``."""
    from ..blender.view_presets import DEFAULT_VIEW, VIEWS  # plain data, no bpy

    parser.add_argument(
        "--view",
        choices=tuple(VIEWS),
        default=DEFAULT_VIEW,
        help="where the camera looks from: "
        + "; ".join(f"{name}: {v.description[0].lower()}{v.description[1:]}" for name, v in VIEWS.items())
        + f" (default {DEFAULT_VIEW})",
    )
    parser.add_argument(
        "--finger-numbers",
        action="store_true",
        help="show the number of the finger playing each note above the fingertip while it sounds",
    )
