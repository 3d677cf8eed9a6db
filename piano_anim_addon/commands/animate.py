"""piano-anim animate: build the animated performance and save it as a .blend (no render)."""

import logging
import os

from .midi_options import add_hand_size_argument, add_midi_arguments, add_view_arguments

HELP = (
    "animate a MIDI file or MusicXML score (hands, keys, pedals, camera, its sound as OUT.piano.wav) and save the scene "
    "as a .blend, without rendering"
)


def add_animation_arguments(parser, output_help):
    """The options of a performance animated into an empty file (animate and render)."""
    add_midi_arguments(parser)
    parser.add_argument("-o", "--output", required=True, **output_help)
    add_hand_size_argument(parser)
    parser.add_argument("--fps", type=int, default=30, help="frames per second (default 30)")
    parser.add_argument("--tempo-scale", type=float, default=1.0, help="play faster (>1) or slower (<1) than written")
    parser.add_argument("--start-frame", type=int, default=1, help="frame of the file's time 0 (default 1)")
    parser.add_argument("--no-optimise", action="store_true", help="skip the key-pose optimisation (faster)")
    add_view_arguments(parser)
    parser.add_argument("--no-audio", action="store_true", help="no sound (no synthesised sound strip)")
    parser.add_argument(
        "--soundfont", metavar="FILE.sf2", help="play the notes on this SoundFont 2 file (default: the bundled piano)"
    )
    parser.add_argument(
        "--export",
        metavar="OUT.glb|OUT.fbx",
        help="also export the performance (hands, arms, keys, pedals: one animation) to glTF (.glb, .gltf) or FBX",
    )
    parser.add_argument(
        "--export-samples",
        type=int,
        default=1,
        metavar="N",
        help="samples a frame of the exported animation (default 1; more: closer between frames, larger)",
    )
    add_rig_arguments(parser)


def add_rig_arguments(parser):
    """Your own character plays (blender.character)."""
    parser.add_argument(
        "--rig",
        metavar="CHARACTER.blend:ARMATURE",
        help="play on this character: an armature appended from a .blend (the objects parented to it come along); "
        "its hands are measured and the fingering planned for them (--hand-size is then ignored)",
    )
    parser.add_argument(
        "--bone-map",
        metavar="PRESET",
        help="the character's bone names: RIGIFY, METARIG, MIXAMO or MPFB (default: detected from its bones)",
    )
    parser.add_argument(
        "--place",
        choices=("piano", "character"),
        default="piano",
        help="what moves so the hands reach the keys from the shoulders (default: the piano)",
    )


def add_arguments(parser):
    add_animation_arguments(parser, {"metavar": "OUT.blend", "help": "the .blend file to write"})


def check_sound_font(args):
    from ..score import OptionsError

    if args.soundfont and not os.path.isfile(args.soundfont):
        raise OptionsError(f"no such sound font: {args.soundfont}")


def check_export(args):
    """An --export the exporter cannot write fails before the work."""
    if args.export:
        from ..export_files import check_samples_per_frame, export_format

        export_format(args.export)
        check_samples_per_frame(args.export_samples)


def export(args):
    """The animated scene exported to --export, if given (blender.export)."""
    if args.export:
        import bpy

        from ..blender.export import export_performance

        # with --rig the character plays: export_performance exports it in place of our hands
        result = export_performance(bpy.context, args.export, samples_per_frame=args.export_samples)
        print(result.summary())


def animate(args, sound_file):
    """The performance of ``args`` animated into Blender's empty file, its sound (unless
    --no-audio) written to ``sound_file``: the ``blender.performance.LoadResult``."""
    from ..score import PianoAnimError

    try:
        import bpy  # Blender as a Python module: only animate and render need it
    except ImportError:
        raise PianoAnimError("needs Blender's bpy module (pip install bpy==5.0.1)") from None
    from ..blender import performance

    bpy.ops.wm.read_homefile(use_empty=True)
    if getattr(args, "rig", None):
        if ".blend:" not in args.rig:
            raise PianoAnimError(f"--rig takes CHARACTER.blend:ARMATURE, not {args.rig!r}")
        from ..blender import character

        load, rig = character.play_on_rig, {"rig": args.rig, "bone_map": args.bone_map, "place": args.place}
    else:
        load, rig = performance.load, {"hand_size": args.hand_size}
    result = load(
        bpy.context,
        args.midi,
        **rig,
        frame_rate=args.fps,
        tempo_scale=args.tempo_scale,
        start_frame=args.start_frame,
        hands=args.hands or "",
        tracks=args.tracks or "",
        chord_tolerance=args.chord_tolerance,
        fingers=args.fix or "",
        optimise_poses=not args.no_optimise,
        view=args.view,
        finger_numbers=args.finger_numbers,
        sound=not args.no_audio,
        soundfont=os.path.abspath(args.soundfont) if args.soundfont else "",
        sound_file=sound_file,
        verbose=True,  # the stages in the log at INFO (-v)
    )
    if getattr(args, "rig", None):
        if result.clamped:
            logging.getLogger(__name__).warning("%s", result.limits_warning())
        return result.load
    return result


def run(args) -> int:
    from ..notices import log_notices
    from ..score import OptionsError

    if not args.output.lower().endswith(".blend"):
        raise OptionsError(f"the output must be a .blend file, not {args.output!r}")
    check_sound_font(args)
    check_export(args)
    out = os.path.abspath(args.output)
    result = animate(args, os.path.splitext(out)[0] + ".piano.wav")  # beside the .blend, found when it is opened
    import bpy

    os.makedirs(os.path.dirname(out), exist_ok=True)
    bpy.ops.wm.save_as_mainfile(filepath=out, check_existing=False)
    print(f"{result.summary()}")
    log_notices(result.warnings, "in the .blend's piano_performance.json (notices)")
    print(f"saved {out}" + (f" and its sound {result.audio.path}" if result.audio is not None else ""))
    export(args)
    return 0
