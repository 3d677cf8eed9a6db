"""A held pad's target slides along its key's top into its finger's reach from the wrist
as it is (motion.finger_reach.reachable_on_key, fingertips._held_in_reach): checked on
targets a wrist raised or moved along leaves just out of reach, against a search of the
whole key top; and a key the next pose does not hold rising once out of its finger's
reach (posing.arrival.last_chord) in the motion built for a hand-made plan."""

import numpy as np
import pytest

from piano_anim.assets import keyboard as kb
from piano_anim.assets.hand_size import hand_size
from piano_anim.motion import constants as C
from piano_anim.motion import finger_reach as fr
from piano_anim.posing.kinematics import hand_model, to_hand, wrist_frames
from piano_anim.posing.reach import finger_gap, in_workspace

SIZE = hand_size("M")
MODEL = hand_model(SIZE)


def _gap(p, f, loc, rot, side):
    h = to_hand(p, *wrist_frames(loc, rot, side), side)
    return finger_gap(MODEL, f - 1, h)


def _best_on_key(pitch, f, loc, rot, side, step=0.001):
    """Smallest gap of any point of the key's pressed top (HELD_EDGE inside the part of
    it the target is on), by a grid search."""
    rects = kb.key_top_rects(pitch)
    out = np.inf
    for x0, x1, y0, y1 in {rects[0], rects[1]}:
        xs = np.arange(x0 + C.HELD_EDGE, x1 - C.HELD_EDGE + 1e-9, step)
        ys = np.arange(y0 + C.HELD_EDGE, y1 - C.HELD_EDGE + 1e-9, step)
        X, Y = (a.ravel() for a in np.meshgrid(xs, ys))
        P = np.column_stack([X, Y, kb.key_top_z(np.full(len(X), pitch), Y, kb.KEY_PRESS_ANGLE)])
        n = len(P)
        out = min(out, float(_gap(P, f, np.repeat(loc, n, 0), np.repeat(rot, n, 0), side).min()))
    return out


@pytest.mark.parametrize("side", ["R", "L"])
def test_a_held_target_just_out_of_reach_slides_on_its_key_into_reach(side):
    rng = np.random.default_rng(5)
    slid = 0
    for _ in range(60):
        f = int(rng.integers(1, 6))
        pitch = int(rng.integers(48, 73))
        black = bool(kb.is_black(pitch))
        y = rng.uniform(0.065, 0.09) if black else rng.uniform(0.01, 0.04)
        x = float(kb.key_centre_x(pitch)) + rng.uniform(-2, 2) * 1e-3
        target = np.array([[x, y, float(kb.key_top_z(pitch, y, kb.KEY_PRESS_ANGLE))]])
        rot = np.radians([[rng.uniform(0, 10), 0.0, rng.uniform(-10, 10)]])
        # a wrist from which the finger reaches the target, then raised until it does not
        sign = 1.0 if side == "R" else -1.0
        base = np.array([[x - sign * (0.02 * (f - 3)), -0.085, 0.03]])
        lifts = np.arange(0.0, 0.06, 0.0005)
        gaps = np.array([_gap(target, f, base + [[0, 0, dz]], rot, side)[0] for dz in lifts])
        inside = np.flatnonzero(gaps <= 0.0)
        if not len(inside):
            continue
        loc = base + [[0, 0, lifts[inside[-1]] + rng.uniform(0.001, 0.006)]]
        gap = _gap(target, f, loc, rot, side)[0]
        if gap <= 0.0:
            continue
        out = fr.reachable_on_key(target, f, loc, rot, side, SIZE)[0]
        # on the same key's pressed top, inside its outline
        assert fr.key_under(out[:1], out[1:2])[0] == pitch
        assert out[2] == pytest.approx(float(kb.key_top_z(pitch, out[1], kb.KEY_PRESS_ANGLE)), abs=1e-9)
        best = _best_on_key(pitch, f, loc, rot, side)
        after = _gap(out[None], f, loc, rot, side)[0]
        if best <= 1e-4:  # the key has a place in reach: the slide finds it (or nearly)
            assert after <= C.HELD_SLIDE_GAP[0], (f, pitch, gap, best, after)
            slid += 1
        assert after <= gap + 1e-9  # never further out than it was
    assert slid >= 10


def test_targets_in_reach_or_far_out_of_it_stay():
    loc = np.array([[0.0, -0.085, 0.045]])
    rot = np.radians([[5.0, 0.0, 0.0]])
    in_reach = 0
    for f, pitch in ((1, 55), (3, 60), (5, 67)):
        y = 0.02
        x = float(kb.key_centre_x(pitch))
        target = np.array([[x, y, float(kb.key_top_z(pitch, y, kb.KEY_PRESS_ANGLE))]])
        for far in (0.0, 0.05):  # as it is, and the wrist 5 cm away along the keys
            here = loc + [[far, 0.0, 0.0]]
            g = _gap(target, f, here, rot, "R")[0]
            out = fr.reachable_on_key(target, f, here, rot, "R", SIZE)
            if g <= 0.0 or far:
                np.testing.assert_array_equal(out, target)
            in_reach += g <= 0.0
    assert in_reach  # the case of a target in reach was looked at


def test_a_key_the_next_pose_does_not_hold_rises_once_out_of_reach():
    """The thumb holds C6 while the hand leaves for C4 two octaves down (little finger):
    where the next chord's pose holds C6 too (``FingeredChord.held``), motion keeps it
    down; where it does not (a legato overlap, a key the fingering let go, posing's palm
    rule), the key rises before the hand takes it out of the thumb's reach, instead of
    IK dragging the pad across the keys while the key stays down."""
    from dataclasses import replace

    from motion_fixtures import key_poses, performance_from, pose_plan

    from piano_anim.motion.build import build_motion

    perf = performance_from([(84, 0.0, 2.0, 80, "R"), (60, 0.5, 1.0, 80, "R")])
    poses = key_poses(perf, "R")
    assert poses[1].source.held and poses[1].source.held[0][1] == 1
    held = build_motion(pose_plan(perf, {"R": poses}))
    let_go = [poses[0], replace(poses[1], source=replace(poses[1].source, held=()))]
    motion = build_motion(pose_plan(perf, {"R": let_go}))
    c6 = next(n for n in perf.notes if n.pitch == 84)
    assert c6 not in held.unheld
    assert c6 in motion.unheld and motion.unheld[c6].release_s < 0.5, motion.unheld.get(c6)


@pytest.mark.parametrize("side", ["R", "L"])
def test_the_slide_fades_out_as_the_hand_leaves_without_a_jump(side):
    """A wrist rising away from a held target (in 0.25 mm steps): the target slides on its
    key the whole way while that brings it within HELD_SLIDE_GAP[0] of the finger's reach,
    in part up to HELD_SLIDE_GAP[1] (the pad then left short of the reach), then not at
    all: the slide fades out as the hand leaves, with no jump between two steps."""
    f, pitch, y = 3, 62, 0.03
    x = float(kb.key_centre_x(pitch)) + 0.004 * (1 if side == "R" else -1)
    target = np.array([[x, y, float(kb.key_top_z(pitch, y, kb.KEY_PRESS_ANGLE))]])
    rot = np.radians([[5.0, 0.0, 0.0]])
    base = np.array([[x, -0.085, 0.03]])
    lifts = np.arange(0.0, 0.08, 0.00025)
    outs, after = [], []
    for dz in lifts:
        loc = base + [[0.0, 0.0, dz]]
        out = fr.reachable_on_key(target, f, loc, rot, side, SIZE)
        outs.append(out[0])
        after.append(_gap(out, f, loc, rot, side)[0])
    slide = np.linalg.norm(np.array(outs) - target[0], axis=1)
    after = np.array(after)
    slid = np.flatnonzero(slide > 0.0)
    assert len(slid) >= 4 and (after[slid] <= C.HELD_SLIDE_GAP[0] + 1e-6).any()  # the whole way
    assert (after[slid] > C.HELD_SLIDE_GAP[0] + 1e-6).any()  # in part
    assert (slide[slid[-1] + 1 :] == 0.0).all() and slid[-1] < len(lifts) - 1  # then none
    assert np.abs(np.diff(slide)).max() < 0.3 * slide.max()  # no jump


@pytest.mark.parametrize("side", ["R", "L"])
@pytest.mark.parametrize("finger", [1, 3])
def test_a_stretched_finger_comes_back_into_reach_over_its_lift_off_without_a_jump(side, finger):
    """A finger lifting off a key its hand has left behind (the key held to the last
    moment of a fast leap): its lift-off key, kept as it is, 25 mm beyond the relaxed
    workspace, and free keys after it that ``_within_reach`` pulls into reach. The
    target goes from the lift-off's place (in the hand's frame) into reach over
    LIFTOFF_TIME: no move of more than the evaluator's JUMP_DISTANCE within its
    JUMP_TIME (pulled at once, it moved the whole 25 mm within a millisecond), inside the
    relaxed workspace from then on; the lift-off key stays."""
    from piano_anim.blender.evaluate import JUMP_DISTANCE, JUMP_TIME
    from piano_anim.motion import fingertips as ft
    from piano_anim.motion.wrist_arc import WristPath

    sign = 1.0 if side == "R" else -1.0
    times = np.array([0.0, 0.4, 0.8])
    loc = np.array([[0.0, -0.085, 0.05], [sign * 0.04, -0.085, 0.05], [sign * 0.08, -0.085, 0.05]])
    wrist = WristPath(times, loc, np.zeros((3, 3)), np.array([0.8]), np.array([0.8]))
    far = np.array([[-sign * 0.09, 0.12, 0.03]])  # left behind, beyond reach
    lift_t = 0.2
    inside = fr.reachable_above_keys(far, finger, loc[:1] + [[sign * 0.02, 0.0, 0.0]], np.zeros((1, 3)), side, SIZE)
    out = (far - inside) / np.linalg.norm(far - inside)
    lift = inside + 0.025 * out  # 25 mm beyond the relaxed workspace
    pitch = 60
    y = 0.03
    key = [float(kb.key_centre_x(pitch)), y, float(kb.key_top_z(pitch, y, kb.KEY_PRESS_ANGLE))]
    # (a free key 1 ms after the lift-off's: the wrist's keys are dense in a fast leap)
    t = np.array([0.0, 0.1, lift_t - 0.001, lift_t, lift_t + 0.001, 0.3, 0.5, 0.7])
    pos = np.array([key, key, lift[0], lift[0], lift[0], far[0], far[0], far[0]])
    kind = np.array([ft.WAIT, ft.CONTACT, ft.CONTACT, ft.HOVER, ft.WAIT, ft.WAIT, ft.WAIT, ft.WAIT])
    t2, pos2, kind2 = ft._within_reach(t, pos, kind, finger, wrist, side, SIZE)
    assert np.allclose(pos2[t2 == lift_t], lift)  # the lift-off key as it was
    grid = np.arange(lift_t, 0.7, 0.0005)
    p = np.column_stack([np.interp(grid, t2, pos2[:, d]) for d in range(3)])
    ahead = np.column_stack([np.interp(grid + JUMP_TIME, t2, pos2[:, d]) for d in range(3)])
    assert np.linalg.norm(ahead - p, axis=1).max() < JUMP_DISTANCE / 4
    later = t2 >= lift_t + C.LIFTOFF_TIME
    wl, wr = wrist_frames(*ft._wrist_at(wrist, t2[later]), side)
    h = to_hand(pos2[later], wl, wr, side)
    slack = fr.relaxed_slack(SIZE, finger)
    assert in_workspace(MODEL, finger - 1, h, 1e-4, slack).all()
