"""MIDI -> saved .blend for a 3-minute piece, with the time of every stage.

Run: .venv/bin/python benchmarks/bench_animate.py [--notes 2500] [FILE.mid ...]

Times ``piano_anim.blender.performance.load`` (its stages: MIDI import, fingering, key
poses, motion curves, scene, keyframes, text blocks) and the save of the .blend, on a
synthetic two-hand piece of ``--notes`` notes (``synthetic.two_hand_piece``, ~14 notes/s:
2,500 notes is about 3 minutes) and on the shared pachelbel_canon.mid (about 4 minutes),
each in an empty scene, in one process (bpy module mode).
"""

import os
import sys
import tempfile
import time
from pathlib import Path

import bpy
from synthetic import SHARED_DATA, piece_arguments, two_hand_piece

from piano_anim.blender import performance

PACHELBEL = SHARED_DATA / "midi" / "pianoplayer" / "pachelbel_canon.mid"


def animate_and_save(midi, blend):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    t0 = time.perf_counter()
    result = performance.load(bpy.context, str(midi), verbose=False)
    t1 = time.perf_counter()
    bpy.ops.wm.save_as_mainfile(filepath=str(blend), compress=False)
    t2 = time.perf_counter()
    stages = dict(result.timings)
    stages["save"] = t2 - t1
    return result, stages, t2 - t0


def main(argv=None):
    args = piece_arguments(__doc__, argv)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        synth = Path(tmp) / f"synthetic_{args.notes}.mid"
        two_hand_piece(args.notes, synth)
        files = [synth] + [Path(f) for f in args.files]
        if not args.files and PACHELBEL.exists():
            files.append(PACHELBEL)
        for midi in files:
            blend = Path(tmp) / (midi.stem + ".blend")
            result, stages, total = animate_and_save(midi, blend)
            rows.append((midi.name, result, stages, total, os.path.getsize(blend)))
            print(
                f"{midi.name}: {result.notes} notes, {result.duration:.0f} s of music, {total:.1f} s to a saved .blend",
                file=sys.stderr,
                flush=True,
            )
    names = list(performance.STAGES) + ["save"]
    print(
        f"{'file':28s}{'notes':>7s}{'music s':>9s}"
        + "".join(f"{n:>11s}" for n in names)
        + f"{'total s':>9s}{'keys':>10s}{'MB':>7s}"
    )
    for name, result, stages, total, size in rows:
        print(
            f"{name[:28]:28s}{result.notes:7d}{result.duration:9.1f}"
            + "".join(f"{stages.get(n, 0.0):11.2f}" for n in names)
            + f"{total:9.1f}{result.keyframes.keys:10d}{size / 1e6:7.1f}"
        )
    return rows


if __name__ == "__main__":
    main()
