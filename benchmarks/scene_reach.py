"""Posing's finger workspaces against Blender's IK in an animated scene: how far each IK
target is out of its finger's workspace by posing's model (``posing.reach.workspace_gap``,
from the evaluated wrist) and how far the rig's pad is from it.

The file is animated in an empty scene (``blender.evaluate.animate_file``: the whole
pipeline, as the add-on runs it); at every frame and half frame, per hand and finger with
IK influence above 0, the pad, its IK target and the wrist bone are read from the evaluated
scene. Prints the samples (at IK influence 1), the worst pad-to-target distance of those
the model has in reach (gap 0), how many are out of it by more than 0.5 mm and how many
IK left farther off than the model's gap; then per finger (1 thumb .. 5 little) and the
model's limits the target is beyond (gamma spread, phi base flexion, d tip-base distance;
lo / hi): the samples, the median gap, the median pad-to-target distance and the median of
gap less distance (how far the rig reaches beyond the model there). ``--json PATH`` writes
every sample (time, side, finger, influence, gap, distance, the limits' excess).

    .venv/bin/python benchmarks/scene_reach.py FILE [--size M] [--json OUT]
"""

import argparse
import json
import sys

import numpy as np

MIRROR = np.diag([-1.0, 1.0, 1.0])


def excess(model, f, h):
    """How far hand-frame target h of finger f is beyond each of its limits, and which."""
    from piano_anim.posing.reach import workspace_gap

    fi = np.array([f - 1])
    g, p, d, _ = (float(v[0]) for v in model.base_angles(model.to_local(h[None], fi), fi))
    out = {"gap_mm": float(workspace_gap(model, np.array([f]), h[None])[0] * 1e3)}
    for name, v, (lo, hi) in (("gamma", g, model.gamma_lim[f - 1]), ("phi", p, model.phi_lim[f - 1])):
        out[name] = "lo" if v < lo else "hi" if v > hi else ""
    lo, hi = model.d_lim[f - 1]
    out["d"] = "lo" if d < lo else "hi" if d > hi else ""
    out["gamma_deg"] = float(np.degrees(max(model.gamma_lim[f - 1, 0] - g, g - model.gamma_lim[f - 1, 1], 0.0)))
    out["d_mm"] = float(max(lo - d, d - hi, 0.0) * 1e3)
    return out


def sample(path, size):
    import bpy

    from piano_anim.assets.hand_size import hand_size
    from piano_anim.blender.evaluate import animate_file
    from piano_anim.posing.kinematics import hand_model

    result, record = animate_file(path, size)
    model = hand_model(hand_size(size))
    scene = bpy.context.scene
    rows = []
    for frame in range(scene.frame_start, scene.frame_end + 1):
        for sub in (0.0, 0.5):
            scene.frame_set(frame, subframe=sub)
            dg = bpy.context.evaluated_depsgraph_get()
            for side, rig in result.objects.hands.items():
                ev = rig.armature.evaluated_get(dg)
                world = np.array(ev.matrix_world)
                wrist = world @ np.array(ev.pose.bones[rig.wrist].matrix)
                for f in range(1, 6):
                    tip = ev.pose.bones[rig.tip_bone(f)]
                    influence = float(tip.constraints["IK"].influence)
                    if influence <= 0.0:
                        continue
                    pad = (world @ np.append(np.array(tip.tail), 1.0))[:3]
                    target = (world @ np.append(np.array(ev.pose.bones[rig.ik_target(f)].head), 1.0))[:3]
                    h = wrist[:3, :3].T @ (target - wrist[:3, 3])  # the model's right-hand frame
                    row = {
                        "t": (frame + sub - record["frame_start"]) / scene.render.fps,
                        "side": side,
                        "finger": f,
                        "influence": influence,
                        "miss_mm": float(np.linalg.norm(pad - target) * 1e3),
                    }
                    rows.append(row | excess(model, f, MIRROR @ h if side == "L" else h))
    return rows


def report(rows):
    full = [r for r in rows if r["influence"] >= 0.999]
    inside = [r["miss_mm"] for r in full if r["gap_mm"] <= 0.0]
    out = [r for r in full if r["gap_mm"] > 0.5]
    worse = sum(r["miss_mm"] > r["gap_mm"] + 0.05 for r in full)
    print(
        f"{len(rows)} samples, {len(full)} at IK influence 1: in the model's reach {len(inside)},"
        f" worst miss {max(inside, default=0.0):.4f} mm; out by > 0.5 mm {len(out)};"
        f" IK farther than the gap {worse}"
    )
    print("finger  beyond          n  gap med  miss med  gap-miss med")
    for f in range(1, 6):
        groups: dict[str, list] = {}
        for r in out:
            if r["finger"] == f:
                key = "+".join(f"{c}_{r[c]}" for c in ("gamma", "phi", "d") if r[c])
                groups.setdefault(key, []).append(r)
        for key, sel in sorted(groups.items(), key=lambda kv: -len(kv[1])):
            gap = np.array([r["gap_mm"] for r in sel])
            miss = np.array([r["miss_mm"] for r in sel])
            print(
                f"{f:6}  {key:14} {len(sel):5} {np.median(gap):8.2f} {np.median(miss):9.2f} {np.median(gap - miss):13.2f}"
            )


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("file")
    ap.add_argument("--size", default="M")
    ap.add_argument("--json")
    args = ap.parse_args(argv)
    rows = sample(args.file, args.size)
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(rows, fh)
    report(rows)
    return 0


if __name__ == "__main__":
    sys.exit(main())
