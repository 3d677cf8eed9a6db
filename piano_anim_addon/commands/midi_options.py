"""Command-line options shared by every subcommand that reads a MIDI file, and the one
parser of the hands / tracks / chord-tolerance options (also used by the add-on's
``blender.performance``; bpy-free)."""

import argparse

from ..assets.hand_size import hand_size
from ..score import ImportOptions
from ..score.importer import parse_hands


def add_midi_arguments(parser):
    parser.add_argument("midi", metavar="FILE.mid", help="MIDI file (SMF type 0 or 1)")
    parser.add_argument(
        "--hands",
        metavar="SPEC",
        help="override the hand assignment: 'track:1=R,track:2=L', 'channel:1=R,channel:2=L' or 'split:C4'",
    )
    parser.add_argument("--tracks", metavar="N,N", help="only these tracks (as inspect numbers them), any program")
    parser.add_argument("--chord-tolerance", type=float, default=0.030, metavar="S", help="onsets this close form one chord (default 0.03 s)")


def _hand_size_arg(text):
    try:
        return hand_size(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def add_hand_size_argument(parser):
    """``--hand-size``: S, M, L or a span in cm; ``args.hand_size`` is an assets.hand_size.HandSize."""
    parser.add_argument("--hand-size", default="M", type=_hand_size_arg, metavar="S|M|L|CM",
                        help="S, M, L or the thumb-to-little-finger span in cm (default M)")


def parse_import_options(hands="", tracks="", chord_tolerance=0.030) -> ImportOptions:
    """ImportOptions from the text of the options: ``hands`` (see score.importer.parse_hands),
    ``tracks`` ('1,2'; spaces allowed) and ``chord_tolerance`` (s). Empty text: not given."""
    fields = parse_hands(hands) if hands and hands.strip() else {}
    if tracks and tracks.strip():
        try:
            fields["tracks"] = tuple(int(t) for t in tracks.split(",") if t.strip())
        except ValueError:
            fields["tracks"] = ()
        if not fields["tracks"]:
            raise ValueError(f"tracks must be track numbers separated by commas, not {tracks!r}")
    if not 0 <= chord_tolerance <= 0.5:
        raise ValueError("the chord tolerance must be between 0 and 0.5 s")
    return ImportOptions(chord_tolerance=chord_tolerance, **fields)


def import_options(args) -> ImportOptions:
    return parse_import_options(args.hands, args.tracks, args.chord_tolerance)
