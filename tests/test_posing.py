"""Key poses and the wrist optimisation (paper sections 4 and 5) on hand-built chords."""

from dataclasses import replace

import numpy as np
import pytest

from piano_anim.assets import hand_geometry as hg
from piano_anim.assets import keyboard
from piano_anim.assets.hand_size import hand_size
from piano_anim.fingering import model as fm
from piano_anim.fingering.model import FingeredChord, HandPlan
from piano_anim.posing import arpeggio, wrist
from piano_anim.posing import constants as C
from piano_anim.posing import optimise as O
from piano_anim.posing.check import unmet_fingers
from piano_anim.posing.fingertips import chord_targets, contact_points
from piano_anim.posing.kinematics import euler_matrices, hand_model, mirror_points, mirror_rotation
from piano_anim.posing.plan import pose_hand
from piano_anim.score.model import Chord, Note

SIZE = hand_size("M")
MODEL = hand_model(SIZE)


def fingered(hand, pitches, fingers, t, roll=0, flags=()):
    """A FingeredChord with the idle fingers a white key apart from their neighbours."""
    order = np.argsort(pitches)
    notes = tuple(Note(int(pitches[i]), t, t + 0.4, 80, hand, 0, 0) for i in order)
    fingers = tuple(int(fingers[i]) for i in order)
    sign = 1 if hand == "R" else -1
    xs = dict(zip(fingers, keyboard.key_centre_x([n.pitch for n in notes])))
    x = []
    for f in range(1, 6):
        near = min(xs, key=lambda g: abs(g - f))
        x.append(float(xs[f]) if f in xs else float(xs[near] + sign * (f - near) * keyboard.WHITE_KEY_WIDTH))
    return FingeredChord(Chord(hand, notes, roll), fingers, tuple(x), 0.0, frozenset(flags))


def assert_reachable(poses, skip=(), size=SIZE):
    """Every instructed finger reaches its key by the rig's own forward kinematics, with
    every joint inside the rig's limits (``posing.check.unmet_fingers``); the instructed
    fingers are those that play or hold a key of the pose's chord, and their targets are
    on those keys' centres. Returns the number of fingers checked (never 0)."""
    checked = 0
    assert len(poses) > len(set(skip)), "no pose to check"
    for i, pose in enumerate(poses):
        if i in skip:
            continue
        # the pitch each finger plays or holds, as the fingering gave it
        pitch = dict(zip(pose.source.fingers, pose.source.chord.pitches))
        pitch.update({f: n.pitch for n, f in pose.source.held if f not in pitch})
        instructed = {f for f in range(1, 6) if pose.instructed[f - 1]}
        assert instructed == set(pitch) == set(pose.source.instructed), (i, instructed, pitch)
        unmet, angles_of = unmet_fingers(pose, size)
        assert set(angles_of) == instructed, (i, set(angles_of), instructed)
        assert unmet == [], (i, unmet, angles_of)
        for f in angles_of:
            assert pose.fingertips[f - 1][0] == pytest.approx(float(keyboard.key_centre_x(pitch[f])), abs=1e-9), (
                i,
                f,
                pitch[f],
            )
        checked += len(angles_of)
    assert checked > 0
    return checked


def test_coupled_ik_is_exact_for_the_rig_and_mirrors_to_the_left_hand():
    rng = np.random.default_rng(0)
    left = hg.hand_geometry(SIZE, "L")
    for f in range(1, 6):
        finger = MODEL.geometry.finger(f)
        lim = finger.joints[0].limits
        hi = C.THUMB_FLEX_RANGE[1] if f == 1 else C.FINGER_FLEX_RANGE[1]
        for _ in range(50):
            theta = rng.uniform(0, hi)
            angles = [
                {"x": rng.uniform(*lim["x"]), "z": rng.uniform(*lim["z"])},
                {"x": theta},
                {"x": theta * MODEL.coupling[f - 1]},
            ]
            pad = hg.forward_kinematics(finger, angles)[-1]
            back = MODEL.ik(f, pad)
            assert np.allclose(hg.forward_kinematics(finger, back)[-1], pad, atol=2e-5)
            mirrored = [hg.mirror_angles(a) for a in back]
            assert np.allclose(hg.forward_kinematics(left.finger(f), mirrored)[-1], mirror_points(pad), atol=2e-5)


def test_analytic_jacobians_match_finite_differences():
    chords = [
        fingered("R", [60, 64, 67], [1, 3, 5], 0.0),
        fingered("R", [62, 65, 70], [1, 2, 4], 0.5),
        fingered("R", [59, 67, 72], [1, 3, 5], 1.0),
    ]
    targets = [chord_targets(MODEL, c) for c in chords]
    tips = np.array([t for t, _, _ in targets])
    instructed = np.array([i for _, i, _ in targets])
    pos, rot = wrist.initial_pose(MODEL, SIZE, tips, instructed)
    problem = O.Problem(
        MODEL, tips, instructed, rot[:, 0], rot[:, 1], np.array([0.1, -0.2, 0.0]), wrist.eq5_weights(SIZE)
    )
    idx = np.arange(3)
    where, val, jac = problem.margins(pos, idx)
    h = 1e-7
    for k in range(3):
        step = np.zeros_like(pos)
        step[:, k] = h
        numeric = (problem.margins(pos + step, idx, False)[1] - val) / h
        assert np.allclose(numeric, jac[:, :, k], rtol=1e-3, atol=1e-4), np.abs(numeric - jac[:, :, k]).max()
    f = O._objective(problem, idx, pos, (pos[:1] + 0.01, rot[:1]), 1.0)
    x = np.random.default_rng(1).normal(size=9)
    value, grad = f(x)
    numeric = np.array([(f(x + h * np.eye(9)[i])[0] - value) / h for i in range(9)])
    assert np.allclose(numeric, grad, atol=1e-4)


def test_contact_points_follow_the_keys():
    white = contact_points(MODEL, [60, 64, 67], [1, 3, 5])  # C E G: no black key
    assert np.allclose(white[:, 0], keyboard.key_centre_x([60, 64, 67]))
    assert 0.01 < white[0, 1] < white[1, 1] < keyboard.BLACK_KEY_FRONT_Y  # thumb nearest the front
    # on the pressed key's top: the plane turned about the pivot (the key object's own
    # motion), which drops KEY_DIP at the front edge linearly to within 0.03 mm
    assert np.allclose(white[:, 2], keyboard.key_top_z([60, 64, 67], white[:, 1], keyboard.KEY_PRESS_ANGLE), atol=1e-12)
    assert np.allclose(
        white[:, 2], -keyboard.KEY_DIP * (keyboard.KEY_PIVOT_Y - white[:, 1]) / keyboard.KEY_PIVOT_Y, atol=5e-5
    )
    mixed = contact_points(MODEL, [64, 68, 71], [1, 3, 5])  # E G# B: E and B move in
    assert mixed[0, 1] > white[0, 1] and mixed[2, 1] >= C.WHITE_CONTACT_Y_NEAR_BLACK
    assert keyboard.BLACK_KEY_FRONT_Y < mixed[1, 1] < keyboard.BLACK_KEY_FRONT_Y + keyboard.BLACK_KEY_LENGTH / 2
    assert mixed[1, 2] > keyboard.BLACK_KEY_HEIGHT - keyboard.KEY_DIP  # pressed black top
    tips, instructed, _ = chord_targets(MODEL, fingered("R", [60], [1], 0.0))
    assert instructed.tolist() == [True, False, False, False, False]
    assert (tips[1:, 2] >= C.HOVER_Z - 1e-9).all()  # idle fingers wait above the keys


def test_eq5_weights_from_the_rigs_standard_poses():
    w = wrist.eq5_weights(SIZE)
    assert np.isclose(w.sum(), 1.0) and (w > 0).all()
    assert w.argmin() == 0  # the thumb counts least, as in the paper
    # Turning chord and wrist together about the wrist turns eq. 5 by the same angle.
    tips = contact_points(MODEL, C.STANDARD_CHORDS[0], [1, 2, 3, 4, 5])
    pos = np.array([0.0, -0.08, 0.07])
    turn = np.radians(12)
    r = euler_matrices(np.array([0.0, 0.0, turn]))
    turned = pos + (tips - pos) @ r.T
    assert np.isclose(wrist.eq5_yaw(turned, pos, w)[0] - wrist.eq5_yaw(tips, pos, w)[0], turn)


def test_eq6_wider_chords_lower_the_wrist():
    five = [fingered("R", [60, 62, 64, 65, 67], [1, 2, 3, 4, 5], 0.0)]
    octave = [fingered("R", [60, 64, 67, 72], [1, 2, 3, 5], 0.0)]
    (p5, r5), (p8, r8) = (
        wrist.initial_pose(MODEL, SIZE, *map(np.array, zip(*[chord_targets(MODEL, c)[:2] for c in cs])))
        for cs in (five, octave)
    )
    assert r8[0, 0] > r5[0, 0]  # pitch up
    assert p8[0, 2] < p5[0, 2]  # wrist lower


def test_left_hand_poses_are_the_mirror_of_the_right():
    right = [fingered("R", [60, 64, 67], [1, 3, 5], 0.0), fingered("R", [62, 65, 69], [1, 2, 4], 0.5)]
    # The mirror image of C4 E4 G4 (about the keyboard's middle, between E4 and F4) is
    # A4 F4 D4 (pitch 129 - p), played by the same fingers.
    left = [fingered("L", [129 - n.pitch for n in c.chord.notes], c.fingers, c.chord.start) for c in right]
    r = pose_hand(HandPlan("R", tuple(right)), SIZE)
    lft = pose_hand(HandPlan("L", tuple(left)), SIZE)
    for a, b in zip(r.optimised, lft.optimised):
        assert np.allclose(mirror_points(np.array(a.wrist.position)), b.wrist.position, atol=1e-6)
        assert np.allclose(mirror_rotation(np.array(a.wrist.rotation)), b.wrist.rotation, atol=1e-6)
    assert_reachable(lft.optimised)


def _scale_up():
    # C D E | F (thumb under the middle finger) G A B C, right hand.
    fingers = [1, 2, 3, 1, 2, 3, 4, 5]
    pitches = [60, 62, 64, 65, 67, 69, 71, 72]
    return [
        fingered("R", [p], [f], 0.25 * i, flags=(fm.THUMB_UNDER,) if i == 3 else ())
        for i, (p, f) in enumerate(zip(pitches, fingers))
    ]


def test_thumb_under_moves_and_turns_the_wrist_before_the_crossing():
    chords = _scale_up()
    crossing = pose_hand(HandPlan("R", tuple(chords)), SIZE, optimise_poses=False)
    plain = pose_hand(
        HandPlan("R", tuple(fingered("R", c.chord.pitches, c.fingers, c.chord.start) for c in chords)),
        SIZE,
        optimise_poses=False,
    )
    e, e_plain = crossing.initial[2], plain.initial[2]
    assert e.technique == crossing.initial[3].technique == "thumb_under"
    assert e.wrist.position[0] > e_plain.wrist.position[0]  # towards F
    # The thumb waits beyond the middle finger, under the hand, for F.
    assert e.fingertips[0][0] > e.fingertips[2][0] - keyboard.WHITE_KEY_WIDTH
    # ... exactly over F, its next key (crossover.apply), not merely within a white key of it
    assert not e.instructed[0] and e.fingertips[0][0] == pytest.approx(float(keyboard.key_centre_x(65)), abs=1e-12)
    assert_reachable(crossing.initial)


def test_a_thumb_under_flag_long_after_the_anchor_let_go_is_no_crossover():
    """The same scale with F a second after E (E up 0.6 s before, more than
    CROSS_RELEASED): nothing passes under a finger that has let its key go, the hand has
    time to move; E's pose is E's own, not turned or shifted towards F (in Mozart's sonata
    the left hand was turned 54 deg for such a flag, its palm 0.7 mm above the keys)."""
    late = [
        fingered("R", c.chord.pitches, c.fingers, c.chord.start + (1.0 if i >= 3 else 0.0), flags=c.flags)
        for i, c in enumerate(_scale_up())
    ]
    poses = pose_hand(HandPlan("R", tuple(late)), SIZE, optimise_poses=False)
    plain = pose_hand(
        HandPlan("R", tuple(fingered("R", c.chord.pitches, c.fingers, c.chord.start) for c in late)),
        SIZE,
        optimise_poses=False,
    )
    assert poses.initial[2].technique == ""
    assert poses.initial[2].wrist == plain.initial[2].wrist


def test_finger_over_the_thumb_keeps_the_thumb_on_its_key():
    pitches, fingers = [67, 65, 64, 62, 60, 59], [5, 4, 3, 2, 1, 3]  # down: G F E D C, 3 over to B
    chords = [
        fingered("R", [p], [f], 0.25 * i, flags=(fm.FINGER_OVER,) if i == 5 else ())
        for i, (p, f) in enumerate(zip(pitches, fingers))
    ]
    poses = pose_hand(HandPlan("R", tuple(chords)), SIZE)
    assert poses.initial[4].technique == "finger_over"
    # The crossing finger 3 waits over its next key, B3, while the thumb plays C4.
    for pose in (poses.initial[4], poses.optimised[4]):
        assert pose.instructed == (True, False, False, False, False)
        assert pose.fingertips[2][0] == pytest.approx(float(keyboard.key_centre_x(59)), abs=1e-12)
        assert pose.fingertips[0][0] == pytest.approx(float(keyboard.key_centre_x(60)), abs=1e-12)
    assert (
        poses.initial[4].wrist.position[0]
        < pose_hand(HandPlan("R", tuple(chords[:5])), SIZE, optimise_poses=False).initial[4].wrist.position[0]
    )
    assert_reachable(poses.optimised)


def test_a_thumb_under_flag_on_a_jump_moves_no_waiting_finger_across_the_hand():
    # Left hand G4-C5 (5-2), then a leap down to D3-A3-C4 (5-2-1) that the fingering
    # flags as a jump with the thumb passing under: the hand lifts and moves; the thumb
    # does not wait 14 cm away, under the hand, on C4 (as in Mozart K545, bar 28).
    chords = (
        fingered("L", [67, 72], [5, 2], 0.0),
        fingered("L", [50, 57, 60], [5, 2, 1], 0.5, flags=(fm.THUMB_UNDER, fm.JUMP)),
    )
    poses = pose_hand(HandPlan("L", chords), SIZE)
    first = poses.initial[0]
    assert first.technique == ""
    assert first.fingertips[0][0] > first.fingertips[1][0]  # the left thumb beyond the index
    assert not poses.infeasible
    assert_reachable(poses.optimised)


def test_a_finger_crossing_over_to_a_black_key_waits_above_it():
    # down: G F E D C, then 3 over the thumb to B-flat: while the thumb plays C4 the
    # crossing finger waits HOVER_Z above the black key's top, not inside the key
    pitches, fingers = [67, 65, 64, 62, 60, 58], [5, 4, 3, 2, 1, 3]
    chords = [
        fingered("R", [p], [f], 0.25 * i, flags=(fm.FINGER_OVER,) if i == 5 else ())
        for i, (p, f) in enumerate(zip(pitches, fingers))
    ]
    pose = pose_hand(HandPlan("R", tuple(chords)), SIZE).initial[4]
    assert pose.technique == "finger_over"
    x, y, z = pose.fingertips[2]
    assert x == pytest.approx(float(keyboard.key_centre_x(58)), abs=1e-12)
    assert z == pytest.approx(float(keyboard.key_top_z(58, y)) + C.HOVER_Z, abs=1e-12)
    assert z > keyboard.BLACK_KEY_HEIGHT


def test_rolled_chord_shifts_the_wrist_by_eq11():
    # The paper's example is C3 G3 C4 E4 with the left hand's 5 3 2 1, rolled upwards: a
    # tenth, beyond the medium hand's reach (Parncutt's 1-5 maximum is 15 semitones), so
    # its lower three notes, C3 G3 C4 with 5 2 1, which the hand reaches.
    chord = fingered("L", [48, 55, 60], [5, 2, 1], 0.0, roll=1)
    assert pose_hand(HandPlan("L", (chord,)), SIZE, optimise_poses=False).initial[0].technique == "arpeggio"
    tips, instructed, _ = chord_targets(MODEL, chord)
    tips = mirror_points(tips)  # posing works in the right hand's frame
    pos, rot = wrist.initial_pose(MODEL, SIZE, tips[None], instructed[None])
    order = [5, 2, 1]  # roll order: C3 first
    shifted = arpeggio.shift(MODEL, tips, order, pos[0], rot[0])
    assert np.allclose(shifted[1:], pos[0, 1:]) and abs(shifted[0] - pos[0, 0]) <= 0.02 + 1e-9
    before = abs(arpeggio.eq11_residual(MODEL, tips, 5, 1, pos[0], rot[0]))
    after = abs(arpeggio.eq11_residual(MODEL, tips, 5, 1, shifted, rot[0]))
    assert after <= before
    # A real shift: eq. 11 gets strictly closer to holding (an identity shift would not).
    assert after < before - 1e-3 and abs(shifted[0] - pos[0, 0]) > 1e-3
    # The posed wrist differs from the same chord struck together (roll 0), in the
    # direction of the shift (mirrored back into the left hand's keyboard frame).
    flat = fingered("L", [48, 55, 60], [5, 2, 1], 0.0, roll=0)
    rolled_x = pose_hand(HandPlan("L", (chord,)), SIZE, optimise_poses=False).initial[0].wrist.position[0]
    flat_pose = pose_hand(HandPlan("L", (flat,)), SIZE, optimise_poses=False).initial[0]
    assert flat_pose.technique == ""
    direction = np.sign(mirror_points(shifted)[0] - mirror_points(pos[0])[0])
    assert direction != 0 and (rolled_x - flat_pose.wrist.position[0]) * direction > 1e-6


def test_a_rolled_chord_with_a_balanced_shift_meets_eq11_exactly():
    # Right hand C4 G4 with 2 and 5: eq. 11 has a root inside the shift's range, and the
    # shift is that root (a fixed shift, or the clamp, would leave a residual).
    chord = fingered("R", [60, 67], [2, 5], 0.0, roll=1)
    tips, instructed, _ = chord_targets(MODEL, chord)
    pos, rot = wrist.initial_pose(MODEL, SIZE, tips[None], instructed[None])
    shifted = arpeggio.shift(MODEL, tips, [2, 5], pos[0], rot[0])
    assert np.array_equal(shifted[1:], pos[0, 1:])
    assert 1e-4 < abs(shifted[0] - pos[0, 0]) < C.ROLL_SHIFT - 1e-4
    assert abs(arpeggio.eq11_residual(MODEL, tips, 2, 5, shifted, rot[0])) < 1e-5


def test_an_unreachable_span_is_reported_and_gets_the_closest_pose():
    chords = [
        fingered("R", [60, 64, 67], [1, 3, 5], 0.0),
        fingered("R", [60, 88], [1, 5], 0.5),
        fingered("R", [62, 65, 69], [1, 2, 4], 1.0),
    ]
    poses = pose_hand(HandPlan("R", tuple(chords)), SIZE)
    assert poses.infeasible == (1,)
    assert np.isfinite(poses.optimised[1].wrist.position).all()
    assert_reachable(poses.optimised, skip=poses.infeasible)
    # Closest: the hand sits between the two keys, each finger as near its key as it gets.
    x = poses.optimised[1].wrist.position[0]
    assert keyboard.key_centre_x(60) < x < keyboard.key_centre_x(88)


def test_optimisation_cuts_the_motion_and_keeps_every_constraint():
    rng = np.random.default_rng(3)
    chords, t = [], 0.0
    for _ in range(20):  # triads about the middle of the keyboard, each struck 3 times
        root = int(rng.choice([60, 62, 64, 65, 67]))
        for fingers in ([1, 3, 5], [1, 2, 4], [1, 3, 5]):
            chords.append(fingered("R", [root, root + 4, root + 7], fingers, t))
            t += 0.5
    poses = pose_hand(HandPlan("R", tuple(chords)), SIZE)
    assert poses.cost_after.total < 0.8 * poses.cost_before.total
    assert_reachable(poses.optimised)
    moved = np.abs(
        np.array([p.wrist.position for p in poses.optimised]) - np.array([p.wrist.position for p in poses.initial])
    )
    assert (moved <= np.array(C.ZETA) + 1e-9).all()  # c3
    # c4: the orientation is eq. 5-7 of the optimised position.
    tips = np.array([p.fingertips for p in poses.optimised])
    pos = np.array([p.wrist.position for p in poses.optimised])
    yaw = wrist.eq5_yaw(tips, pos, wrist.eq5_weights(SIZE))[0]
    assert np.allclose([p.wrist.rotation[2] for p in poses.optimised], yaw)


@pytest.fixture(scope="module")
def dyads():
    """20 dyads (fifths, thumb and little finger) and their cost when optimised as one
    window. (Thirds with 1-3 here made SLSQP end in local optima up to 12% apart, with
    the rounding of the run: a flaky test.)"""
    rng = np.random.default_rng(5)
    chords = [fingered("R", [p, p + 7], [1, 5], 0.3 * i) for i, p in enumerate(rng.integers(58, 70, 20))]
    targets = [chord_targets(MODEL, c) for c in chords]
    tips = np.array([t for t, _, _ in targets])
    instructed = np.array([i for _, i, _ in targets])
    pos, rot = wrist.initial_pose(MODEL, SIZE, tips, instructed)
    problem = O.Problem(MODEL, tips, instructed, rot[:, 0], rot[:, 1], np.zeros(20), wrist.eq5_weights(SIZE))
    pos0, fixed = O.make_feasible(problem, pos)

    def cost(p):
        return O.motion(p, problem.rotation(p, np.arange(20))[0])[2]

    return problem, pos0, fixed, cost, cost(O.optimise(problem, pos0, fixed, window=20))


@pytest.mark.parametrize("window", [6, 12])
def test_windows_give_nearly_the_cost_of_one_window(dyads, window):
    problem, pos0, fixed, cost, whole = dyads
    windowed = cost(O.optimise(problem, pos0, fixed, window=window, overlap=window // 3))
    # within 2%: windows that ignore the pose before them cost ~5% more at window 6
    assert windowed < 1.02 * whole < cost(pos0)


def test_the_natural_curl_has_one_source():
    assert not hasattr(C, "NATURAL_CURL")  # no copy in posing: assets.hand_geometry's
    for f in range(1, 6):
        pad = hg.forward_kinematics(MODEL.geometry.finger(f), hg.NATURAL_CURL[f])[-1]
        assert np.allclose(MODEL.rest_pads[f - 1], pad)


@pytest.mark.parametrize("hand", ["R", "L"])
@pytest.mark.parametrize(
    "pitches, fingers",
    [
        ([60, 72], [1, 5]),  # octave, white keys
        ([60, 74], [1, 5]),  # ninth
        ([61, 73], [1, 5]),  # octave, black keys
        ([60, 67, 72], [1, 3, 5]),  # octave with the fifth
        ([60, 69], [1, 2]),  # sixth, 1-2
    ],
)
def test_octaves_and_wide_stretches_are_within_reach(hand, pitches, fingers):
    if hand == "L":
        fingers = fingers[::-1]
        pitches = [p - 24 for p in pitches]
    chord = fingered(hand, pitches, fingers, 0.0)
    poses = pose_hand(HandPlan(hand, (chord,)), SIZE)
    assert poses.infeasible == ()
    assert_reachable(poses.optimised)


@pytest.mark.parametrize("size", ["S", "M", "L"])
def test_posing_reaches_every_span_the_fingering_may_emit(size):
    """assets.finger_spans' practical maxima, on white keys from C4, fingers a and b only:
    the posed hand reaches each (fingering never emits a span it cannot)."""
    from piano_anim.assets.finger_spans import finger_spans

    spans = finger_spans(size)
    white = [p for p in range(60, 100) if not keyboard.is_black(p)]
    chords, t = [], 0.0
    for a in range(1, 5):
        for b in range(a + 1, 6):
            k = int(np.floor(spans.max_prac[a, b] + 1e-9))  # widest white-key span allowed
            chords.append(fingered("R", [white[0], white[k]], [a, b], t))
            t += 1.0
    poses = pose_hand(HandPlan("R", tuple(chords)), hand_size(size))
    assert poses.infeasible == ()
    assert_reachable(poses.optimised, size=hand_size(size))


def _close_pairs(spans, rig_minimum=True):
    """Two-finger chords of every pair on keys 1-4 semitones apart, from each key of an
    octave, that the fingering may emit (node cost below UNPLAYABLE)."""
    from dataclasses import replace

    from piano_anim.fingering.constants import UNPLAYABLE
    from piano_anim.fingering.trellis import COMBOS, hand_units, node_costs

    if not rig_minimum:
        spans = replace(spans, min_rig=np.zeros((6, 6)))
    chords, t = [], 0.0
    for combo, (a, b) in enumerate(COMBOS[2].tolist()):
        for k in range(1, 5):
            for low in range(60, 72):
                pitches = np.array([low, low + k])
                cost = node_costs(hand_units(pitches, "R")[None], keyboard.is_black(pitches)[None], spans)
                if cost[0, combo] < UNPLAYABLE:
                    chords.append(fingered("R", pitches, [a, b], t))
                    t += 1.0
    return chords


@pytest.mark.parametrize("size", ["S", "M", "L"])
def test_posing_reaches_every_close_span_the_fingering_may_emit(size):
    """The other end of the spans: fingers held close together. Parncutt's table allows
    2-5 on a third, which the rig cannot converge to; with the rig's minima
    (assets.finger_spans.RIG_MIN_SPAN_KEYS, scaled with the hand) every close chord the
    fingering may emit is reached, by the rig's own kinematics too, and without them
    (medium hand) some are not."""
    from piano_anim.assets.finger_spans import finger_spans

    spans = finger_spans(size)
    chords = _close_pairs(spans)
    poses = pose_hand(HandPlan("R", tuple(chords)), hand_size(size), optimise_poses=False)
    assert len(chords) > 300 and poses.infeasible == ()
    assert assert_reachable(poses.initial, size=hand_size(size)) >= 2 * len(chords)
    if size != "M":
        return
    table_only = _close_pairs(spans, rig_minimum=False)
    unreached = pose_hand(HandPlan("R", tuple(table_only)), SIZE, optimise_poses=False).infeasible
    assert {(2, 4), (2, 5)} <= {table_only[i].fingers for i in unreached}


def test_make_feasible_moves_the_wrist_without_turning_the_hand():
    """A chord out of reach from its initial pose is brought within reach by moving the
    wrist with the yaw eq. 5 gives at the initial position held (as a fixed offset, c4):
    moving it sideways with eq. 5 recomputed would turn the hand too."""
    from piano_anim.posing.optimise import Problem, make_feasible, worst_margin
    from piano_anim.posing.wrist import eq5_weights, initial_pose

    model = hand_model(SIZE)
    # C4 with the thumb, the other fingers waiting far up (pre-placed for a leap):
    # the initial pose leaves the thumb out of reach.
    tips = np.array([contact_points(model, [60, 72, 74, 76, 77], [1, 2, 3, 4, 5])])
    tips[0, 1:, 2] += 0.01
    instructed = np.array([[True, False, False, False, False]])
    pos, rot = initial_pose(model, SIZE, tips, instructed)
    problem = Problem(model, tips, instructed, rot[:, 0], rot[:, 1], np.zeros(1), eq5_weights(SIZE))
    assert worst_margin(problem, pos)[0] < 0
    fixed, infeasible = make_feasible(problem, pos)
    assert not infeasible[0] and worst_margin(problem, fixed)[0] >= -1e-4
    assert np.linalg.norm(fixed - pos) > 0.005
    np.testing.assert_allclose(problem.rotation(fixed, np.arange(1))[0][0, 2], rot[0, 2], atol=1e-9)


def test_a_chord_out_of_reach_is_tried_once(monkeypatch):
    """The left hand's C# minor triad C#3 E3 G#3 fingered 4 2 1 (black, white, black; as
    the fingering once gave the Presto study's left hand) is out of the pose's reach,
    where the same shape on white keys, A2 C3 E3, reaches. A try at a stretch turn is up
    to five SLSQP solves, from each of six places: the same chord struck again (the same
    shape, from the same place) is not solved again, so its cost does not grow with the piece."""
    assert pose_hand(HandPlan("L", (fingered("L", [45, 48, 52], [4, 2, 1], 0.0),)), SIZE, False).infeasible == ()
    tips, instructed, _ = chord_targets(MODEL, fingered("L", [49, 52, 56], [4, 2, 1], 0.0))
    tips, instructed = mirror_points(tips[None]), instructed[None]
    pos, rot = wrist.initial_pose(MODEL, SIZE, tips, instructed)
    problem = O.Problem(MODEL, tips, instructed, rot[:, 0], rot[:, 1], np.zeros(1), wrist.eq5_weights(SIZE))
    solves = []
    real = O.minimize
    monkeypatch.setattr(O, "minimize", lambda *a, **k: solves.append(1) or real(*a, **k))
    turns: dict = {}
    assert O._stretch_turn(problem, 0, pos[0], turns) is None
    assert len(solves) == 5
    assert O._stretch_turn(problem, 0, pos[0], turns) is None
    assert len(solves) == 5
    assert problem.yaw_offset[0] == 0.0 and problem.roll[0] == rot[0, 1]


@pytest.mark.parametrize(
    "hand, pitches, fingers",
    [
        ("R", [68, 72, 75, 80], [1, 2, 3, 5]),  # A-flat C E-flat A-flat
        ("R", [70, 74, 77, 82], [1, 2, 3, 5]),  # B-flat D F B-flat
        ("R", [73, 76, 85], [1, 2, 5]),  # C-sharp E C-sharp
        ("L", [46, 53, 58], [5, 2, 1]),  # B-flat F B-flat
    ],
)
def test_a_black_key_octave_around_white_keys_plays_them_between_the_black_keys(hand, pitches, fingers):
    # out of reach with the white keys struck in front of the black keys; in reach with
    # them struck on their narrow part, between the black keys, as a pianist moves in
    chord = fingered(hand, pitches, fingers, 0.0)
    poses = pose_hand(HandPlan(hand, (chord,)), SIZE, optimise_poses=False)
    assert poses.infeasible == ()
    pose = poses.optimised[0]
    assert unmet_fingers(pose, SIZE)[0] == []
    for pitch, finger in zip(chord.chord.pitches, chord.fingers):
        x, y, _ = pose.fingertips[finger - 1]
        x0, x1, y0, y1 = keyboard.key_top_rects(pitch)[1]  # the back part (a black key: its top)
        assert x0 < x < x1 and y0 < y < y1, (pitch, x, y)
    # without the second try (every white key in front), the chord is out of reach
    tips, instructed, _ = chord_targets(MODEL, chord)
    tips = mirror_points(tips) if hand == "L" else tips
    pos, rot = wrist.initial_pose(MODEL, SIZE, tips[None], instructed[None])
    problem = O.Problem(MODEL, tips[None], instructed[None], rot[:, 0], rot[:, 1], np.zeros(1), wrist.eq5_weights(SIZE))
    assert O.make_feasible(problem, pos)[1][0]


def _palm_clearance(pose, size=SIZE):
    """Lowest corner of the palm (hand_geometry.palm_corners) above the key tops under
    it, as posing's palm margin counts them (m): a black key's top from their front on."""
    r = euler_matrices(np.array(pose.wrist.rotation))
    pts = hg.palm_corners(size.scale) @ r.T + np.array(pose.wrist.position)
    y = pts[:, 1]
    floor = np.where(
        y >= keyboard.BLACK_KEY_FRONT_Y, keyboard.BLACK_KEY_HEIGHT, np.where(y >= -C.PALM_FRONT, 0.0, -np.inf)
    )
    return float((pts[:, 2] - floor).min())


def test_the_palm_stays_above_the_black_keys_in_an_octave_on_them():
    """D#4-D#5 with thumb and little finger: eq. 6-7 and the reach alone put the palm's
    front 12 mm into the black keys' level; the pose keeps it PALM_CLEARANCE above."""
    poses = pose_hand(HandPlan("R", (fingered("R", [63, 75], [1, 5], 0.0),)), SIZE)
    assert poses.infeasible == ()
    assert_reachable(poses.optimised)
    assert _palm_clearance(poses.optimised[0]) >= C.PALM_CLEARANCE - 1e-4


@pytest.mark.parametrize(
    "pitches, fingers",
    [([60, 76], [1, 5]), ([72, 74, 77, 82], [1, 2, 3, 5])],
    ids=["tenth C4-E5", "the rag's C5 D5 F5 A#5"],
)
def test_a_stretch_reached_only_flat_is_posed_from_a_higher_wrist(pitches, fingers):
    """A tenth (C4-E5, 1-5), and the Maple Leaf Rag's C5 D5 F5 A#5 with 1 2 3 5 (its palm
    2.4 mm into the keys at 107.5 s): with eq. 6's pitch (the hand pitched down as the
    fingers spread) only a flat hand reaches them, its palm 4-9 mm lower than
    PALM_CLEARANCE; pitched up (the wrist higher, the fingers more curled, as the rig's
    joints allow) the palm is PALM_CLEARANCE above the keys, the keys still played, and
    the optimisation keeps it so."""
    chords = (fingered("R", pitches, fingers, 0.0), fingered("R", pitches, fingers, 0.5))
    poses = pose_hand(HandPlan("R", chords), SIZE)
    assert poses.infeasible == ()
    assert_reachable(poses.optimised)
    for pose in poses.optimised:
        assert _palm_clearance(pose) >= C.PALM_CLEARANCE - 1e-4, _palm_clearance(pose)
        assert pose.wrist.rotation[0] < 0.0  # pitched up: eq. 6 pitches a spread hand down


def test_a_held_key_that_would_keep_the_palm_in_the_keys_is_let_go():
    """The little finger holding A#5 while the thumb strikes F#4: the stretch is reached
    only with the hand flat, its palm in the keys, even pitched up; posed with A#5 let go
    (the chord's held notes dropped: motion lets the key up once the finger no longer
    reaches it), the palm is PALM_CLEARANCE above the keys. A held key that fits stays
    held: E5 under the little finger, and A5 (h186 at 34.3 s, let go before the hand
    could be pitched up: from a higher wrist the palm is PALM_CLEARANCE above the keys)."""
    for top, let_go in ((82, True), (81, False), (76, False)):
        first = fingered("R", [top], [5], 0.0)
        second = replace(fingered("R", [66], [1], 0.25), held=((first.chord.notes[0], 5),))
        poses = pose_hand(HandPlan("R", (first, second)), SIZE)
        assert poses.infeasible == ()
        assert_reachable(poses.optimised)
        pose = poses.optimised[1]
        assert (pose.source.held == ()) == let_go, top
        assert pose.instructed[4] != let_go
        assert _palm_clearance(pose) >= C.PALM_CLEARANCE - 1e-4, (top, _palm_clearance(pose))
