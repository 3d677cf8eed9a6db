"""The evaluator (piano_anim.blender.evaluate) on hand-made scenes whose answer is known.

A tiny piece is animated by the project's own ``performance.load`` (right hand C4 1.0-2.0 s
with the thumb, E4 2.5-3.0 s; left hand C3 1.0-2.0 s); each test then writes an edited
copy of its motion curves into the scene (``keyframes.write_motion``: a finger lifted, a
key let up early, a pad pushed into a key, a key moved with no note...) and checks that
the measure the docstring defines sees exactly the defect made, against the scene as
animated. The original motion is written back after each test.
"""

from dataclasses import replace

import numpy as np
import pytest

pytestmark = pytest.mark.blender

C4, D4, E4, G5 = 60, 62, 64, 79


@pytest.fixture(scope="module")
def ev():
    pytest.importorskip("bpy")
    from piano_anim.blender import evaluate

    return evaluate


@pytest.fixture(scope="module")
def scene(ev, tmp_path_factory):
    """(load result, record, the report of the scene as animated)."""
    from midi_builder import notes, track, write

    right = track(notes([(C4, 960, 1920), (E4, 2400, 2880)]), "Right")  # 120 bpm: 960 ticks a second
    left = track(notes([(48, 960, 1920)]), "Left")
    path = write(tmp_path_factory.mktemp("evaluator") / "tiny.mid", [right, left])
    result, record = ev.animate_file(path)
    return result, record, ev.evaluate_loaded(result, record)


@pytest.fixture
def edit(scene):
    """``edit(motion)`` writes ``motion`` into the scene; the original is written back after."""
    from piano_anim.blender import keyframes

    result, record, _ = scene

    def write(motion):
        keyframes.write_motion(motion, result.objects, start_frame=record["start_frame"], fps=record["fps"])

    yield write
    write(result.pipeline.motion)


def _with_hand(motion, side, **changes):
    hands = dict(motion.hands)
    hands[side] = replace(hands[side], **changes)
    return replace(motion, hands=hands)


def _with_finger(motion, side, finger, target=None, influence=None):
    hand = motion.hands[side]
    changes = {}
    if target is not None:
        changes["fingertip_targets"] = {**hand.fingertip_targets, finger: target}
    if influence is not None:
        changes["ik_influence"] = {**hand.ik_influence, finger: influence}
    return _with_hand(motion, side, **changes)


def _with_key(motion, pitch, curve):
    return replace(motion, keys={**motion.keys, pitch: curve})


def _linear(times, values):
    from piano_anim.motion.model import LINEAR, Curve

    return Curve(np.asarray(times, float), np.asarray(values, float), LINEAR)


def _ones(motion):
    return _linear([motion.start - 1.0, motion.duration + 1.0], [1.0, 1.0])


def _note(record, pitch):
    return next(n for n in record["notes"] if n["pitch"] == pitch)


def _grid_times(ev, record):
    frames, grid = ev.sample_times(record)
    return (frames[grid] - record["start_frame"]) / record["fps"], (frames - record["start_frame"]) / record["fps"]


def test_the_scene_as_animated_is_played(scene):
    _, record, base = scene
    assert [(n["name"], n["hand"], n["finger"]) for n in record["notes"]] == [
        ("C3", "L", 1),
        ("C4", "R", 1),
        ("E4", "R", 3),
    ]
    assert (
        base.correct == base.mid_ok == base.hold_ok == 3 and base.hold_samples_ok == base.hold_samples == 115 + 115 + 55
    )  # 120 samples a second
    assert base.keys_without_note == base.sink_samples == base.keys_moving_alone == base.limit_samples == 0
    g = base.figures()
    # the keys pass half their travel within a grid step before the onset and at the note's end
    assert g["key_recall_exact"] == g["key_precision_exact"] == g["key_f1_50ms"] == 1.0
    assert g["key_recall_exact_plan"] == g["key_f1_exact_plan"] == g["key_recall_50ms_plan"] == 1.0


def test_a_key_down_with_its_finger_12_mm_above_is_a_miss_at_onset_and_through_the_hold(ev, scene, edit):
    result, record, base = scene
    motion = result.pipeline.motion
    target = motion.hands["R"].fingertip_targets[1]
    edit(_with_finger(motion, "R", 1, replace(target, values=target.values + [0.0, 0.0, 0.012])))
    rep = ev.evaluate_loaded(result, record)
    assert rep.correct == 2 and rep.failures == {"height": 1}, rep.failed_notes
    assert rep.failed_notes[0][:4] == ("height", "C4", "R", 1)
    assert 11.0 < rep.max_height_mm < 13.0
    assert rep.mid_ok == 2 and rep.hold_ok == 2
    note = _note(record, C4)
    _, t = _grid_times(ev, record)
    held = np.sum((t >= note["start_s"] - 1e-6) & (t <= note["end_s"] - ev.RELEASE_ALLOWANCE + 1e-6))
    assert rep.hold_samples == base.hold_samples and rep.hold_samples_ok == base.hold_samples_ok - held
    assert rep.hold_failures == {"height": 1}
    # the key goes down and comes up by itself
    assert rep.keys_moving_alone > 0 and rep.keys_moving_alone_pitches == ["C4"]
    assert rep.figures()["hold_share"] == pytest.approx(2 / 3)


def test_a_key_rising_100_ms_before_its_note_ends_lowers_recall_by_as_much(ev, scene, edit):
    """C4's key on a curve of our own (down 0.96-1.00 s, up over 40 ms from its note's
    end, or from 100 ms before it): the pressed samples (above half the press) lost are
    the grid's between 80 ms before the end and the end, within 50 ms tolerance those up
    to 50 ms before the end."""
    from piano_anim.assets.keyboard import KEY_PRESS_ANGLE as P

    result, record, _ = scene
    motion = result.pipeline.motion
    s, e = _note(record, C4)["start_s"], _note(record, C4)["end_s"]
    assert (s, e) == (1.0, 2.0)

    def key_up_at(up):
        edit(_with_key(motion, C4, _linear([0.0, s - 0.04, s, up, up + 0.04], [0.0, 0.0, P, P, 0.0])))
        return ev.evaluate_loaded(result, record)

    held, early = key_up_at(e), key_up_at(e - 0.1)
    tg, _ = _grid_times(ev, record)
    lost = np.sum((tg > e - 0.08) & (tg < e))
    lost_50 = np.sum((tg > e - 0.08) & (tg < e - ev.TOL_F1))
    assert lost == 9 and lost_50 == 3
    assert early.key_fn[0] - held.key_fn[0] == lost and early.key_fn[1] - held.key_fn[1] == lost_50
    assert held.key_fn == [0, 0]
    tp, fn = early.key_tp[0], early.key_fn[0]
    assert early.figures()["key_recall_exact"] == pytest.approx(tp / (tp + fn)) and fn == lost
    # through the hold: held to the end it passes, up 100 ms early it fails (key not down)
    assert held.hold_ok == 3 and early.hold_ok == 2 and early.hold_failures == {"key not down": 1}
    assert early.correct == 3 and early.mid_ok == 3  # onset and mid-note come before


def test_a_note_the_plan_marks_as_not_holdable_is_counted_apart(ev, scene, edit):
    from piano_anim.assets.keyboard import KEY_PRESS_ANGLE as P

    result, record, _ = scene
    motion = result.pipeline.motion
    edit(_with_key(motion, C4, _linear([0.0, 0.96, 1.0, 1.9, 1.94], [0.0, 0.0, P, P, 0.0])))
    marked = {**record, "notes": [dict(n) for n in record["notes"]]}
    c4 = next(n for n in marked["notes"] if n["pitch"] == C4)
    c4.update(hold_reason="re-struck", release_s=1.9)
    rep = ev.evaluate_loaded(result, marked)
    assert rep.not_holdable == 1 and rep.not_holdable_reasons == {"re-struck": 1}
    assert rep.hold_ok == 2 and rep.hold_failures == {}
    g = rep.figures()
    assert g["hold_share"] == 1.0 and g["not_holdable_share"] == pytest.approx(1 / 3)
    # key recall: the samples from half way up (1.92 s) to 50 ms before the end are missed
    # against the note, none against the plan (due down until 1.9 s)
    assert rep.key_fn[1] > 0 and rep.key_fn_plan == [0, 0] and g["key_recall_50ms_plan"] == 1.0
    assert g["key_recall_50ms"] < 1.0
    # exact: the samples from 1.92 s to the note's end against the note, none against the plan
    assert rep.key_fn[0] > rep.key_fn[1] and g["key_recall_exact_plan"] == 1.0 > g["key_recall_exact"]
    assert g["key_f1_exact_plan"] > g["key_f1_exact"]
    # unmarked, the same scene fails the hold, and the plan's recall is the note's
    unmarked = ev.evaluate_loaded(result, record)
    assert unmarked.hold_failures == {"key not down": 1}
    assert unmarked.key_fn_plan == unmarked.key_fn == rep.key_fn


def test_a_pad_3_mm_into_a_neighbouring_key_is_a_sink_into_another_key(ev, scene, edit):
    """The right index (free while the thumb plays C4) held 3 mm under the top of D4,
    which it does not play, inside its outline, with full IK influence throughout."""
    from piano_anim.blender.scene import pad_point

    result, record, base = scene
    motion = result.pipeline.motion
    x, y, z = pad_point(D4, 2)
    point = [x, y, z - 0.003]
    edit(_with_finger(motion, "R", 2, _linear([motion.start - 1, motion.duration + 1], [point, point]), _ones(motion)))
    rep = ev.evaluate_loaded(result, record)
    _, t = _grid_times(ev, record)
    assert rep.sink_other_key >= np.sum((t >= 1.0) & (t <= 2.0))  # at least while C4 is held
    assert rep.sink_samples == rep.sink_other_key  # none in its own key
    assert 2.5 < rep.max_sink_mm < 3.5
    assert {(sk[1], sk[2], sk[3], sk[5]) for sk in rep.sinks} == {("R", 2, "D4", "other key")}
    assert rep.keys_without_note == 0  # D4 itself does not move: a pad inside it is not a press


def test_a_pad_3_mm_into_its_own_key_is_a_sink_into_its_own_key(ev, scene, edit):
    result, record, _ = scene
    motion = result.pipeline.motion
    target = motion.hands["R"].fingertip_targets[1]
    edit(_with_finger(motion, "R", 1, replace(target, values=target.values - [0.0, 0.0, 0.003])))
    rep = ev.evaluate_loaded(result, record)
    assert rep.sink_samples > 0 and rep.sink_other_key == 0
    assert {(sk[1], sk[2], sk[3], sk[5]) for sk in rep.sinks} == {("R", 1, "C4", "own key")}
    assert 2.5 < rep.max_sink_mm < 3.5
    assert rep.failures == {"height": 1}  # 3 mm below the pressed top at the onset


def test_a_key_moving_with_no_note_and_no_finger_is_counted(ev, scene, edit):
    """G5, far from both hands, goes down over 50 ms at 0.5 s and back up at 0.65 s."""
    from piano_anim.assets.keyboard import KEY_PRESS_ANGLE as P

    result, record, base = scene
    times, values = [0.0, 0.5, 0.55, 0.65, 0.7], [0.0, 0.0, P, P, 0.0]
    edit(_with_key(result.pipeline.motion, G5, _linear(times, values)))
    rep = ev.evaluate_loaded(result, record)
    tg, t = _grid_times(ev, record)
    a_grid, a_all = np.interp(tg, times, values), np.interp(t, times, values)
    assert rep.keys_moving_alone == np.sum(np.abs(np.diff(a_grid)) > ev.MOVE_SHARE * P) == 12
    assert rep.keys_moving_alone_pitches == ["G5"]
    assert rep.keys_without_note == np.sum(a_all > ev.KEY_DOWN_SHARE * P) and rep.keys_without_note_pitches == ["G5"]
    assert rep.key_fp[0] - base.key_fp[0] == np.sum(a_grid > ev.PRESSED_SHARE * P)
    assert rep.key_tp == base.key_tp and rep.key_fn == base.key_fn


def test_anticipation_is_the_time_the_pad_has_been_over_its_key_before_the_strike(ev, scene, edit):
    """The right hand (wrist and every target together) held 3 cm to the right of where it
    was until 0.5 or 0.6 s, back over 0.1 s: the thumb comes over C4 0.1 s later in the
    second case, its lead before C4's strike 0.1 s shorter."""
    result, record, base = scene
    motion = result.pipeline.motion
    hand = motion.hands["R"]
    dense = np.arange(motion.start - 0.5, motion.duration + 0.5, 1 / 240)

    def moved(back_at):
        def shift(curve):
            t = np.union1d(curve.times, dense)
            v = np.column_stack([np.interp(t, curve.times, curve.values[:, d]) for d in range(3)])
            v[:, 0] += 0.03 * np.clip((back_at + 0.1 - t) / 0.1, 0.0, 1.0)
            return _linear(t, v)

        targets = {f: shift(c) for f, c in hand.fingertip_targets.items()}
        edit(_with_hand(motion, "R", wrist_location=shift(hand.wrist_location), fingertip_targets=targets))
        rep = ev.evaluate_loaded(result, record)
        return rep.leads_ms[[n["pitch"] for n in record["notes"]].index(C4)]

    early, late = moved(0.5), moved(0.6)
    assert 200.0 < late < early < 700.0
    assert early - late == pytest.approx(100.0, abs=9.0)
    assert base.figures()["median_lead_ms"] > early  # as animated, over its key from the start


def test_target_jumps_fast_turns_and_wrist_jerk(ev, scene, edit):
    """Both wrists on their mean place and turn (no jerk, no turn), then: a 5 mm, 4 Hz
    sway along the keys (RMS jerk A (2 sin(w dt / 2) / dt)^3 / sqrt 2 on the grid's dt),
    a 20 deg turn of the right hand within one frame (600 deg/s: one fast turn), and a
    3 cm jump of the right little finger's target within 1 ms (one target jump)."""
    result, record, base = scene
    motion = result.pipeline.motion
    fps = record["fps"]
    t = np.arange(round(motion.start * 240) - 120, round(motion.duration * 240) + 120) / 240

    def still(m, sway=0.0, turn=0.0):
        for side, hand in motion.hands.items():
            loc = np.tile(hand.wrist_location.values.mean(0), (len(t), 1))
            loc[:, 0] += sway * np.sin(2 * np.pi * 4.0 * t)
            rot = np.tile(hand.wrist_rotation.values.mean(0), (len(t), 1))
            if side == "R":
                rot[:, 2] += np.radians(turn) * np.clip((t - 1.5) * fps, 0.0, 1.0)
            m = _with_hand(m, side, wrist_location=_linear(t, loc), wrist_rotation=_linear(t, rot))
        return m

    edit(still(motion))
    calm = ev.evaluate_loaded(result, record)
    assert calm.jerk_wrist_sq < 1e-6 * calm.jerk_wrist_n and calm.fast_turns == 0
    assert calm.target_jumps == base.target_jumps

    five = motion.hands["R"].fingertip_targets[5]
    i = np.searchsorted(five.times, 1.2)
    times = np.insert(five.times, i, five.times[i - 1] + 0.001)
    values = np.insert(five.values, i, five.values[i - 1] + [0.0, 0.0, 0.03], axis=0)
    assert times[i + 1] - times[i - 1] > ev.JUMP_TIME
    edited = _with_finger(still(motion, sway=0.005, turn=20.0), "R", 5, replace(five, times=times, values=values))
    edit(edited)
    rep = ev.evaluate_loaded(result, record, motion=edited)
    dt = 1 / (4 * fps)
    w = 2 * np.pi * 4.0
    assert rep.figures()["jerk_wrist_rms"] == pytest.approx(
        0.005 * (2 * np.sin(w * dt / 2) / dt) ** 3 / np.sqrt(2), rel=0.03
    )
    assert rep.fast_turns == 1
    assert rep.target_jumps == base.target_jumps + 1


def test_mid_note_over_the_holdable_notes_leaves_a_note_marked_not_holdable_out(ev, scene, edit):
    """C4 (1.0-2.0 s) up from 1.2 s: its mid-note sample (1.5 s) fails; marked not
    holdable, it counts against the mid-note share of all notes only."""
    from piano_anim.assets.keyboard import KEY_PRESS_ANGLE as P

    result, record, _ = scene
    motion = result.pipeline.motion
    edit(_with_key(motion, C4, _linear([0.0, 0.96, 1.0, 1.2, 1.24], [0.0, 0.0, P, P, 0.0])))
    unmarked = ev.evaluate_loaded(result, record)
    assert unmarked.mid_ok == unmarked.mid_holdable_ok == 2
    assert unmarked.figures()["mid_holdable_share"] == pytest.approx(2 / 3)
    marked = {**record, "notes": [dict(n) for n in record["notes"]]}
    next(n for n in marked["notes"] if n["pitch"] == C4).update(hold_reason="re-struck", release_s=1.2)
    rep = ev.evaluate_loaded(result, marked)
    g = rep.figures()
    assert rep.mid_ok == rep.mid_holdable_ok == 2
    assert g["mid_share"] == pytest.approx(2 / 3) and g["mid_holdable_share"] == 1.0
    # a note marked that passes its mid-note sample is left out too (E4 marked, C4 not)
    other = {**record, "notes": [dict(n) for n in record["notes"]]}
    next(n for n in other["notes"] if n["pitch"] == E4).update(hold_reason="re-struck", release_s=1e9)
    rep = ev.evaluate_loaded(result, other)
    assert rep.mid_ok == 2 and rep.mid_holdable_ok == 1
    assert rep.figures()["mid_holdable_share"] == pytest.approx(1 / 2)
