"""The hand armatures in real bpy: DOF and locks, FK agrees with assets.hand_geometry,
IK reaches keys within 1 mm inside the joint limits, out-of-reach targets stay sane."""

import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import least_squares

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "benchmarks"))
from rig_reach import FACES, face_samples

from piano_anim.assets import hand_geometry as hg
from piano_anim.assets import keyboard as kb

pytestmark = pytest.mark.blender


@pytest.fixture
def rigs(bpy_empty):
    from piano_anim.blender import hand_rig as hr

    bpy = bpy_empty
    coll = bpy.data.collections.new("rigs")
    bpy.context.scene.collection.children.link(coll)
    out = {s: hr.build_hand_rig(coll, s, "M") for s in "RL"}
    bpy.context.view_layer.update()
    return bpy, out


def _limit_violation(rig, finger):
    """Largest excursion (degrees) of any chain joint outside its limits, locked axes
    counting as limits (0, 0)."""
    f = rig.geometry.finger(finger)
    worst = 0.0
    for joint, bone in zip(f.joints, rig.chain(finger)):
        for a, v in _ik_angles(rig, joint, bone).items():
            lo, hi = joint.limits.get(a, (0.0, 0.0))
            worst = max(worst, lo - v, v - hi)
    return worst


def _ik_angles(rig, joint, bone):
    """A joint's angles in the parametrisation its IK limits apply to: XYZ Euler (a split
    MCP is Rz @ Rx, the thumb's CMC (Rz @ Ry) @ Rx, see hand_rig)."""
    from piano_anim.blender import hand_rig as hr

    return hr.local_euler_deg(rig.armature, bone)


def test_dof_count_is_27_and_16_joints(rigs):
    from piano_anim.blender import hand_rig as hr

    _, r = rigs
    for side, rig in r.items():
        dof, joints = 0, 0
        for pb in rig.armature.pose.bones:
            if pb.name.startswith(("ik.", "pole.")):
                continue  # controls, not joints
            n = sum(not l for l in pb.lock_rotation) + sum(not l for l in pb.lock_location)
            dof += n
            joints += n > 0 and f".{hr.SPREAD}." not in pb.name  # a spread bone is half its MCP
        assert dof == 27 and joints == 16, side
        assert rig.geometry.dof == 27
        wrist = rig.armature.pose.bones[f"hand.{side}"]
        assert not any(wrist.lock_location) and not any(wrist.lock_rotation)


def test_rigify_bone_names(rigs):
    _, r = rigs
    names = set(r["R"].armature.data.bones.keys())
    for n in (
        "hand.R",
        "palm.01.R",
        "palm.04.R",
        "thumb.01.R",
        "thumb.03.R",
        "f_index.01.R",
        "f_middle.02.R",
        "f_ring.03.R",
        "f_pinky.03.R",
        "ik.f_index.R",
        "pole.f_index.R",
        "ik.thumb.R",
        "pole.f_pinky.R",
        "shoulder.R",
        "upper_arm.R",
        "forearm.R",
        "pole.arm.R",
        "f_index.spread.R",
        "f_pinky.spread.R",
    ):
        assert n in names
    assert {n.replace(".R", ".L") for n in names} == set(r["L"].armature.data.bones.keys())


def test_tail_of_03_is_the_pad(rigs):
    _, r = rigs
    for rig in r.values():
        for i in range(1, 6):
            f = rig.geometry.finger(i)
            assert np.allclose(rig.fingertip_world(i), f.rest_tip, atol=1e-6)


def test_fk_matches_hand_geometry_on_both_hands(rigs):
    bpy, r = rigs
    from piano_anim.blender import hand_rig as hr

    rng = np.random.default_rng(3)
    for side, rig in r.items():
        hr.set_wrist(rig, (0.1, -0.05, 0.04), (12, -7, 20))
        angles = {}
        for i in range(1, 6):
            rig.set_ik_influence(i, 0.0)
            f = rig.geometry.finger(i)
            angles[i] = [{a: rng.uniform(*lim) for a, lim in j.limits.items()} for j in f.joints]
            hr.set_fk(rig, i, angles[i])
        bpy.context.view_layer.update()
        wrist = np.array(rig.armature.pose.bones[rig.wrist].matrix)
        for i in range(1, 6):
            local = hg.forward_kinematics(rig.geometry.finger(i), angles[i])[-1]
            expect = wrist[:3, :3] @ local + wrist[:3, 3]
            assert np.linalg.norm(rig.fingertip_world(i) - expect) < 1e-5, (side, i)
            # each joint reads back as its angles (a split MCP as one joint, Rz @ Rx)
            for bone, want in zip(rig.chain(i), hg.clamp_angles(rig.geometry.finger(i), angles[i])):
                got = hr.local_euler_deg(rig.armature, bone)
                assert max(abs(got[a] - want.get(a, 0.0)) for a in "xyz") < 1e-3, (side, bone)


def test_locked_axes_have_no_effect(rigs):
    bpy, r = rigs
    rig = r["R"]
    pbs = rig.armature.pose.bones
    for i in range(1, 6):
        rig.set_ik_influence(i, 0.0)
    bpy.context.view_layer.update()
    before = rig.fingertips_world()
    for i in range(2, 6):
        b1, b2, b3 = rig.chain(i)
        pbs[b1].rotation_euler.y = np.radians(35)  # MCP: no axial rotation
        pbs[b1].rotation_euler.z = np.radians(20)  # ... and its side turn is on the spread bone
        pbs[rig.spread_bone(i)].rotation_euler[:2] = np.radians([30, 25])
        pbs[b2].rotation_euler.y = np.radians(30)  # PIP: hinge only
        pbs[b2].rotation_euler.z = np.radians(30)
        pbs[b3].rotation_euler.z = np.radians(-25)  # DIP: hinge only
        pbs[b3].location = (0.01, 0.01, 0.0)
    for i in range(1, 5):
        pbs[f"palm.0{i}.R"].rotation_euler = (0.3, 0.2, 0.4)  # metacarpals are rigid
    pbs["thumb.01.R"].rotation_euler[1:] = np.radians([10, 20])  # the CMC's y and z are on its spread bone
    pbs[rig.spread_bone(1)].rotation_euler.x = np.radians(30)
    pbs["thumb.02.R"].rotation_euler.z = np.radians(40)
    pbs["thumb.01.R"].location = (0.0, 0.02, 0.0)
    bpy.context.view_layer.update()
    assert np.abs(rig.fingertips_world() - before).max() < 1e-6
    # ... while a free axis does move the tip
    pbs["f_index.02.R"].rotation_euler.x = np.radians(40)
    bpy.context.view_layer.update()
    assert np.linalg.norm(rig.fingertip_world(2) - before[1]) > 0.01


def test_fk_rotation_beyond_limits_is_clamped(rigs):
    bpy, r = rigs
    from piano_anim.blender import hand_rig as hr

    rig = r["L"]
    rig.set_ik_influence(3, 0.0)
    pb = rig.armature.pose.bones["f_middle.02.L"]
    pb.rotation_euler.x = np.radians(150)
    bpy.context.view_layer.update()
    assert hr.local_euler_deg(rig.armature, "f_middle.02.L")["x"] == pytest.approx(100, abs=0.01)


def test_thumb_ik_reaches_the_corners_of_its_cmc_limits(rigs):
    """The thumb's CMC is free about x, y and z: its IK keeps the same rectangle of XYZ
    Euler limits as FK and the posing model (the spread bone turns z and y, the
    ``.01`` bone x), so a pad its FK puts there with the CMC near two limits at once
    (outside a swing cone's ellipse) is reached from the relaxed curl, inside the limits."""
    bpy, r = rigs
    from piano_anim.blender import hand_rig as hr

    for side, rig in r.items():
        hr.set_wrist(rig, (0.0, -0.08, 0.06), (8, 0, 0))
        f = rig.geometry.finger(1)
        (x0, x1), (y0, y1), (z0, z1) = (f.joints[0].limits[a] for a in "xyz")
        worst = 0.0
        for cx, cy, cz in ((x0, 0, z0), (x0, 0, z1), (x1, 0, z0), (x1, 0, z1), (x1, y1, z0), (x0, y0, z1)):
            angles = [{"x": 0.9 * cx, "y": 0.9 * cy, "z": 0.9 * cz}, {"x": 20.0}, {"x": 20.0}]
            rig.set_ik_influence(1, 0.0)
            hr.set_fk(rig, 1, angles)
            bpy.context.view_layer.update()
            pad = rig.fingertip_world(1)
            hr.set_fk(rig, 1, hr.natural_curl(side, 1))
            rig.place_ik_target(1, pad)
            rig.set_ik_influence(1, 1.0)
            bpy.context.view_layer.update()
            worst = max(worst, float(np.linalg.norm(rig.fingertip_world(1) - pad)))
            assert _limit_violation(rig, 1) < 0.5, (side, cx, cy, cz)
        assert worst < 1e-4, (side, worst)


def _numeric_reach(finger, local_target, margin=2.0):
    """Can the finger (hand_geometry FK) put its pad on local_target with every joint at
    least `margin` degrees inside its limits? Returns the residual in m."""
    layout, lo, hi = [], [], []
    for j, joint in enumerate(finger.joints):
        for a, (l, h) in joint.limits.items():
            layout.append((j, a))
            lo.append(l + margin)
            hi.append(h - margin)
    lo, hi = np.array(lo), np.array(hi)

    def fk(x):
        ang = [{}, {}, {}]
        for (j, a), v in zip(layout, x):
            ang[j][a] = v
        return hg.forward_kinematics(finger, ang)[-1]

    best = np.inf
    for start in (0.3, 0.6):
        x0 = lo + start * (hi - lo)
        sol = least_squares(lambda x: 1000 * (fk(x) - local_target), x0, bounds=(lo, hi))
        best = min(best, np.linalg.norm(fk(sol.x) - local_target))
    return best


def _rest_pose(bpy, rig, side):
    from piano_anim.blender import hand_rig as hr
    from piano_anim.blender import scene as sc

    pads = np.array([sc.pad_point(p, i) for i, p in enumerate(sc.REST_KEYS[side], 1)])
    wrist, angles, err = hr.solve_hand_pose(rig.geometry, pads, sc.wrist_rotation(side))
    assert err < 1e-4
    for i in range(1, 6):
        hr.set_fk(rig, i, angles[i])
    hr.pose_on_pads(rig, pads, sc.wrist_rotation(side), wrist=wrist, fk=False)
    bpy.context.view_layer.update()
    return wrist, angles


def test_ik_reaches_every_key_within_reach_inside_limits(rigs):
    """From the resting pose, the hand is shifted (wrist translation only) so that one
    key at a time lies under a finger; that finger's IK target goes to random contact
    points on the key's top (any of the 88 keys, white and black). Every target that
    the finger can reach inside its limits (checked with assets.hand_geometry and a
    bounded least-squares solve) must be reached within 1 mm, and no joint may leave
    its limits, reachable or not."""
    bpy, r = rigs
    from piano_anim.blender import hand_rig as hr
    from piano_anim.blender import scene as sc

    rng = np.random.default_rng(7)
    reached, errors, out_of_reach = 0, [], 0
    for side, rig in r.items():
        wrist0, angles = _rest_pose(bpy, rig, side)
        pb = rig.armature.pose.bones[rig.wrist]
        rot = np.array(pb.matrix)[:3, :3]
        for i, rest_key in enumerate(sc.REST_KEYS[side], 1):
            f = rig.geometry.finger(i)
            keys = rng.choice(np.arange(kb.LOWEST_PITCH, kb.HIGHEST_PITCH + 1), 7, replace=False)
            for key in list(keys) + [rest_key]:
                key = int(key)
                centre = np.array(sc.pad_point(key, i))
                wrist = wrist0 + (centre - np.array(sc.pad_point(rest_key, i))) * (1, 0, 0)
                hr.set_wrist(rig, wrist, sc.wrist_rotation(side))
                black = bool(kb.is_black(key))
                dx = rng.uniform(-4, 4) if black else rng.uniform(-8, 8)
                dy = rng.uniform(-15, 15) if black else rng.uniform(-10, 20)
                target = centre + np.array([dx, dy, 0.0]) * 1e-3
                target[1] = np.clip(target[1], 0.003 if not black else kb.BLACK_KEY_FRONT_Y + 0.008, 0.145)
                rig.place_ik_target(i, target)
                bpy.context.view_layer.update()
                err = np.linalg.norm(rig.fingertip_world(i) - target)
                assert _limit_violation(rig, i) < 0.5, (side, i, key)
                if err < 1e-5:
                    reached += 1
                    errors.append(err)
                    continue
                # not exactly on target: then it must be out of reach (at least 0.1 mm
                # away for a finger that keeps 2 degrees inside every limit), or within
                # 1 mm of a target on the edge of the reach
                local = rot.T @ (target - wrist)
                miss = _numeric_reach(f, local)
                if miss < 1e-4:
                    assert err < 1e-3, (side, i, kb.pitch_name(key), err, miss)
                    reached += 1
                    errors.append(err)
                else:
                    out_of_reach += 1
    assert reached >= 25 and out_of_reach >= 5  # neither half of the test is vacuous
    print(f"IK: {reached} reached, errors (mm) {np.round(np.sort(errors)[-4:] * 1000, 4)}; {out_of_reach} out of reach")


def test_posing_workspaces_are_inside_the_rigs_ik_reach(rigs):
    """Posing and motion judge reach by the hand model's workspaces (posing.reach): the
    rig's IK reaches every target that model has in reach, and leaves one out of it no
    farther off than the model's gap. Targets on the faces of every finger's workspace
    and 3 mm either side (benchmarks/rig_reach.py's samples, which it takes on a finer
    grid), both hands, IK from the natural curl."""
    bpy, r = rigs
    from piano_anim.assets.hand_size import hand_size
    from piano_anim.blender import hand_rig as hr
    from piano_anim.posing.kinematics import hand_model, to_world, wrist_frames
    from piano_anim.posing.reach import workspace_gap

    model = hand_model(hand_size("M"))
    inside_worst, excess, outside = 0.0, 0.0, 0
    for side, rig in r.items():
        loc, rot = np.array([0.1 if side == "R" else -0.1, -0.08, 0.06]), np.radians([8.0, 0.0, 0.0])
        hr.set_wrist(rig, loc, np.degrees(rot))
        for f in range(1, 6):
            for face in FACES:
                s = face_samples(model, f - 1, face, n=3, offsets_mm=(-3, 0, 3))
                hand_p = model.from_local(model.local_point(s[:, 0], s[:, 1], s[:, 2], np.full(len(s), f - 1)), f - 1)
                gap = workspace_gap(model, np.full(len(s), f), hand_p)
                for target, g in zip(to_world(hand_p, *wrist_frames(loc, rot, side), side), gap):
                    hr.set_fk(rig, f, hr.natural_curl(side, f))
                    rig.place_ik_target(f, target)
                    rig.set_ik_influence(f, 1.0)
                    bpy.context.view_layer.update()
                    miss = float(np.linalg.norm(rig.fingertip_world(f) - target))
                    if g <= 0.0:
                        inside_worst = max(inside_worst, miss)
                    else:
                        excess = max(excess, miss - g)
                        outside += g > 0.002
    assert outside >= 100  # the outer targets are out of the model's reach
    assert inside_worst < 1e-4, inside_worst
    assert excess < 5e-5, excess


def test_out_of_reach_targets_leave_joints_at_their_limits(rigs):
    bpy, r = rigs
    rig = r["R"]
    lengths = {b.name: b.length for b in rig.armature.data.bones}
    for i in range(1, 6):
        f = rig.geometry.finger(i)
        base = np.array(f.base)
        for far in (base + 0.5 * np.array(f.direction), base + (0.0, 0.0, -0.4), base + (0.3, -0.2, 0.1)):
            rig.place_ik_target(i, far)
            bpy.context.view_layer.update()
            tip = rig.fingertip_world(i)
            assert np.all(np.isfinite(tip))
            assert _limit_violation(rig, i) < 0.5
            at_limit = 0
            for joint, bone in zip(f.joints, rig.chain(i)):
                for a, v in _ik_angles(rig, joint, bone).items():
                    if a in joint.limits and min(abs(v - joint.limits[a][0]), abs(v - joint.limits[a][1])) < 1.0:
                        at_limit += 1
            # either some joint sits at a limit, or the chain is straight and points at
            # the target (the best an unstretchable chain can do)
            reach = np.linalg.norm(tip - base)
            straight = (
                abs(reach - f.reach) < 5e-4
                and abs(np.linalg.norm(far - tip) - (np.linalg.norm(far - base) - f.reach)) < 1e-3
            )
            assert at_limit >= 1 or straight, (i, far)
            # bones keep their length (no stretch), the chain stays connected
            ev = rig.armature.evaluated_get(bpy.context.evaluated_depsgraph_get())
            for b in rig.chain(i):
                pb = ev.pose.bones[b]
                assert (pb.tail - pb.head).length == pytest.approx(lengths[b], rel=1e-4)
