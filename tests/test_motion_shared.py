"""Motion curves of the shared MIDI files, played from the fixture key poses: keys,
fingertips and pedals checked against the key geometry, independently of motion/."""

import numpy as np
import pytest
from motion_fixtures import deepest_below_keys, fingered_notes, holds_off, onsets_off, pose_plan

from piano_anim import pipeline
from piano_anim.assets import keyboard as kb
from piano_anim.motion import constants as C
from piano_anim.motion.build import build_motion
from piano_anim.score import load_performance

FPS = 30.0


@pytest.fixture(scope="module")
def played(shared_data):
    out = []
    for path in sorted(shared_data.glob("**/*.mid")):
        perf = load_performance(path)
        plan = pose_plan(perf)
        out.append((path.name, perf, plan, build_motion(plan, fps=FPS)))
    assert len(out) > 100
    return out


def test_key_down_and_planned_finger_on_its_key_at_every_onset(played):
    assert sum(1 for *_, plan, _ in played for _ in fingered_notes(plan)) > 10000
    for name, _perf, plan, motion in played:
        assert not onsets_off(motion, plan), name


def early_releases(motion, perf, plan):
    """Keystrokes (pitch, key index) of fingered notes whose key starts rising more than
    UNHELD_ALLOWANCE before the note's end (issue 17: a release may begin that early),
    leaving out keys struck again before their note's end (a key struck again at or
    after it is held, and rises in the allowance: motion.timing)."""
    starts = {}
    for n in perf.notes:
        starts.setdefault(n.pitch, []).append(n.start)
    out = set()
    for _side, note, _finger in fingered_notes(plan):
        key = motion.keys[note.pitch]
        i = int(np.searchsorted(key.times, note.start))
        if key.times[i + 1] >= note.end - C.UNHELD_ALLOWANCE:
            continue
        later = [s for s in starts[note.pitch] if s > note.start + C.SAME_STROKE_INTERVAL]
        if later and min(later) < note.end:
            continue
        out.add((note.pitch, i))
    return out


def test_planned_finger_stays_on_the_pressed_key_through_the_hold(played):
    early = 0
    for name, perf, plan, motion in played:
        assert not holds_off(motion, plan), name
        # holds_off measures the hold on the key curve under test: a key let go early
        # is only right where build_motion released it early (and reports it).
        n = len(early_releases(motion, perf, plan))
        assert n <= motion.report["notes_released_early"], (name, n, motion.report["notes_released_early"])
        early += n
    assert early > 0  # the comparison is exercised (leaps release keys early)


def test_no_fingertip_target_ever_below_the_key_surface_under_it(played):
    for name, _perf, _plan, motion in played:
        assert deepest_below_keys(motion) <= 1e-6, name


@pytest.mark.parametrize(
    "name", ["midi/pianobooster/BeginnerCourse__03-UpAndDown.mid", "beringer/midi/scales_d_major.mid"]
)
def test_same_rules_hold_with_the_real_fingering_and_posing_stages(shared_data, name):
    result = pipeline.run(shared_data / name)
    motion, plan = result.motion, result.poses
    assert not onsets_off(motion, plan)
    assert not holds_off(motion, plan)
    assert deepest_below_keys(motion) <= 1e-6


def test_scales_pass_the_thumb_under_and_the_fingers_over_it_legato(shared_data):
    """In the white-key major scales (two octaves, both hands, thumb under 3 and 4, 3 and
    4 over the thumb) the crossed finger holds its key until the next one is down: with
    the thumb's opposition (assets.hand_geometry, CMC adduction to 45 deg) at most 10 of
    their 870 keys rise more than UNHELD_ALLOWANCE before their note's end: the thumb
    reaches its key beyond the held finger's."""
    early = notes = 0
    for key in ("c", "d", "f", "g", "a"):
        result = pipeline.run(shared_data / f"beringer/midi/scales_{key}_major.mid")
        perf = result.performance
        early += len(early_releases(result.motion, perf, result.poses))
        notes += len(perf.notes)
    assert notes == 870 and early <= 10


def test_key_curves_only_go_down_with_a_note_and_come_up_between_strikes(played):
    for name, perf, _plan, motion in played:
        by_pitch = {}
        for n in perf.notes:
            by_pitch.setdefault(n.pitch, []).append(n)
        assert set(motion.keys) == set(by_pitch)
        for pitch, curve in motion.keys.items():
            notes = sorted(by_pitch[pitch], key=lambda n: n.start)
            starts = np.array([n.start for n in notes])
            ends = np.array([n.end for n in notes])
            down = curve.values > 0
            # every key time with the key down lies inside one of its notes' strokes
            j = np.searchsorted(starts, curve.times[down] - C.STRIKE_TIME_SOFT - 1e-9, side="right")
            j = np.clip(j, 0, len(notes) - 1)
            k = np.clip(j - 1, 0, len(notes) - 1)
            t_down = curve.times[down]

            def inside(i, t_down=t_down, starts=starts, ends=ends):
                return (t_down >= starts[i] - C.STRIKE_TIME_SOFT - 1e-9) & (t_down <= ends[i] + C.RELEASE_TIME + 1e-9)

            assert np.all(inside(j) | inside(k)), (name, pitch)
            # between two strikes of the key it rises, at least REPEAT_RISE of its travel
            for a, b in zip(starts[:-1], starts[1:]):
                if b - a < C.SAME_STROKE_INTERVAL:
                    continue
                between = (curve.times > a) & (curve.times < b)
                risen = (1.0 - C.REPEAT_RISE) * kb.KEY_PRESS_ANGLE + 1e-12
                assert np.any(curve.values[between] <= risen), (name, pitch, a, b)


@pytest.fixture(scope="module")
def small_played(small):
    """The conftest's two-hand piece: a sustain interval 0 - 0.9375 s."""
    perf = load_performance(small)
    plan = pose_plan(perf)
    return [(small.name, perf, plan, build_motion(plan, fps=FPS))]


def assert_pedals_follow_their_intervals(played):
    """Checks every pedal of every piece; returns how many (piece, pedal) were checked."""
    seen = 0
    for name, perf, _plan, motion in played:
        names = {p.pedal for p in perf.pedals}
        assert set(motion.pedals) == names
        for pedal in names:
            iv = sorted((p.start, p.end) for p in perf.pedals if p.pedal == pedal)
            curve = motion.pedals[pedal]
            for s, e in iv:
                for t in (s, 0.5 * (s + e), e):
                    assert np.interp(t, curve.times, curve.values) == 1.0, (name, pedal, s, e)
            for (_s0, e0), (s1, _e1) in zip(iv[:-1], iv[1:]):
                if s1 - e0 > 2 * C.PEDAL_PRESS_TIME:
                    assert np.interp(0.5 * (e0 + s1), curve.times, curve.values) == 0.0
            assert np.interp(iv[0][0] - 2 * C.PEDAL_PRESS_TIME, curve.times, curve.values) == 0.0
            seen += 1
    return seen


def test_pedal_curves_follow_the_pedal_intervals(played, small_played):
    # The shared files have no pedal: the small piece's sustain keeps this from passing
    # on nothing.
    assert assert_pedals_follow_their_intervals(played + small_played) >= 1


def test_pedal_curves_follow_the_pedal_intervals_of_the_small_piece(small_played):
    ((name, perf, plan, motion),) = small_played
    assert [(p.pedal, p.start, p.end) for p in perf.pedals] == [("sustain", 0.0, pytest.approx(0.9375))]
    assert assert_pedals_follow_their_intervals(small_played) == 1
    sus = motion.pedals["sustain"]
    assert np.interp(0.9375 + 2 * C.PEDAL_PRESS_TIME, sus.times, sus.values) == 0.0  # up after it
    assert np.interp(0.9375 + 0.5 * C.PEDAL_PRESS_TIME, sus.times, sus.values) == pytest.approx(0.5)


def all_curves(motion):
    yield from motion.keys.values()
    yield from motion.pedals.values()
    for hand in motion.hands.values():
        yield hand.wrist_location
        yield hand.wrist_rotation
        yield from hand.fingertip_targets.values()
        yield from hand.ik_influence.values()
        yield from hand.fk_angles.values()


@pytest.mark.parametrize("fps", [24.0, 30.0, 60.0])
def test_curve_times_strictly_increase_even_as_float32_frames(played, fps):
    for name, _perf, _plan, motion in played:
        for curve in all_curves(motion):
            assert np.all(np.diff(curve.times) > 0), name
            frames = (1 + np.asarray(curve.times) * fps).astype(np.float32)  # as the writer stores them
            assert np.all(np.diff(frames) > 0), name
        assert motion.start <= min(c.times[0] for c in all_curves(motion))
        assert motion.duration >= max(c.times[-1] for c in all_curves(motion))


def test_ik_is_full_while_a_finger_strikes_holds_and_releases(played):
    dips = 0
    for name, _perf, plan, motion in played[::4]:
        for side, note, finger in fingered_notes(plan):
            infl = motion.hands[side].ik_influence[finger]
            key = motion.keys[note.pitch].times  # strike, onset, hold end, up per stroke
            i = int(np.argmin(np.abs(key - note.start)))
            held = key[i + 1] if i + 1 < len(key) else note.end  # (released early where the hand must leave)
            for t in (note.start - C.STRIKE_TIME_SOFT, note.start, 0.5 * (note.start + held)):
                if infl.times[0] <= t:
                    assert np.interp(t, infl.times, infl.values) == pytest.approx(1.0), (name, note)
        dips += sum(np.any(c.values < 1) for h in motion.hands.values() for c in h.ik_influence.values())
    assert dips > 0  # FK is blended in somewhere (long free movements)


def test_neighbouring_fingertips_rarely_come_closer_than_the_gap(played):
    # Posing may place two waiting fingertips on one spot and fingers move at different
    # times; what is left after spacing and passing over is reported, and must stay rare.
    # Highest: this hand's right hand in Bach's prelude, 0.137 (0.066 before fingers rode
    # their keys to the top: the free move after it overlaps a neighbour's; branch alone17).
    for name, _perf, _plan, motion in played:
        for side in motion.hands:
            assert motion.report[f"share_of_keys_closer_than_gap_{side}"] < 0.15, name
            assert motion.report[f"min_fingertip_distance_{side}"] > 0.0, name


def _closest_between_hands(motion):
    from piano_anim.motion.model import interp_rows

    t = np.arange(0.0, motion.duration, 1 / 120)
    tips = {
        h: np.stack([interp_rows(t, c.times, c.values) for c in hand.fingertip_targets.values()])
        for h, hand in motion.hands.items()
    }
    return float(np.linalg.norm(tips["R"][:, None] - tips["L"][None], axis=3).min())


def _other_hands_rule(rule, pos, side):
    """``rule`` (hands_apart.clear_of or over) applied to free targets ``pos`` (5, 3) at
    0, 0.98, 1, 1.02 and 2 s, the other hand's one fingertip resting at the origin; the
    move must come and go at HANDS_SHIFT_SPEED around the moment at 1 s and leave the
    first and last alone."""
    from piano_anim.motion.model import Curve

    other = [Curve(np.array([0.0, 2.0]), np.zeros((2, 3)))]
    out = rule(np.array([0.0, 0.98, 1.0, 1.02, 2.0]), pos, other, side)
    moved = np.linalg.norm(out - pos, axis=1)
    np.testing.assert_allclose(moved[[1, 3]], moved[2] - 0.02 * C.HANDS_SHIFT_SPEED)  # ramps in and out
    np.testing.assert_array_equal(out[[0, 4]], pos[[0, 4]])  # long before and after: untouched
    return out


def test_free_fingertips_keep_clear_of_the_other_hand(shared_data, monkeypatch):
    """C diminished seventh arpeggios, the hands an octave apart: free fingertips of one
    hand come where the other plays (the thumbs meet). Kept clear of the other hand
    (motion.hands_apart), the two hands' fingertips stay 10 mm apart (pad centres; a
    finger riding its key to the top is not moved clear); without, they meet (pad centres
    1.3 mm apart)."""
    from piano_anim.motion.hands_apart import clear_of

    poses = pipeline.run(shared_data / "beringer/midi/arpeggios_dim7_c.mid", until="poses").poses
    assert _closest_between_hands(build_motion(poses, fps=FPS)) > 0.010
    monkeypatch.setattr(C, "HANDS_GAP", 0.0)
    assert _closest_between_hands(build_motion(poses, fps=FPS)) < 0.005

    # the rule itself: across the keys to the hand's own side (left for the left hand)
    # until HANDS_GAP away, the shift coming and going at HANDS_SHIFT_SPEED
    monkeypatch.undo()
    pos = np.array([[0.05, 0.0, 0.0], [0.05, 0.0, 0.0], [0.004, 0.0, 0.003], [0.05, 0.0, 0.0], [0.0, 0.03, 0.0]])
    out = _other_hands_rule(clear_of, pos, "L")
    np.testing.assert_allclose(out[2], [-np.sqrt(C.HANDS_GAP**2 - 0.003**2), 0.0, 0.003])
    assert np.all(out[:, 0] <= pos[:, 0]) and np.all(out[:, 1:] == pos[:, 1:])


def test_a_waiting_fingertip_with_no_room_beside_its_neighbours_waits_above_them(shared_data, monkeypatch):
    """The top of D harmonic minor, C#6 D6 C#6 with fingers 3 5 3: the ring finger waits
    where there is no room for it between the middle finger on the black key and the
    little finger beside it, so it waits CROSS_CLEARANCE above them (its pad 3.3 mm from
    the middle finger's rising off C#6 when it waited level with them)."""

    poses = pipeline.run(shared_data / "beringer/midi/scales_d_minor_harmonic.mid", until="poses").poses
    assert build_motion(poses, fps=FPS).report["min_fingertip_distance_R"] > 0.005
    monkeypatch.setattr(C, "CROSS_CLEARANCE", 0.0)
    monkeypatch.setattr(C, "PAD_GAP", 0.0)  # (the last push apart, fingertips._pads_apart, off too)
    assert build_motion(poses, fps=FPS).report["min_fingertip_distance_R"] < 0.0035


def test_a_free_thumb_keeps_its_side_of_the_index(shared_data, monkeypatch):
    """F dominant seventh arpeggios, the right hand: the thumb, free first, goes to its
    place beside the index while the index is still on its way there, and waits beside
    it, not in it (targets 12 mm apart; 6.7 mm when only fingers 2-5 are kept apart, the
    free thumb curled towards its base, THUMB_RELAXED_FLEX). Where the hand crosses over
    or under, the thumb is left out (it passes the others there)."""
    from piano_anim.motion import fingertips

    poses = pipeline.run(shared_data / "beringer/midi/arpeggios_dom7_f.mid", until="poses").poses
    assert build_motion(poses, fps=FPS).report["min_fingertip_distance_R"] > 0.009
    # the thumb left out of the spacing: a metre to its side there, and kept as it was
    spaced = fingertips._spaced_free_moves

    def without_thumb(curves, hand_poses):
        t, pos, kind = curves[1]
        far = pos.copy()
        far[:, 0] -= 1.0 if hand_poses.side == "R" else -1.0
        out, moved = spaced({**curves, 1: (t, far, kind)}, hand_poses)
        return {**out, 1: curves[1]}, {**moved, 1: t[:0]}

    monkeypatch.setattr(fingertips, "_spaced_free_moves", without_thumb)
    monkeypatch.setattr(C, "PAD_GAP", 0.0)  # (the last push apart, fingertips._pads_apart, off too)
    # (and the held targets where they were planned: a held index slid along its key
    # leaves the free thumb more room, and the comparison would show less)
    monkeypatch.setattr(fingertips, "_held_in_reach", lambda t, pos, kind, *_: (t, pos, kind))
    assert build_motion(poses, fps=FPS).report["min_fingertip_distance_R"] < 0.008


def test_free_thumbs_of_both_hands_between_them_pass_one_over_the_other(shared_data, monkeypatch):
    """A major scales, where the hands play a sixth apart (C#5-A5 over E4-C#5): each
    thumb waits for its next key over C#5-D5, where the other's does. Moved across the
    keys, each would leave its finger's reach, so (hands_apart.over) the right thumb
    goes over the left: 8.4-8.9 mm apart (pad centres), 4.5-5.2 mm without. (Posing
    differs in the last bits from one process to the next, and SLSQP carries that into
    tenths of a millimetre here: hence margins, and the rule's gain compared.) The
    thumbs wait there as the legato arrivals leave them without a place near the pose a
    hand leaves (LEGATO_REFINE_LEAVING): with it, a held key keeps them apart (12-13 mm
    with or without the rule). The left hand turns at C#5 with 4 3 4, written in (the
    planner's own 3 2 3, the book's, keeps the thumbs apart there)."""
    from dataclasses import replace

    from piano_anim.motion import fingertips
    from piano_anim.motion.hands_apart import over
    from piano_anim.motion.model import Curve
    from piano_anim.posing import constants as posing_constants
    from piano_anim.posing.arrival import with_arrivals

    performance = load_performance(shared_data / "beringer/midi/scales_a_major.mid")
    left = list(performance.chords["L"])
    top = max(range(len(left)), key=lambda i: left[i].pitches)
    written = {}
    for i, finger in zip((top - 1, top, top + 1), (4, 3, 4)):
        (note,) = left[i].notes
        written[note] = replace(note, finger=finger)
        left[i] = replace(left[i], notes=(written[note],))
    performance = replace(
        performance,
        notes=tuple(written.get(n, n) for n in performance.notes),
        chords={**performance.chords, "L": tuple(left)},
    )
    poses = pipeline.run_performance(performance, until="poses").poses
    monkeypatch.setattr(posing_constants, "LEGATO_REFINE_LEAVING", ((0.0, 0.0),) * 6)
    poses = with_arrivals(poses)
    with_over = _closest_between_hands(build_motion(poses, fps=FPS))
    monkeypatch.setattr(fingertips, "over", lambda t, pos, other, side: pos)
    without = _closest_between_hands(build_motion(poses, fps=FPS))
    assert with_over > 0.0075 and without < 0.006 and with_over - without > 0.0025, (with_over, without)

    # the rule itself: the right hand's target over the left's when level, raised until
    # HANDS_GAP away, the lift coming and going at HANDS_SHIFT_SPEED; the lower one stays
    monkeypatch.undo()
    pos = np.array([[0.0, 0.05, 0.0], [0.0, 0.05, 0.0], [0.004, 0.0, 0.0], [0.0, 0.05, 0.0], [0.03, 0.0, 0.0]])
    out = _other_hands_rule(over, pos, "R")
    np.testing.assert_allclose(out[2], [0.004, 0.0, np.sqrt(C.HANDS_GAP**2 - 0.004**2)])
    assert np.all(out[:, 2] >= pos[:, 2]) and np.all(out[:, :2] == pos[:, :2])
    level = [Curve(np.array([0.0, 2.0]), np.zeros((2, 3)))]
    np.testing.assert_array_equal(over(np.array([1.0]), pos[2:3], level, "L"), pos[2:3])
