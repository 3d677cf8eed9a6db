"""How far Blender's IK on the rig's hands (``blender.hand_rig``) reaches against the
fingers' workspaces of posing's hand model (``posing.kinematics.hand_model``,
``posing.reach.workspace_gap``), measured in real bpy.

Both hands of one size are built in an empty scene, each wrist held fixed (a wrist's
place and turn do not change what a finger reaches in the hand's frame). For each
finger, IK targets are placed on a grid about four faces of the model's workspace: full
extension (the tip-base distance d at its top, across side-to-side spread gamma and base
flexion phi), the two spread limits and the base extension limit (across the other two
coordinates; d in the outer half of its range; for the spread, base flexion up to the pad
20 mm out from below the base), each moved by OFFSETS_MM in and out of the face (an arc at the
pad's radius for the angles). The base flexion's upper limit is
left out: with the finger nearly straight it lies past the vertical, where the model's
angles are not its inverse (``motion.finger_reach.workspace_grid``). One target at a
time, the depsgraph is evaluated and the pad's world position read. The IK's start pose
is the model's FK pose at the target (``motion.finger_reach.fk_angles``, what motion keys
where IK is blended), or with ``--start curl`` the natural curl.

Prints the number of targets, how far the left hand's results differ from the right's,
how many targets IK left farther off than the model's own gap (``workspace_gap``), then
per finger (1 thumb .. 5 little) and face: the targets inside (the model's gap 0) and
the largest pad-to-target distance among them; the median (max) distance at 1, 2, 5 and 10
mm out; how much nearer than the model's gap IK gets at 10 mm out (the rig's workspace
beyond the model's face); and the first offset missed by more than 0.5 mm (median).
``--json PATH`` writes every target's row.

    .venv/bin/python benchmarks/rig_reach.py [--size M] [--start fk|curl] [--json OUT]
"""

import argparse
import json
import sys

import numpy as np

FACES = ("d_max", "gamma_lo", "gamma_hi", "phi_lo")
OFFSETS_MM = (-10, -5, -3, -2, -1, -0.5, 0, 0.5, 1, 2, 3, 5, 10, 20, 30, 40)


def face_samples(model, i, face, n=5, offsets_mm=OFFSETS_MM):
    """Local (gamma, phi, d) samples of finger index i about one face, ``offsets_mm`` from
    it (outward positive): (k, 4), the signed offset (m) last."""
    (g0, g1), (p0, p1), (d0, d1) = model.gamma_lim[i], model.phi_lim[i], model.d_lim[i]
    gs, ps = np.linspace(g0, g1, n), np.linspace(p0, p1, n)
    ds = np.linspace(d0 + 0.5 * (d1 - d0), d1, 3)  # the faces' outer part: a curled pad is behind its base
    out = []
    for off in np.array(offsets_mm) * 1e-3:
        if face == "d_max":
            for g in gs:
                for p in ps:
                    out.append((g, p, d1 + off, off))
        elif face.startswith("gamma"):
            for d in ds:
                # base flexion up to the pad 20 mm out from below the base (nearer the
                # vertical an arc of 10 mm turns the finger past the other spread limit;
                # past it the model's angles are not its inverse); an arc of length off
                alpha = float(model.alpha(np.array([d]), np.array([i]))[0])
                for p in np.linspace(p0, min(p1, np.arccos(0.02 / d) - alpha), n):
                    u = d * np.cos(p + alpha)
                    g = g0 - off / u if face == "gamma_lo" else g1 + off / u
                    out.append((g, p, d, off))
        else:
            for g in gs:
                for d in ds:
                    p = p0 - off / d if face == "phi_lo" else p1 + off / d
                    out.append((g, p, d, off))
    return np.array(out)


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--size", default="M")
    ap.add_argument("--start", choices=("fk", "curl"), default="fk")
    ap.add_argument("--json")
    args = ap.parse_args(argv)

    import bpy

    from piano_anim.assets.hand_size import hand_size
    from piano_anim.blender import hand_rig as hr
    from piano_anim.motion.finger_reach import fk_angles
    from piano_anim.posing.kinematics import hand_model, to_world, wrist_frames
    from piano_anim.posing.reach import workspace_gap

    size = hand_size(args.size)
    model = hand_model(size)
    bpy.ops.wm.read_homefile(use_empty=True)
    coll = bpy.data.collections.new("rigs")
    bpy.context.scene.collection.children.link(coll)
    rigs = {s: hr.build_hand_rig(coll, s, args.size) for s in "RL"}
    wrist = {s: (np.array([0.25 * (1 if s == "R" else -1), -0.08, 0.06]), np.radians([8.0, 0.0, 0.0])) for s in "RL"}
    for s, rig in rigs.items():
        loc, rot = wrist[s]
        hr.set_wrist(rig, loc, np.degrees(rot))
        for f in range(1, 6):
            rig.set_ik_influence(f, 1.0)

    # per finger and face the samples: local -> hand frame -> world per side
    plan = []  # (finger, face, (k, 3) hand-frame targets, (k,) signed offset)
    for f in range(1, 6):
        i = f - 1
        for face in FACES:
            s = face_samples(model, i, face)
            local = model.local_point(s[:, 0], s[:, 1], s[:, 2], np.full(len(s), i))
            plan.append((f, face, model.from_local(local, i), s[:, 3]))
    rows = []
    for f, face, hand_p, off in plan:
        gap = workspace_gap(model, np.full(len(hand_p), f), hand_p)
        for s, rig in rigs.items():
            loc, rot = wrist[s]
            wl, wr = wrist_frames(loc, rot, s)
            world = to_world(hand_p, wl, wr, s)
            fk = fk_angles(world, f, np.tile(loc, (len(world), 1)), np.tile(rot, (len(world), 1)), s, size)
            for k in range(len(world)):
                if args.start == "fk":
                    ang = [dict(zip("xyz", np.degrees(fk[f"{b}"][k]))) for b in (n[:-2] for n in rig.chain(f))]
                else:
                    ang = hr.natural_curl(s, f)
                hr.set_fk(rig, f, ang)
                rig.place_ik_target(f, world[k])
                bpy.context.view_layer.update()
                pad = rig.fingertip_world(f)
                rows.append(
                    {
                        "side": s,
                        "finger": f,
                        "face": face,
                        "offset_mm": float(off[k] * 1e3),
                        "gap_mm": float(gap[k] * 1e3),
                        "miss_mm": float(np.linalg.norm(pad - world[k]) * 1e3),
                        "pad_minus_target_mm": [float(v) for v in (pad - world[k]) * 1e3],
                    }
                )
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(rows, fh)
    report(rows)
    return 0


def report(rows):
    right = [r for r in rows if r["side"] == "R"]
    left = [r for r in rows if r["side"] == "L"]
    diff = max(abs(a["miss_mm"] - b["miss_mm"]) for a, b in zip(right, left))
    worse = sum(r["miss_mm"] > r["gap_mm"] + 0.05 for r in rows)
    print(f"{len(rows)} targets; left hand as the right within {diff:.4f} mm; IK farther than the model's gap: {worse}")
    print(
        "finger face      inside: n, max miss | miss median (max), mm, at +1 / +2 / +5 / +10 mm out"
        " | rig beyond the face at +10 (median gap - miss) | first offset missed by > 0.5 mm (median)"
    )
    for f in range(1, 6):
        for face in FACES:
            sel = [r for r in right if r["finger"] == f and r["face"] == face]
            inside = [r["miss_mm"] for r in sel if r["gap_mm"] <= 0.0]

            def at(off, sel=sel):
                return np.array([r["miss_mm"] for r in sel if r["offset_mm"] == off])

            cells = " / ".join(f"{np.median(at(o)):5.2f} ({at(o).max():5.2f})" for o in (1, 2, 5, 10))
            beyond = np.median([r["gap_mm"] - r["miss_mm"] for r in sel if r["offset_mm"] == 10])
            first = next((o for o in OFFSETS_MM if o > 0 and np.median(at(o)) > 0.5), None)
            print(f"{f:6} {face:9} {len(inside):4} {max(inside):7.4f} | {cells} | {beyond:6.2f} | {first}")


if __name__ == "__main__":
    sys.exit(main())
