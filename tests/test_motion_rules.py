"""Motion rules on small hand-made performances: key timing at any frame rate, repeated
notes, pedals, the wrist arc (eq. 17), compensation (6.3), non-instructed fingers
(eqs. 18-19) and the reaching profile."""

import numpy as np
import pytest
from motion_fixtures import (
    at_poses,
    deepest_below_keys,
    holds_off,
    onsets_off,
    performance_from,
    pose_plan,
    posed,
    with_poses,
)

from piano_anim.assets import keyboard as kb
from piano_anim.motion import constants as C
from piano_anim.motion.build import build_motion
from piano_anim.motion.finger_dependence import dependence
from piano_anim.motion.reaching import lift_profile, minimum_jerk
from piano_anim.motion.wrist_arc import eq17_lift
from piano_anim.score.model import PedalInterval

A = kb.KEY_PRESS_ANGLE
HOLD = 2 + len(C.STRIKE_EASE_AT)  # a stroke's keys: strike, the strike's ease keys, onset, hold end, up


def build(notes, pedals=(), fps=30.0):
    perf = performance_from(notes, pedals)
    plan = pose_plan(perf)
    return perf, plan, build_motion(plan, fps=fps)


def at(curve, t, col=None):
    v = curve.values if col is None else curve.values[:, col]
    return np.interp(t, curve.times, v)


def reaches(motion, finger, tip, t, tol, side="R"):
    """(len(t),) bool: is ``tip`` (3,) within ``tol`` (m) of the ``side`` hand's
    ``finger``'s workspace (posing's model of the medium hand, no REACH_SLACK) from the
    wrist of ``motion`` at times ``t``?"""
    from piano_anim.assets.hand_size import hand_size
    from piano_anim.posing.kinematics import hand_model, to_hand, wrist_frames
    from piano_anim.posing.reach import in_workspace

    t = np.atleast_1d(t)
    hand = motion.hands[side]
    loc = np.column_stack([at(hand.wrist_location, t, d) for d in range(3)])
    rot = np.column_stack([at(hand.wrist_rotation, t, d) for d in range(3)])
    wl, r = wrist_frames(loc, rot, side)
    return in_workspace(
        hand_model(hand_size("M")), finger - 1, to_hand(np.tile(tip, (len(t), 1)), wl, r, side), tol, slack=0.0
    )


@pytest.mark.parametrize("fps", [24.0, 30.0, 60.0])
@pytest.mark.parametrize("rate", [4.0, 10.0, 16.0])
def test_repeated_notes_are_down_at_each_onset_and_seen_up_between(fps, rate):
    step = 1.0 / rate
    notes = [(64, i * step, (i + 1) * step, 90, "R") for i in range(12)]  # legato: end = next start
    _, _, motion = build(notes, fps=fps)
    key = motion.keys[64]
    frames = np.arange(0, 12 * step, 1.0 / fps)
    for i in range(11):
        a, b = i * step, (i + 1) * step
        assert at(key, a) == pytest.approx(A, abs=1e-12)
        # held to the note's end less UNHELD_ALLOWANCE, then risen (part-way, struck again)
        assert key.times[np.searchsorted(key.times, a) + 1] == pytest.approx(b - C.UNHELD_ALLOWANCE)
        between = (key.times > a) & (key.times < b)
        assert np.any(key.values[between] <= (1.0 - C.REPEAT_RISE) * A + 1e-12)
        # All that is in the last UNHELD_ALLOWANCE of the note, so a rendered frame shows
        # the key risen well up at 60 fps, by a quarter of its travel at 30, less at 24
        # (the sub-frames, which the evaluation samples, have it all).
        seen = frames[(frames > a) & (frames < b)]
        assert at(key, seen).min() < (1.0 - {24.0: 0.1, 30.0: 0.2, 60.0: 0.45}[fps]) * A


def test_key_timing_is_exact_seconds_at_any_frame_rate():
    notes = [(60, 0.5, 1.0, 80, "R"), (62, 1.25, 1.7, 80, "R"), (55, 0.5, 1.6, 60, "L")]
    keys = {fps: build(notes, fps=fps)[2].keys for fps in (24.0, 25.0, 30.0, 60.0)}
    for _fps, k in keys.items():
        np.testing.assert_array_equal(k[60].times, keys[30.0][60].times)
    k = keys[30.0][60]
    assert at(k, 0.5) == A and at(k, 1.0 - C.RELEASE_TIME / 2) == A  # fully down from onset to release
    assert k.times[HOLD] == 1.0 - C.RELEASE_TIME / 2  # half way up exactly at the note's end
    assert at(k, 1.0) == pytest.approx(A / 2)
    assert at(k, 1.0 + C.RELEASE_TIME) == 0.0 and at(k, 0.5 - 0.05) == 0.0


def test_pedals_go_down_and_up_with_their_intervals_even_for_a_quick_change():
    pedals = (
        PedalInterval("sustain", 0.2, 1.0),
        PedalInterval("sustain", 1.02, 2.0),
        PedalInterval("soft", 0.5, 1.5),
        PedalInterval("sostenuto", 0.3, 0.9),
    )
    _, _, motion = build([(60, 0.5, 1.5, 80, "R")], pedals)
    assert set(motion.pedals) == {"sustain", "soft", "sostenuto"}
    sus = motion.pedals["sustain"]
    for t in (0.2, 0.6, 1.0, 1.02, 1.5, 2.0):
        assert at(sus, t) == 1.0
    assert at(sus, 1.01) == 0.0  # the pedal change is seen up
    assert at(sus, 0.1) == 0.0 and at(sus, 2.2) == 0.0
    assert at(motion.pedals["soft"], 1.0) == 1.0 and at(motion.pedals["soft"], 1.6) == 0.0


def test_wrist_is_at_each_key_pose_at_the_onset_and_highest_mid_transition():
    notes = [(60, 0.0, 0.5, 100, "R"), (72, 1.5, 2.0, 100, "R")]
    perf, plan, motion = build(notes)
    wrist = motion.hands["R"].wrist_location
    for kp in plan.hands["R"].optimised:
        np.testing.assert_allclose([at(wrist, kp.time, d) for d in range(3)], kp.wrist.position, atol=1e-12)
    between = wrist.times <= 1.5  # (after its last chord the hand moves aside)
    z = wrist.values[between, 2]
    leave, arrive = 0.5, 1.5  # released at 0.5, well before it must leave
    peak_t = wrist.times[between][np.argmax(z)]
    assert peak_t == pytest.approx(0.5 * (leave + arrive), abs=0.05)
    p0, p1 = (np.array(kp.wrist.position) for kp in plan.hands["R"].optimised)
    lift = eq17_lift(100, arrive - leave, np.linalg.norm(p1 - p0))
    assert z.max() == pytest.approx(0.5 * (p0[2] + p1[2]) + lift, abs=1e-4)


def test_eq17_lift_grows_with_velocity_and_time_and_shrinks_with_translation():
    assert eq17_lift(127, 1.0, 0.05) > eq17_lift(40, 1.0, 0.05)
    assert eq17_lift(90, 0.8, 0.05) > eq17_lift(90, 0.2, 0.05)
    assert eq17_lift(90, 1.0, 0.02) > eq17_lift(90, 1.0, 0.30)  # "inversely proportionate"
    assert eq17_lift(127, 10.0, 0.0) == pytest.approx(C.LIFT_BASE_HEIGHT)


def _after_onset(velocity):
    _, plan, motion = build([(60, 0.0, 1.0, velocity, "R"), (60, 2.0, 2.5, velocity, "R")])
    wrist = motion.hands["R"].wrist_location
    z0 = plan.hands["R"].optimised[0].wrist.position[2]
    t = wrist.times[(wrist.times > 0) & (wrist.times <= C.COMPENSATION_TIME)]
    return wrist.values[(wrist.times > 0) & (wrist.times <= C.COMPENSATION_TIME), 2] - z0, t


def test_wrist_compensation_up_down_for_soft_and_down_up_down_for_loud_notes():
    soft, _ = _after_onset(40)
    loud, _ = _after_onset(120)
    assert soft.min() >= -1e-12 and soft.max() > 0  # up, then back down
    first_down = np.argmax(loud < 0)
    assert loud[first_down] < 0 and loud[first_down:].max() > 0  # down, up, down
    assert abs(loud[-1]) < 1e-9 and abs(soft[-1]) < 1e-9
    assert np.abs(loud).max() > np.abs(soft).max()  # scaled by velocity


def test_dependence_follows_the_finger_slopes():
    striking = np.array([[False, False, False, True, False], [True, False, False, False, False]])
    dep = dependence(striking)
    assert dep[0, 3] == 0.0 and dep[1, 0] == 0.0  # strikers are exactly on their keys
    assert dep[0, 2] > dep[0, 1] > 0  # ring drags the middle finger more than the index
    assert dep[0, 4] > dep[1, 4]  # and the little finger more than the thumb does
    both = dependence(np.array([[False, False, True, True, False]]))
    assert both[0, 4] == pytest.approx(np.mean(np.array(C.FINGER_SLOPES)[4, [2, 3]]))  # eq. 18


def test_waiting_finger_dips_with_its_striking_neighbour_and_comes_back():
    # The fixture plays E4 with the middle finger of a hand over C..G: the ring finger
    # waits over F and follows the strike (eqs. 18-19).
    notes = [(60, 0.0, 0.4, 90, "R"), (64, 1.0, 1.5, 90, "R")]
    _, plan, motion = build(notes)
    kp = plan.hands["R"].optimised[1]
    assert kp.source.fingers == (3,) and not kp.instructed[3]
    ring = motion.hands["R"].fingertip_targets[4]
    wait_z = kp.fingertips[3][2]
    dip = wait_z - at(ring, 1.0, 2)
    dep = dependence(np.array([[False, False, True, False, False]]))[0, 3]
    # (to within 0.1 mm: free targets are kept inside the finger's reach from the wrist,
    # fingertips._within_reach, which moves this fixture's waiting place a few hundredths)
    assert dip == pytest.approx(min(dep * (C.APPROACH_LIFT + kb.KEY_DIP), wait_z - C.HOVER_CLEARANCE), abs=1e-4)
    assert at(ring, 1.0 + C.SYMPATHY_RETURN_TIME, 2) == pytest.approx(wait_z, abs=1e-4)
    assert at(ring, 1.0, 0) == pytest.approx(kp.fingertips[3][0], abs=1e-4)  # waits where it was placed
    # The ring finger's dip is clamped (it would reach the key); the index finger, waiting
    # over D, is not: its dip is eq. 18-19 itself, Dep(index) x Y_max.
    assert not kp.instructed[1]
    index = motion.hands["R"].fingertip_targets[2]
    wait_z = kp.fingertips[1][2]
    dep = dependence(np.array([[False, False, True, False, False]]))[0, 1]
    assert dep == pytest.approx(C.FINGER_SLOPES[1][2]) and dep > 0  # one striker: S[index][middle]
    expected = dep * (C.APPROACH_LIFT + kb.KEY_DIP)
    assert 1e-3 < expected < wait_z - C.HOVER_CLEARANCE - 1e-3  # well clear of the clamp
    assert wait_z - at(index, 1.0, 2) == pytest.approx(expected, abs=1e-4)
    assert at(index, 1.0 + C.SYMPATHY_RETURN_TIME, 2) == pytest.approx(wait_z, abs=1e-4)
    assert at(index, 1.0, 0) == pytest.approx(kp.fingertips[1][0], abs=1e-4)


def test_minimum_jerk_profile():
    tau = np.linspace(0, 1, 101)
    s = minimum_jerk(tau)
    assert s[0] == 0 and s[-1] == 1 and s[50] == pytest.approx(0.5)
    v = np.gradient(s, tau)
    assert abs(v[0]) < 1e-3 and abs(v[-1]) < 1e-3 and v[50] == pytest.approx(1.875, abs=1e-3)  # bell, peak 15/8
    assert np.all(np.diff(s) >= 0)
    lp = lift_profile(tau)
    assert lp[50] == 1 and lp[0] == 0 and lp[-1] == 0


def test_fingers_that_wait_keep_apart_and_spacing_is_reported():
    notes = [(60 + d, 0.3 * i, 0.3 * i + 0.25, 80, "R") for i, d in enumerate([0, 2, 4, 5, 7, 5, 4, 2, 0])]
    _, _, motion = build(notes)
    assert motion.report["min_fingertip_x_gap_R"] >= C.MIN_FINGERTIP_GAP - 1e-6
    assert motion.report["min_fingertip_distance_R"] >= C.MIN_FINGERTIP_GAP - 1e-6


def test_rolled_chord_strikes_each_key_at_its_own_onset():
    notes = [(p, 0.04 * i, 1.0, 80, "R") for i, p in enumerate((60, 64, 67, 72))]
    perf, plan, motion = build(notes)
    assert len(plan.hands["R"].optimised) == 1 and plan.hands["R"].optimised[0].source.chord.roll == 1
    assert not onsets_off(motion, plan) and not holds_off(motion, plan)
    assert deepest_below_keys(motion) <= 1e-6
    assert at(motion.keys[72], 0.04) == 0.0  # the top note is still up when the second sounds


def test_legato_keys_are_held_to_their_end_unless_the_hand_must_leap():
    from piano_anim.motion import build as motion_build

    _, plan, near = build([(60, 0.0, 1.0, 80, "R"), (62, 1.0, 1.5, 80, "R")])
    assert near.keys[60].times[HOLD] == 1.0 - C.RELEASE_TIME / 2  # held to the note's end (the next onset)
    _, plan, far = build([(60, 0.0, 1.0, 80, "R"), (84, 1.0, 1.5, 80, "R")])
    rise, back_up = far.keys[60].times[HOLD], far.keys[60].times[HOLD + 1]
    wrist = far.hands["R"].wrist_location
    moved = np.linalg.norm(wrist.values - wrist.values[0], axis=1)
    leaves = wrist.times[np.argmax(moved > 1e-9)]
    assert (
        rise < back_up < 1.0 and leaves < back_up
    )  # the hand sets off, the finger follows as far as it can, then is off the key
    reach = np.linalg.norm([at(wrist, back_up, d) - wrist.values[0, d] for d in range(3)])
    assert reach == pytest.approx(C.HOLD_REACH, abs=0.005)
    assert far.report["notes_released_early"] == 1
    assert not holds_off(far, plan)
    # the note is reported as not held, with why and when its key starts rising
    (note, unheld), *others = far.unheld.items()
    assert note.pitch == 60 and not others and not near.unheld
    assert unheld.reason == motion_build.UNHELD_REASONS[1] and unheld.release_s == pytest.approx(rise)


def test_a_held_key_is_let_go_before_the_moving_wrist_takes_its_finger_out_of_reach():
    """C4 + F4 (fingers 1 and 4) held to 0.5 s, D4 (finger 2) from 0.5 s. With the wrist
    of D4 shifted towards the thumb by less than HOLD_REACH but far enough that the ring
    finger cannot stay on F4 on the way there, F4 rises before the wrist would drag its
    fingertip off; C4, in reach all along, and F4 without the shift are held to their end.
    (Where the wrist arrives short of D4's pose, posing.arrival, F4 stays down: that is
    left out here, as for a chord F4 is not part of.)"""
    from dataclasses import replace

    from piano_anim.posing.model import WristPose

    notes = [(60, 0.0, 0.5, 80, "R"), (65, 0.0, 0.5, 80, "R"), (62, 0.5, 1.0, 80, "R")]
    perf = performance_from(notes)
    plan = posed(perf)
    first, second = plan.hands["R"].optimised
    assert [kp.source.fingers for kp in (first, second)] == [(1, 4), (2,)]
    motion = build_motion(plan, fps=30.0)
    assert motion.keys[65].times[HOLD] == 0.5 - C.RELEASE_TIME / 2 and motion.report["notes_released_early"] == 0
    (x, y, z), rot = second.wrist.position, second.wrist.rotation
    plan = with_poses(plan, "R", [first, replace(second, wrist=WristPose((x - 0.8 * C.HOLD_REACH, y, z), rot))])
    assert build_motion(plan, fps=30.0).report["notes_released_early"] == 0  # arriving short
    assert plan.hands["R"].optimised[1].arrival is not None
    moved = build_motion(at_poses(plan), fps=30.0)
    assert moved.report["notes_released_early"] == 1
    assert moved.keys[60].times[HOLD] == 0.5 - C.RELEASE_TIME / 2  # the thumb's key, in reach, is held
    assert moved.keys[65].times[HOLD + 1] < 0.5

    # while F4 is down its contact point is (nearly) in the ring finger's reach; until
    # 0.5 s it would not be
    t = np.linspace(0.0, 0.5, 101)
    down = np.array([at(moved.keys[65], tt) for tt in t]) > 0.0
    f4_in_reach = reaches(moved, 4, first.fingertips[3], t, 1.5 * C.HELD_REACH_TOL)
    assert f4_in_reach[down].all() and not f4_in_reach.all()


def test_an_idle_hand_moves_aside_for_the_other_and_is_back_for_its_next_chord(monkeypatch):
    """Middle C passed from hand to hand (as in a beginner's first piece): the right hand
    plays it, the left hand plays it 2 s later, then the right again. While one plays,
    the other is up and away, its fingertips with it; each is on its pose at its onsets."""
    notes = [(60, 0.0, 1.0, 80, "R"), (60, 3.0, 4.0, 80, "L"), (60, 6.0, 7.0, 80, "R")]
    perf, plan, motion = build(notes)
    for side in "RL":
        wrist = motion.hands[side].wrist_location
        for kp in plan.hands[side].optimised:
            np.testing.assert_allclose([at(wrist, kp.time, d) for d in range(3)], kp.wrist.position, atol=1e-9)

    def tips(side, t):
        hand = motion.hands[side]
        return np.array([[at(hand.fingertip_targets[f], tt, d) for d in range(3)] for f in range(1, 6) for tt in t])

    # the left hand waits aside while the right plays (before its first chord), and so
    # does the right while the left plays
    for player, idle, t in (("R", "L", np.linspace(0.0, 1.0, 11)), ("L", "R", np.linspace(3.0, 4.0, 11))):
        a, b = tips(player, t), tips(idle, t)
        gap = np.linalg.norm(a[:, None] - b[None], axis=2).min()
        assert gap > 0.04, (player, idle, gap)
        wrist = motion.hands[idle].wrist_location
        rest = np.array(plan.hands[idle].optimised[0].wrist.position)
        moved = np.array([at(wrist, tt, 2) for tt in t]) - rest[2]
        assert moved.min() > 0.5 * C.IDLE_AWAY[2]  # up, the whole time
    # without the move aside the idle right hand is in the way (its thumb waits over C)
    monkeypatch.setattr(C, "IDLE_AWAY", (0.0, 0.0, 0.0))
    motion = build_motion(plan, fps=30.0)
    t = np.linspace(3.0, 4.0, 11)
    assert np.linalg.norm(tips("L", t)[:, None] - tips("R", t)[None], axis=2).min() < 0.03


@pytest.mark.parametrize("step", [0.25, 0.4])
def test_a_key_held_into_a_thumb_under_stays_down_to_its_end_and_the_wrist_moves_on_after(step):
    """C major up one octave, legato, 1 2 3 1 2 3 4 5: the middle finger holds E4 until
    the thumb, passed under, plays F4. The pose of F4 (the thumb's) is too far on for the
    middle finger, so the wrist is only part of the way there at F4's onset, with E4 and
    F4 both in reach, and covers the rest while F4 sounds: to F4's pose where the hold
    has time for it (0.4 s notes), straight on to G4's where not (0.25 s). Without that
    (every arrival at its pose) E4 rises as soon as the wrist sets off."""
    notes = [(p, step * i, step * (i + 1), 80, "R") for i, p in enumerate([60, 62, 64, 65, 67, 69, 71, 72])]
    perf = performance_from(notes)
    plan = posed(perf)
    poses = plan.hands["R"].optimised
    assert [kp.source.fingers for kp in poses[:4]] == [(1,), (2,), (3,), (1,)]
    assert poses[3].technique == "thumb_under"
    motion = build_motion(plan, fps=30.0)
    assert motion.report["notes_released_early"] == 0
    # E4 half up as F4 is down (rising faster where the wrist moves on: fingertips.ride_limits)
    e4 = motion.keys[64]
    assert 3 * step - C.MIN_RISE_TIME / 2 - 1e-9 <= np.mean(e4.times[HOLD : HOLD + 2]) <= 3 * step + 1e-9

    def wrist(t, of=motion):
        hand = of.hands["R"]
        return (
            np.array([[at(hand.wrist_location, t, d) for d in range(3)]]),
            np.array([[at(hand.wrist_rotation, t, d) for d in range(3)]]),
        )

    e_tip, f_tip = poses[2].fingertips[2], poses[3].fingertips[0]  # the middle finger's E4, the thumb's F4

    f_pose, e_pose = np.array(poses[3].wrist.position), np.array(poses[2].wrist.position)
    onset = 3 * step
    assert np.linalg.norm(wrist(onset)[0][0] - e_pose) < 0.5 * np.linalg.norm(f_pose - e_pose)
    assert reaches(motion, 3, e_tip, onset, C.HELD_REACH_TOL)[0]
    assert reaches(motion, 1, f_tip, onset, C.NEW_REACH_TOL)[0]
    # then on while F4 sounds (compared across the keys and along them: compensation
    # moves the wrist up and down meanwhile), the thumb on F4 all the while
    during = np.linspace(onset, onset + step, 401)
    to_f = min(np.linalg.norm(wrist(t)[0][0, :2] - f_pose[:2]) for t in during)
    assert (to_f < 1e-3) == (step == 0.4)
    assert reaches(motion, 1, f_tip, during[:-20], C.HELD_REACH_TOL).all()

    plain = build_motion(at_poses(plan), fps=30.0)
    assert plain.report["notes_released_early"] >= 1 and plain.keys[64].times[HOLD] < onset - 0.1
    np.testing.assert_allclose(wrist(onset, plain)[0][0], f_pose, atol=1e-9)


def test_a_hand_arriving_short_of_its_pose_sets_off_for_a_leap_when_its_keys_rise():
    """A legato arrival short of the pose catches up in the chord's hold, lengthened for it
    if need be, but not before a leap: a hand that must leap on (30 cm in 0.5 s) sets off
    when its keys rise, as from its pose, and from where it arrived. Lengthening the hold
    for the catch-up set it off late: in B-flat melodic minor, at the leap after a finger
    went over the thumb, the left hand, leaving on time, overtook the right one."""
    from piano_anim.motion.wrist_arc import wrist_path

    onset = np.array([0.0, 0.5, 1.0])
    release = onset + 0.05  # a short hold, then the leap
    location = np.array([[0.0, 0.0, 0.06], [0.02, 0.0, 0.06], [0.32, 0.0, 0.06]])
    rotation = np.zeros((3, 3))
    short_of_pose = (location[1:] - [[0.03, 0.0, 0.0], [0.0, 0.0, 0.0]], rotation[1:])
    args = (onset, onset, release, np.full(3, 0.05), np.full(3, 64.0), location, rotation, 30.0)
    at_pose, short = wrist_path(*args), wrist_path(*args, arrive=short_of_pose)
    assert short.leave[1] == at_pose.leave[1] == pytest.approx(release[1])
    hold = (short.times >= onset[1]) & (short.times <= short.leave[1])
    np.testing.assert_allclose(short.location[hold, 0], short_of_pose[0][0, 0], atol=1e-12)


def test_a_hand_arriving_short_before_a_rest_catches_up_before_it_moves_aside():
    """Into the last chord of a phrase (the hand moves aside after it) the wrist arrives
    short of the pose where a held key needs it, as into any other chord, and catches up
    in the chord's hold, before the move aside, which sets off from the pose, rather than
    arrive at the pose there and let the held key go (the end of every section of the
    Beringer exercises). Where the catch-up would run into the move aside, it arrives at
    the pose."""
    from piano_anim.motion.wrist_arc import wrist_path

    onset = np.array([0.0, 0.5])
    location = np.array([[0.0, 0.0, 0.06], [0.2, 0.0, 0.06]])
    rotation = np.zeros((2, 3))

    def x_at_onset(hold, short_by):
        arrive = (location[1:] - [short_by, 0.0, 0.0], rotation[1:])
        p = wrist_path(
            onset,
            onset,
            onset + hold,
            np.full(2, 0.05),
            np.full(2, 64.0),
            location,
            rotation,
            30.0,
            idle_away=C.IDLE_AWAY,
            arrive=arrive,
        )
        at, before_aside = np.interp([onset[1], onset[1] + hold + C.IDLE_SETTLE], p.times, p.location[:, 0])
        assert before_aside == pytest.approx(0.2, abs=1e-9)  # at the pose when the move aside sets off
        return at

    assert x_at_onset(0.4, 0.01) == pytest.approx(0.19, abs=1e-9)
    # 15 cm short: the catch-up (MIN_TRANSITION_TIME + 0.15 s at LEAP_SPEED) does not fit
    # in the 0.2 s before the move aside
    assert x_at_onset(0.0, 0.15) == pytest.approx(0.2, abs=1e-9)
    assert x_at_onset(0.4, 0.15) == pytest.approx(0.05, abs=1e-9)


def _assert_kept_keys_in_reach(motion, poses, side):
    """Over a legato line of single notes (``poses``, the ``side`` hand's key poses): at
    every onset where the key before is still down, both it and the new key are in reach
    of their fingers from the wrist as it is then; the others are the keys motion reports
    rising early."""
    kept = again = 0
    for before, after in zip(poses[:-1], poses[1:]):
        pitch, onset = before.source.chord.pitches[0], after.source.chord.notes[0].start
        if after.source.chord.pitches[0] == pitch:  # struck again: it rises in between
            again += 1
            continue
        # rising before it is half way up at the next onset: not kept
        if at(motion.keys[pitch], onset - C.RELEASE_TIME / 2 - 1e-4) < A - 1e-9:
            continue
        kept += 1
        f_held, f_new = before.source.fingers[0], after.source.fingers[0]
        assert reaches(motion, f_held, before.fingertips[f_held - 1], onset, C.HELD_REACH_TOL, side)[0]
        assert reaches(motion, f_new, after.fingertips[f_new - 1], onset, C.NEW_REACH_TOL, side)[0]
    assert kept == len(poses) - 1 - again - motion.report["notes_released_early"]


def test_where_no_wrist_on_the_way_keeps_a_held_key_a_shifted_or_turned_one_does(monkeypatch):
    """C major arpeggio, two octaves up and down, legato (1 2 3 1 2 3 5 3 2 1 3 2 1):
    where the wrist on the way between two poses cannot keep the held key and reach the
    next one, it arrives shifted, raised or turned (LEGATO_TURNS) where it can (the
    thumb's C4 into the index's E4, with the wrist lower): fewer keys rise early than
    with the way alone, and at every onset a held key reaches, both it and the new key
    are in reach of their fingers from the wrist as it is then."""
    from piano_anim.posing import arrival

    step = 0.25
    pitches = [60, 64, 67, 72, 76, 79, 84, 79, 76, 72, 67, 64, 60]
    perf = performance_from([(p, step * i, step * (i + 1), 80, "R") for i, p in enumerate(pitches)])
    plan = posed(perf)
    poses = plan.hands["R"].optimised
    assert [kp.source.fingers[0] for kp in poses] == [1, 2, 3, 1, 2, 3, 5, 3, 2, 1, 3, 2, 1]
    motion = build_motion(plan, fps=30.0)
    monkeypatch.setattr(arrival, "_LEGATO_TURNS", np.zeros((1, 6)))
    monkeypatch.setattr(arrival, "_refined", _found_nowhere)
    on_the_way = build_motion(arrival.with_arrivals(plan), fps=30.0)
    assert motion.report["notes_released_early"] < on_the_way.report["notes_released_early"]

    _assert_kept_keys_in_reach(motion, poses, "R")


def _found_nowhere(model, hp, moves, chord, held, start, bounds):
    return np.zeros(len(moves), bool), np.zeros((len(moves), 3)), np.zeros((len(moves), 3))


def test_where_no_turn_of_the_grid_keeps_a_held_key_a_place_near_the_next_pose_does(monkeypatch):
    """C dominant seventh arpeggio, left hand, two octaves up and down, legato: where
    neither the way nor the grid of turns keeps a held key and reaches the next chord's,
    a place near the next pose in all six coordinates (arrival._refined, within
    LEGATO_REFINE) does: fewer keys rise early than without it. At every onset a held key
    reaches, both it and the new key are in reach of their fingers from the wrist."""
    from piano_anim.posing import arrival

    step = 0.25
    pitches = [48, 52, 55, 58, 60, 64, 67, 70, 72, 70, 67, 64, 60, 58, 55, 52, 48]
    perf = performance_from([(p, step * i, step * (i + 1), 80, "L") for i, p in enumerate(pitches)])
    plan = posed(perf)
    poses = plan.hands["L"].optimised
    motion = build_motion(plan, fps=30.0)
    monkeypatch.setattr(arrival, "_refined", _found_nowhere)
    without = build_motion(arrival.with_arrivals(plan), fps=30.0)
    assert motion.report["notes_released_early"] < without.report["notes_released_early"]

    _assert_kept_keys_in_reach(motion, poses, "L")


@pytest.mark.parametrize("name", ["broken_chords_a_major", "broken_chords_e_major"])
def test_where_nothing_near_the_next_pose_keeps_a_held_key_a_place_near_the_pose_left_does(
    monkeypatch, shared_data, name
):
    """Beringer's broken chords, each hand alone: the index holds its key while the thumb
    takes one a third away (A3 then C#4 in the left hand of A major), whose pose is set
    for the notes after it (section 3.2), the held key 5 cm out of reach from there. A
    place near the pose the hand leaves (LEGATO_REFINE_LEAVING: it stays, the thumb
    reaches, then it follows) keeps the key down: fewer keys rise early than without it.
    At every onset a held key reaches, both it and
    the new key are in reach of their fingers from the wrist."""
    from piano_anim.posing import constants as posing_constants
    from piano_anim.posing.arrival import with_arrivals
    from piano_anim.score import load_performance

    full = load_performance(shared_data / "beringer" / "midi" / f"{name}.mid")
    early = {}
    for side in "LR":
        line = [n for n in full.notes if n.hand == side]
        # legato to the next onset (the file lets each key up a millisecond before it)
        ends = [b.start if b.start - a.end < C.LEGATO_OVERLAP else a.end for a, b in zip(line, line[1:])]
        perf = performance_from([(n.pitch, n.start, e, n.velocity, side) for n, e in zip(line, ends + [line[-1].end])])
        plan = posed(perf)
        motion = build_motion(plan, fps=30.0)
        _assert_kept_keys_in_reach(motion, plan.hands[side].optimised, side)
        with monkeypatch.context() as m:
            m.setattr(posing_constants, "LEGATO_REFINE_LEAVING", ((0.0, 0.0),) * 6)
            without = build_motion(with_arrivals(plan), fps=30.0)
        early[side] = (motion.report["notes_released_early"], without.report["notes_released_early"])
    assert sum(a for a, _ in early.values()) < sum(b for _, b in early.values()) - 2, early


def test_an_index_waiting_in_the_thumbs_place_rises_over_it_as_the_thumb_strikes_again():
    """The thumb lets its key up and strikes it again while the index waits over that key
    (Pachelbel at 196.0 s: the index over D5 for a finger-over, the hand's pose a
    crossover, where the thumb and the index may pass): the index rises over the thumb,
    CROSS_CLEARANCE above it; the two pads came within 3.3 mm. Beside the thumb (across
    the keys) it waits as it was."""
    from types import SimpleNamespace

    from piano_anim.motion import fingertips as ft
    from piano_anim.motion.model import Curve

    t = np.linspace(0.0, 0.4, 9)
    lift = 0.010 * np.sin(np.pi * t / 0.4)  # off the key and back
    thumb = np.column_stack([np.full(9, 0.129), np.full(9, 0.047), -0.008 + lift])
    kinds = np.array([ft.CONTACT] + [ft.HOVER] * 7 + [ft.CONTACT])
    poses = SimpleNamespace(side="R", onset=np.array([0.0, 0.4]), crossing=np.array([True, True]))

    def index_z(x):
        def path(pos, kind):
            return ft.FingerPath(t, pos.copy(), kind, Curve(t[:1], np.ones((1, 1))), 0)

        waiting = np.column_stack([np.full(9, x), np.full(9, 0.047), np.full(9, 0.010)])
        far = [np.column_stack([np.full(9, 0.2 + 0.03 * k), np.full(9, 0.04), np.zeros(9)]) for k in range(3)]
        paths = {1: path(thumb, kinds), 2: path(waiting, np.full(9, ft.WAIT))}
        paths.update({f: path(p, np.full(9, ft.WAIT)) for f, p in zip((3, 4, 5), far)})
        ft._keep_apart(paths, poses)
        return paths[2].pos[:, 2]

    over = index_z(0.129)
    assert np.all(over[1:-1] >= thumb[1:-1, 2] + C.CROSS_CLEARANCE - 1e-3)
    np.testing.assert_allclose(index_z(0.129 + 2 * C.MIN_FINGERTIP_GAP), 0.010)


@pytest.mark.parametrize("side", ["R", "L"])
def test_a_waiting_thumb_is_curled_within_its_limits(side):
    # The fixture's right hand plays D4 with the thumb, then E4 with the index; the left
    # hand C3 and D3 with fingers 5 and 4. After its stroke (or all along) the thumb
    # waits: its target is where the chain that reaches it (the FK pose, and what IK
    # reaches) has MCP and IP flexed THUMB_RELAXED_FLEX, not straight along the keys.
    from piano_anim.assets import hand_geometry as hg
    from piano_anim.assets.hand_size import hand_size
    from piano_anim.motion.finger_reach import fk_angles

    first, second = (62, 64) if side == "R" else (48, 50)
    _, plan, motion = build([(first, 0.0, 0.4, 90, side), (second, 1.0, 1.5, 90, side)])
    assert not plan.hands[side].optimised[1].instructed[0]  # the thumb plays nothing in the second chord
    hand = motion.hands[side]
    thumb = hg.hand_geometry("M", side).finger(1)
    t = np.array([0.8, 1.2, 1.45])  # between the notes, during the second
    target = np.column_stack([at(hand.fingertip_targets[1], t, d) for d in range(3)])
    loc = np.column_stack([at(hand.wrist_location, t, d) for d in range(3)])
    rot = np.column_stack([at(hand.wrist_rotation, t, d) for d in range(3)])
    fk = fk_angles(target, 1, loc, rot, side, hand_size("M"))
    for k in range(len(t)):
        angles = [{a: float(np.degrees(fk[f"thumb.0{j}"][k, n])) for n, a in enumerate("xyz")} for j in (1, 2, 3)]
        assert angles[1]["x"] >= C.THUMB_RELAXED_FLEX - 0.5, (t[k], angles)  # MCP
        assert angles[2]["x"] >= C.THUMB_RELAXED_FLEX - 0.5, (t[k], angles)  # IP
        assert hg.within_limits(thumb, angles, tol_deg=0.01)


def test_a_detached_chord_is_held_to_its_end_and_the_hand_leaps_late():
    """Presto's left hand: A1 + A2 to 0.179 s, then A2 C3 E3 at 0.357 s, 15 cm away. At
    ease (LEAP_SPEED, with the approach) the wrist would set off 18 ms after the onset and
    take A1 out of the little finger's reach; it waits for the keys to rise and makes the
    move in the time left, so both keys are held to their end. Three octaves up in the
    same time is a leap no hand makes after the note's end: the keys rise early, marked
    as the hand leaving."""
    from piano_anim.motion import build as motion_build

    chord = [(33, 0.0, 0.179, 80, "L"), (45, 0.0, 0.179, 80, "L")]
    _, plan, motion = build(chord + [(p, 0.357, 0.536, 80, "L") for p in (45, 48, 52)])
    assert not motion.unheld and not holds_off(motion, plan)
    rise = 0.179 - C.RELEASE_TIME / 2  # half way up at the note's end
    assert motion.keys[33].times[HOLD] == pytest.approx(rise) and motion.keys[45].times[HOLD] == pytest.approx(rise)
    wrist = motion.hands["L"].wrist_location
    moved = np.linalg.norm(wrist.values - wrist.values[0], axis=1)
    leaves = wrist.times[np.argmax(moved > 0.005)]  # past the compensation's few mm
    assert leaves >= rise - 1e-6
    _, plan, far = build(chord + [(p, 0.3, 0.5, 80, "L") for p in (69, 72, 76)])
    assert far.unheld and all(u.reason == motion_build.UNHELD_REASONS[1] for u in far.unheld.values())


def test_a_key_struck_again_at_once_is_held_to_its_end_less_the_allowance():
    """Abutting repeated notes of one key (a tremolo, a polonaise's or a rag's repeated
    chord, slow or fast) are held to their end less UNHELD_ALLOWANCE: the key rises
    part-way, with its finger, and is struck again from there in the time left (faster
    where needed, down to MIN_RISE_TIME and MIN_STRIKE_TIME). Notes struck again before
    their end cannot be held, and are told so, not as a finger needed elsewhere."""
    from piano_anim.motion import build as motion_build

    for length in (0.05, 0.125, 0.25, 1.0):
        repeated = [(60, length * k, length * (k + 1), 80, "R") for k in range(6)]
        _, plan, motion = build(repeated)
        assert not motion.unheld and not holds_off(motion, plan), length
        start = length * np.arange(5)
        held_to = np.maximum(start + length - C.UNHELD_ALLOWANCE, start + C.MIN_HOLD_TIME)
        np.testing.assert_allclose(motion.keys[60].times[HOLD :: HOLD + 2][:5], held_to)
    overlapping = [(60, 0.25 * k, 0.25 * k + 0.3, 80, "R") for k in range(6)]
    _, plan, motion = build(overlapping)
    reasons = {u.reason for u in motion.unheld.values()}
    assert len(motion.unheld) == 5 and reasons == {motion_build.UNHELD_REASONS[0]}


def test_the_wrist_compensation_does_not_lift_an_extended_finger_off_its_held_key(monkeypatch):
    """A loud octave held for a second (thumb C4, little finger C5): the wrist's response
    to the strike (4 mm at velocity 127) would take a finger at the end of its reach off
    its key, so it is left out there (legato.compensation_room), and both keys stay in
    reach of their fingers all through the hold; a third is not so stretched and keeps
    its response."""
    from piano_anim.motion import build as motion_build

    perf = performance_from([(60, 0.0, 1.0, 110, "R"), (72, 0.0, 1.0, 110, "R")])
    plan = posed(perf)
    (pose,) = plan.hands["R"].optimised
    assert pose.source.fingers == (1, 5)
    hold = np.linspace(0.0, 0.9, 200)

    def kept(motion):
        return all(reaches(motion, f, pose.fingertips[f - 1], hold, C.NEW_REACH_TOL).all() for f in (1, 5))

    motion = build_motion(plan, fps=30.0)
    assert kept(motion)
    monkeypatch.setattr(motion_build, "compensation_room", lambda hp, *a: np.ones(len(hp.onset)))
    assert not kept(build_motion(plan, fps=30.0))
    monkeypatch.undo()
    third = build_motion(posed(performance_from([(60, 0.0, 1.0, 110, "R"), (64, 0.0, 1.0, 110, "R")])), fps=30.0)
    z = third.hands["R"].wrist_location.values[:, 2]
    assert z.max() - z.min() > 0.5 * C.COMPENSATION_AMPLITUDE


def test_a_waiting_finger_is_carried_by_the_hand_through_a_late_fast_leap():
    """Presto's left hand (A1 + A2 to 0.179 s, then A2 C3 E3 at 0.357 s, 15 cm away): the
    wrist waits for the keys to rise and leaps late and fast. A finger that plays neither
    chord goes from its waiting place to the next with the hand, its target moving
    against the wrist slower than the evaluator's fast frames (1 m/s), though the wrist
    itself moves faster than that (a target that waited in the keyboard's frame until the
    wrist left and then moved by itself, done before the next chord's approach, did not),
    up to the next chord's approach (then the striking finger's target is over its key,
    and the free one keeps its side of it)."""
    chord = [(33, 0.0, 0.179, 80, "L"), (45, 0.0, 0.179, 80, "L")]
    _, plan, motion = build(chord + [(p, 0.357, 0.536, 80, "L") for p in (45, 48, 52)])
    played = {f for kp in plan.hands["L"].optimised for f in kp.source.fingers}
    free = sorted(set(range(1, 6)) - played)
    assert free
    hand = motion.hands["L"]
    t = np.linspace(0.0, 0.357 - C.APPROACH_TIME - C.STRIKE_TIME_SOFT, 300)
    wrist = np.column_stack([at(hand.wrist_location, t, d) for d in range(3)])
    assert (np.linalg.norm(np.diff(wrist, axis=0), axis=1) / np.diff(t)).max() > 1.2
    for f in free:
        tip = np.column_stack([at(hand.fingertip_targets[f], t, d) for d in range(3)])
        against = np.linalg.norm(np.diff(tip - wrist, axis=0), axis=1) / np.diff(t)
        assert against.max() < 1.0, (f, against.max())


def test_a_legato_chord_waits_for_the_keys_it_would_leave_as_long_as_a_late_move_allows():
    """A legato chord (a key held into the next onset) leaves at ease; where it would
    leave keys its fingers cannot reach from the next pose (``hold_until``,
    legato.keys_to_wait_for), the wrist waits for them and moves late and fast
    (FAST_TRANSITION_TIME, FAST_LEAP_SPEED), as after a detached chord; where the keys
    are down past the latest such move (the Maple Leaf Rag's stride bass), it waits to
    that move and leaves then: the keys are held as long as the leap allows, and its
    turn."""
    from piano_anim.motion.wrist_arc import wrist_path

    onset = np.array([0.0, 0.5])
    location = np.array([[0.0, 0.0, 0.06], [0.1, 0.0, 0.06]])
    args = (onset, onset, onset + [0.5, 0.3], np.full(2, 0.05), np.full(2, 64.0), location, np.zeros((2, 3)), 30.0)
    at_ease = wrist_path(*args).leave[0]
    latest = 0.5 - C.FAST_TRANSITION_TIME - 0.1 / C.FAST_LEAP_SPEED
    assert at_ease < 0.32 < latest
    assert wrist_path(*args, hold_until=np.array([0.32])).leave[0] == pytest.approx(0.32)
    assert wrist_path(*args, hold_until=np.array([latest + 0.04])).leave[0] == pytest.approx(latest)
    assert wrist_path(*args, hold_until=np.array([latest + 0.06])).leave[0] == pytest.approx(latest)
    assert wrist_path(*args, hold_until=np.array([0.5])).leave[0] == pytest.approx(latest)
    # a leap that also turns the hand waits only as long as leaves the turn's peak within
    # LEAP_TURN_SPEED (a hand turned 0.6 rad in less than that turns faster than a hand does)
    from piano_anim.motion.reaching import MINIMUM_JERK_PEAK

    turned = (*args[:6], np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.6]]), 30.0)
    by_turn = 0.5 - MINIMUM_JERK_PEAK * 0.6 / C.LEAP_TURN_SPEED
    assert wrist_path(*turned, hold_until=np.array([0.5])).leave[0] == pytest.approx(by_turn)


def test_keys_to_wait_for_are_those_out_of_reach_from_the_arrival():
    """Right hand: C4 (thumb) to 0.4 s and G4 (little finger) into the next chord, C5 E5
    at 0.5 s: neither is in reach of its finger from where the wrist arrives (G4 is held
    into the onset, but no legato arrival keeps it with the new keys), so the hand would
    wait for both, to the later end less UNHELD_ALLOWANCE; with G4 ending with C4, for
    C4 alone."""
    from piano_anim.motion.legato import keys_to_wait_for
    from piano_anim.motion.posing_input import hand_poses
    from piano_anim.motion.timing import key_timing

    perf = performance_from(
        [(60, 0.0, 0.4, 80, "R"), (67, 0.0, 0.5, 80, "R"), (72, 0.5, 1.0, 80, "R"), (76, 0.5, 1.0, 80, "R")]
    )
    plan = posed(perf)
    assert [kp.source.fingers for kp in plan.hands["R"].optimised][0] == (1, 5)
    strokes = key_timing(perf.notes, 30.0)
    row_of = {n: int(r) for n, r in zip(perf.notes, strokes.stroke_of)}
    hp = hand_poses("R", plan.hands["R"].optimised, row_of, strokes)
    wait = keys_to_wait_for(hp, strokes, plan.hand_size, (hp.arrive_location[1:], hp.arrive_rotation[1:]))
    np.testing.assert_allclose(wait, [0.5 - C.UNHELD_ALLOWANCE])
    perf = performance_from(
        [(60, 0.0, 0.4, 80, "R"), (67, 0.0, 0.4, 80, "R"), (72, 0.5, 1.0, 80, "R"), (76, 0.5, 1.0, 80, "R")]
    )
    strokes = key_timing(perf.notes, 30.0)
    row_of = {n: int(r) for n, r in zip(perf.notes, strokes.stroke_of)}
    hp = hand_poses("R", posed(perf).hands["R"].optimised, row_of, strokes)
    wait = keys_to_wait_for(hp, strokes, plan.hand_size, (hp.arrive_location[1:], hp.arrive_rotation[1:]))
    np.testing.assert_allclose(wait, [0.4 - C.UNHELD_ALLOWANCE])


def test_free_fingertip_targets_pulled_together_are_pushed_apart_without_a_jump():
    """Two free targets that meet between their keys (the index crossing the thumb's
    waiting place, as the pull into reach left them in h186 at 20.69 s: 1.4 mm) keep
    PAD_GAP apart at every moment, the push coming and going gradually and gone by the
    keys a finger is on; a finger on its key is not
    moved, its free neighbour is pushed the whole way; and it is judged where the fingers
    reach their targets, not where the targets are."""
    from piano_anim.motion.fingertips import CONTACT, WAIT, _pads_apart
    from piano_anim.motion.model import interp_rows

    t = np.array([0.0, 0.1, 0.2])
    far = {f: (t, np.tile([0.1 * f, 0.3, 0.05], (3, 1)), np.full(3, WAIT)) for f in (3, 4, 5)}
    thumb = (t, np.array([[0.0, 0.0, 0.02], [0.01, 0.0, 0.02], [0.02, 0.0, 0.02]]), np.full(3, WAIT))
    index = (t, np.array([[0.02, 0.0, 0.02], [0.01, 0.001, 0.02], [0.0, 0.0, 0.02]]), np.full(3, WAIT))
    grid = np.arange(0.0, 0.2, 0.0005)

    def closest(curves):
        a, b = (interp_rows(grid, *curves[f][:2]) for f in (1, 2))
        return np.linalg.norm(a - b, axis=1).min()

    before = {1: thumb, 2: index, **far}
    assert closest(before) < 0.002
    out = _pads_apart(before)
    assert closest(out) >= C.PAD_GAP - 5e-4  # (looked at every PAD_GAP_STEP, straight between)
    for f in (1, 2):
        moved = interp_rows(grid, *out[f][:2]) - interp_rows(grid, *before[f][:2])
        assert np.abs(moved[[0, -1]]).max() == 0.0  # gone away from the meeting
        # gradually: less than 2 mm in any 2 ms (a target jump is 20 mm)
        assert np.linalg.norm(moved[4:] - moved[:-4], axis=1).max() < 0.002
    for f in (3, 4, 5):
        assert out[f] is before[f]
    # the index on its key (CONTACT from 0.08 to 0.12 s): it stays, the thumb is pushed
    on_key = (
        np.array([0.0, 0.08, 0.1, 0.12, 0.2]),
        np.array([[0.02, 0.0, 0.02], [0.012, 0.0, 0.0], [0.01, 0.0, 0.0], [0.008, 0.0, 0.0], [0.0, 0.0, 0.02]]),
        np.array([WAIT, CONTACT, CONTACT, CONTACT, WAIT]),
    )
    out = _pads_apart({1: (t, thumb[1] * [1, 1, 0], thumb[2]), 2: on_key, **far})
    np.testing.assert_array_equal(interp_rows(on_key[0][1:4], *out[2][:2]), on_key[1][1:4])
    thumb_at = interp_rows(np.array([0.1]), *out[1][:2])[0]
    assert np.linalg.norm(thumb_at - on_key[1][2]) >= C.PAD_GAP - 5e-4
    # targets 20 mm apart, but the index reaches only 18 mm short of its own (its pad by
    # the thumb): judged where the fingers reach, they are pushed apart there
    apart = {1: (t, np.zeros((3, 3)), np.full(3, WAIT)), 2: (t, np.tile([0.02, 0.0, 0.0], (3, 1)), np.full(3, WAIT))}

    def reached(times, tips):
        return tips - np.array([0.0, 0.018, 0.0, 0.0, 0.0])[:, None, None] * [1.0, 0.0, 0.0]

    curves = {**apart, **far}
    assert _pads_apart(curves) is curves  # (the targets alone are far enough apart)
    out = _pads_apart(curves, reached)
    pads = reached(grid, np.stack([interp_rows(grid, *out[f][:2]) for f in range(1, 6)]))
    assert np.linalg.norm(pads[0] - pads[1], axis=1)[40:-40].min() >= C.PAD_GAP - 5e-4
    # the index's pad goes only half as far as its target (out of reach, as op. 1 no. 4's
    # little finger at 32.37 s): the push is made up where the pushed targets are
    near = {1: apart[1], 2: (t, np.tile([0.004, 0.0, 0.0], (3, 1)), np.full(3, WAIT))}

    def half(times, tips):
        return tips * np.array([1.0, 0.5, 1.0, 1.0, 1.0])[:, None, None]

    out = _pads_apart({**near, **far}, half)
    pads = half(grid, np.stack([interp_rows(grid, *out[f][:2]) for f in range(1, 6)]))
    assert np.linalg.norm(pads[0] - pads[1], axis=1)[40:-40].min() >= C.PAD_GAP - 5e-4


def test_the_wrist_compensation_does_not_sink_the_palm_into_the_keys(monkeypatch):
    """The Maple Leaf Rag's C5 D5 F5 A#5, loud (its palm 2.0 mm above the keys at
    105.94 s): posed with the palm PALM_CLEARANCE above the keys, a loud strike's
    response would sink the wrist by 3 mm, the palm with it; it is left out there
    (legato.compensation_room) and the palm stays no lower than the issue's 5 mm."""
    from piano_anim.assets.hand_geometry import palm_corners
    from piano_anim.motion import build as motion_build
    from piano_anim.posing.constants import PALM_CLEARANCE, REACH_MARGIN
    from piano_anim.posing.optimise import palm_clearance

    plan = posed(performance_from([(p, 0.0, 1.0, 110, "R") for p in (72, 74, 77, 82)]))
    scale = plan.hand_size.scale

    def lowest(motion):
        w = motion.hands["R"].wrist_location
        t = np.linspace(0.0, 0.9, 300)
        loc = np.column_stack([np.interp(t, w.times, w.values[:, d]) for d in range(3)])
        r = motion.hands["R"].wrist_rotation
        rot = np.column_stack([np.interp(t, r.times, r.values[:, d]) for d in range(3)])
        return palm_clearance(palm_corners(scale), loc, rot).min()

    assert lowest(build_motion(plan, fps=30.0)) >= PALM_CLEARANCE - REACH_MARGIN - 1e-6
    monkeypatch.setattr(motion_build, "compensation_room", lambda hp, *a: np.ones(len(hp.onset)))
    monkeypatch.setattr(motion_build, "palm_height", lambda *a: None)  # (the path's own floor off)
    assert lowest(build_motion(plan, fps=30.0)) < PALM_CLEARANCE - REACH_MARGIN - 0.001


def test_the_wrist_drawn_back_off_the_keys_keeps_the_palm_above_them():
    """The Maple Leaf Rag's right hand at 111.26 s (C#5 E5 C#6 to C5 E5 C6, legato: no
    arc): the wrist goes 55 mm back, in front of the keys, and 20 mm down at once, so the
    palm's front passes over the keys' front 0.1 mm above them, though both poses keep
    it PALM_CLEARANCE up (2.0 mm in the evaluated scene). The path rises there by what
    is short (wrist_arc._palm_above_keys), gradually, and is untouched elsewhere."""
    from types import SimpleNamespace

    from piano_anim.assets.hand_size import hand_size
    from piano_anim.motion.legato import palm_height
    from piano_anim.motion.model import interp_rows
    from piano_anim.motion.wrist_arc import wrist_path
    from piano_anim.posing.constants import PALM_CLEARANCE, REACH_MARGIN

    height = palm_height(SimpleNamespace(side="R"), hand_size("M"))
    location = np.array([[0.1798, -0.0385, 0.0175], [0.1726, -0.0931, -0.0023]])
    rotation = np.radians([[5.8, 3.4, -5.8], [5.8, -0.2, -8.8]])
    args = (np.array([0.0, 0.3]), np.array([0.0, 0.3]), np.array([0.3, 0.6]), np.full(2, 0.03), np.full(2, 96.0))
    plain = wrist_path(*args, location, rotation, 30.0, compensation=np.zeros(2))
    kept = wrist_path(*args, location, rotation, 30.0, compensation=np.zeros(2), palm=height)
    grid = np.linspace(0.0, 0.6, 2401)

    def palm(w):
        return height(interp_rows(grid, w.times, w.location), interp_rows(grid, w.times, w.rotation))

    assert palm(plain).min() < 0.001
    assert palm(kept).min() >= PALM_CLEARANCE - REACH_MARGIN  # (looked at every PALM_STEP)
    rise = interp_rows(grid, kept.times, kept.location) - interp_rows(grid, plain.times, plain.location)
    assert np.abs(rise[:, :2]).max() < 1e-9 and rise[:, 2].min() >= -1e-9  # up only
    assert np.abs(np.diff(rise[:, 2])).max() <= C.PALM_RISE_SPEED * (grid[1] - grid[0]) + 1e-6  # gradually
    assert rise[grid <= 0.1, 2].max() == 0.0 and rise[grid >= 0.3, 2].max() == 0.0  # (the poses as they were)


def test_a_stride_bass_is_held_until_the_latest_leap_to_its_chord():
    """Left hand: a bass octave (C2 C3) held into a chord an octave and a half up (G3 C4
    E4): no pose reaches both, so the keys rise early, reported as the hand leaving for
    a chord too far; but only as the wrist sets off as late as a fast leap allows
    (FAST_TRANSITION_TIME and the way at FAST_LEAP_SPEED before the chord), not when it
    would leave at ease (LEAP_SPEED)."""
    from motion_fixtures import key_poses, performance_from, pose_plan

    from piano_anim.motion.build import UNHELD_REASONS, build_motion

    perf = performance_from(
        [(36, 0.0, 0.3, 80, "L"), (48, 0.0, 0.3, 80, "L")] + [(p, 0.3, 0.6, 80, "L") for p in (55, 60, 64)]
    )
    poses = key_poses(perf, "L")
    step = np.linalg.norm(np.subtract(poses[1].wrist.position, poses[0].wrist.position))
    latest = 0.3 - C.FAST_TRANSITION_TIME - step / C.FAST_LEAP_SPEED
    motion = build_motion(pose_plan(perf, {"L": poses}))
    bass = [n for n in perf.notes if n.pitch in (36, 48)]
    assert all(motion.unheld[n].reason == UNHELD_REASONS[1] for n in bass)
    assert all(motion.unheld[n].release_s >= latest for n in bass), (latest, [motion.unheld[n] for n in bass])
