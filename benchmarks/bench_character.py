"""A 3-minute piece on a Rigify-generated character, with the time of every stage.

Run: .venv/bin/python benchmarks/bench_character.py [--notes 2500] [FILE.mid ...]

Times ``piano_anim.blender.character.play_on_rig`` on the rig Rigify generates from its
human metarig (generated once, in this process): the stages of ``performance.load`` for
our hands, then the character's (sampling our hands at every frame and every onset and
end, the keys on its controls), on a synthetic two-hand piece of ``--notes`` notes
(``synthetic.two_hand_piece``) and the given files.
"""

import sys
import tempfile
import time
from pathlib import Path

import bpy
from synthetic import piece_arguments, two_hand_piece

from piano_anim.blender import character


def rigify_character(path):
    """Generate Rigify's human rig into a .blend at ``path``: the seconds it took."""
    bpy.ops.wm.read_homefile(use_empty=True)
    bpy.ops.preferences.addon_enable(module="rigify")
    t0 = time.perf_counter()
    bpy.ops.object.armature_human_metarig_add()
    meta = bpy.context.active_object
    bpy.ops.pose.rigify_generate()
    bpy.data.objects.remove(meta)
    seconds = time.perf_counter() - t0
    bpy.ops.wm.save_as_mainfile(filepath=str(path))
    return seconds


def main(argv=None):
    args = piece_arguments(__doc__, argv)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        blend = Path(tmp) / "character.blend"
        print(f"Rigify generated its rig in {rigify_character(blend):.1f} s", file=sys.stderr)
        synth = Path(tmp) / f"synthetic_{args.notes}.mid"
        two_hand_piece(args.notes, synth)
        for midi in [synth] + [Path(f) for f in args.files]:
            bpy.ops.wm.open_mainfile(filepath=str(blend))
            t0 = time.perf_counter()
            char = character.play_on_rig(bpy.context, str(midi), "rig", sound=False)
            rows.append((midi.name, char, time.perf_counter() - t0))
    print(
        f"{'file':28s}{'notes':>7s}{'music s':>9s}{'ours s':>8s}{'sampling':>9s}{'keying':>8s}{'samples':>8s}{'keys':>9s}{'total s':>8s}"
    )
    for name, char, total in rows:
        load = char.load
        ours = sum(v for k, v in load.timings.items() if k != "character")
        print(
            f"{name[:28]:28s}{load.notes:7d}{load.duration:9.1f}{ours:8.1f}{char.timings['sampling']:9.1f}"
            f"{char.timings['retarget']:8.1f}{char.samples:8d}{char.keys:9d}{total:8.1f}"
        )
    return rows


if __name__ == "__main__":
    main()
