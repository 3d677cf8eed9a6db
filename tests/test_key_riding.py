"""No key moves by itself (issue 17): the pressing finger is on its key as it starts
down, holds it and rides it all the way back up, its target keyed at the key's own
times; a key its finger must leave early, or whose hand moves on as it rises, rises
faster, with the finger."""

import numpy as np
import pytest
from motion_fixtures import performance_from, posed, strokes_off
from test_motion_rules import HOLD, at, reaches

from piano_anim.motion import constants as C
from piano_anim.motion.build import build_motion
from piano_anim.motion.timing import key_timing, release_by, rise_by, strike_by, strike_from
from piano_anim.score.model import Note

C_MAJOR = [60, 62, 64, 65, 67, 69, 71, 72, 74, 76, 77, 79]


def _run(rate, pitches, hand="R"):
    step = 1.0 / rate
    return [(p, i * step, (i + 1) * step, 90, hand) for i, p in enumerate(pitches)]


PIECES = {
    # fast scales up and down: thumb under, fingers over, the hand moving on all the while
    "scale_up_and_down": _run(10.0, C_MAJOR + C_MAJOR[-2::-1]),
    "left_scale": _run(12.0, [p - 24 for p in C_MAJOR[::-1]], "L"),
    # chords an octave apart, 0.1 s between them: the hand leaves as the keys start rising
    "chord_leaps": [(p + 12 * (k % 2), 0.3 * k, 0.3 * k + 0.2, 100, "R") for k in range(4) for p in (60, 64, 67)],
    "repeated_notes": _run(12.0, [64] * 10),
    "trill": _run(14.0, [72, 74] * 8),
}


@pytest.fixture(scope="module", params=sorted(PIECES))
def played(request):
    plan = posed(performance_from(PIECES[request.param]))
    return plan, build_motion(plan, fps=30.0)


def test_every_finger_is_on_its_key_from_the_strike_to_the_top_of_its_rise(played):
    plan, motion = played
    assert not strokes_off(motion, plan)


def test_a_key_whose_finger_must_leave_at_once_rises_faster_with_it():
    notes = [Note(60, 0.0, 0.3, 90, "R", 0, 0), Note(62, 1.0, 1.3, 90, "R", 0, 0)]
    strokes = key_timing(notes)
    rising = float(strokes.up[0] - strokes.hold_end[0])
    assert rising == pytest.approx(C.RELEASE_TIME)
    # up by 50 ms after the onset: the hold is as short as it may be, and the key rises
    # in the time left, not at its own speed after the finger has gone
    cut = release_by(strokes, np.array([0]), np.array([0.05]))
    assert cut.hold_end[0] == pytest.approx(C.MIN_HOLD_TIME) and cut.up[0] == pytest.approx(0.05)
    # ... but never in less than MIN_RISE_TIME; with time enough, at its own speed
    at_once = release_by(strokes, np.array([0]), np.array([0.0]))
    assert at_once.up[0] - at_once.hold_end[0] == pytest.approx(C.MIN_RISE_TIME)
    later = release_by(strokes, np.array([0]), np.array([0.2]))
    assert later.up[0] == pytest.approx(0.2) and later.up[0] - later.hold_end[0] == pytest.approx(rising)
    assert (cut.hold_end[1], cut.up[1]) == (strokes.hold_end[1], strokes.up[1])


def test_a_key_that_must_be_up_sooner_rises_faster_and_is_half_way_up_when_it_was():
    notes = [Note(60, 0.0, 0.3, 90, "R", 0, 0)]
    strokes = key_timing(notes)
    half = float(strokes.hold_end[0] + strokes.up[0]) / 2  # the note's end
    assert half == pytest.approx(0.3)
    sooner = rise_by(strokes, np.array([0]), np.array([0.31]))
    assert sooner.up[0] == pytest.approx(0.31) and (sooner.hold_end[0] + sooner.up[0]) / 2 == pytest.approx(half)
    # where that leaves less than MIN_RISE_TIME, the key rises in that, up by the time given
    soon = rise_by(strokes, np.array([0]), np.array([0.3]))
    assert soon.up[0] == pytest.approx(0.3) and soon.up[0] - soon.hold_end[0] == pytest.approx(C.MIN_RISE_TIME)
    # never starting to rise earlier than it did, nor up later
    never = rise_by(strokes, np.array([0]), np.array([0.0]))
    assert never.hold_end[0] == strokes.hold_end[0] and never.up[0] == pytest.approx(
        strokes.hold_end[0] + C.MIN_RISE_TIME
    )
    same = rise_by(strokes, np.array([0]), np.array([1.0]))
    assert same.hold_end[0] == strokes.hold_end[0] and same.up[0] == strokes.up[0]


def test_where_the_hand_leaves_as_its_keys_rise_they_are_up_while_the_fingers_reach_them():
    """Chords an octave apart, 0.1 s between them: the wrist sets off as the keys start
    rising; each key is back up, its finger riding it, before the wrist takes the key out
    of the finger's reach (as posing's model tells it: HELD_REACH_TOL), sooner than it
    would rise by itself."""
    plan = posed(performance_from(PIECES["chord_leaps"]))
    motion = build_motion(plan, fps=30.0)
    faster = 0
    for kp in plan.hands["R"].optimised[:-1]:
        for note, finger in zip(kp.notes, kp.fingers):
            tip = kp.fingertips[finger - 1]
            key = motion.keys[note.pitch]
            i = int(np.searchsorted(key.times, note.start - 1e-9))
            hold, up = key.times[i + 1], key.times[i + 2]
            assert key.values[i + 2] == 0.0
            assert reaches(motion, finger, np.array(tip), np.linspace(hold, up, 9), C.HELD_REACH_TOL).all()
            faster += up - hold < C.RELEASE_TIME - 1e-9
    assert faster >= 3
    assert not strokes_off(motion, plan)
    # the hand did move on while they rose
    wrist = motion.hands["R"].wrist_location
    key = motion.keys[60]
    hold, up = key.times[HOLD], key.times[HOLD + 1]
    assert abs(at(wrist, up, 0) - at(wrist, hold, 0)) > 0.005


def test_a_key_the_other_hand_strikes_again_is_unheld_as_struck_again():
    """The demo's D4: the left hand holds G3 B3 D4, the right hand strikes D4 before its
    end, and the left hand's fingers go on to their next chord later. The key rises for
    the right hand's strike (its own timing), not for the left finger's next note."""
    from test_motion_rules import build

    from piano_anim.motion import build as motion_build

    left = [(p, 0.0, 1.2, 70, "L") for p in (55, 59, 62)] + [(p, 1.25, 2.4, 70, "L") for p in (53, 57, 60)]
    _, plan, motion = build([*left, (62, 0.3, 0.6, 80, "R")])
    d4 = next(n for n in plan.performance.notes if n.pitch == 62 and n.hand == "L")
    assert motion.unheld[d4].reason == motion_build.UNHELD_REASONS[0]
    assert motion.unheld[d4].release_s < 0.3
    # where no other stroke comes, its next chord's limit is the reason, as before
    _, plan, alone = build(left)
    assert alone.unheld and all(u.reason == motion_build.UNHELD_REASONS[2] for u in alone.unheld.values())


def test_a_key_struck_again_but_let_go_early_rises_fully_rather_than_wait_part_way_down():
    """Abutting notes of one key: the first rises part-way (REPEAT_RISE) after its hold to
    be struck again. Where its finger must leave long before (up by 0.2 s), it rises all
    the way, rests and is struck from the top (no sooner: the striking finger's times
    stay), rather than wait part-way down with no finger on it; let go only a little
    early (0.47 s), it still rises part-way."""
    notes = [Note(60, 0.0, 0.5, 90, "R", 0, 0), Note(60, 0.5, 1.0, 90, "R", 0, 0)]
    strokes = key_timing(notes)
    assert strokes.rise[0] == C.REPEAT_RISE and strokes.hold_end[0] == pytest.approx(0.5 - C.UNHELD_ALLOWANCE)
    cut = release_by(strokes, np.array([0]), np.array([0.2]))
    assert cut.rise[0] == 1.0 and cut.up[0] == pytest.approx(0.2) and cut.hold_end[0] < 0.2 - C.MIN_RISE_TIME
    assert strike_from(cut)[1] == 0.0 and cut.strike[1] == strokes.strike[1]  # from the top, as soon
    little = release_by(strokes, np.array([0]), np.array([0.47]))
    assert little.rise[0] == C.REPEAT_RISE and little.up[0] == pytest.approx(0.47)
    assert little.strike[1] == strokes.strike[1]


def test_a_key_starts_down_no_sooner_than_its_finger_is_there_and_no_faster_than_min_strike_time():
    notes = [Note(60, 0.2, 0.5, 90, "R", 0, 0), Note(62, 1.0, 1.3, 90, "R", 0, 0)]
    strokes = key_timing(notes)
    travel = float(strokes.onset[0] - strokes.strike[0])
    later = strike_by(strokes, np.array([0]), np.array([0.2 - 2 * travel / 3]))
    assert later.strike[0] == pytest.approx(0.2 - 2 * travel / 3) and later.onset[0] == strokes.onset[0]
    # never in less than MIN_STRIKE_TIME, never sooner than it was; the other key as it was
    floor = strike_by(strokes, np.array([0]), np.array([0.2]))
    assert floor.strike[0] == pytest.approx(0.2 - C.MIN_STRIKE_TIME)
    assert strike_by(strokes, np.array([0]), np.array([0.0])).strike[0] == strokes.strike[0]
    assert floor.strike[1] == strokes.strike[1]


def test_where_the_wrist_is_still_arriving_the_key_starts_down_once_the_finger_reaches_it(monkeypatch):
    """A legato arpeggio up and down at 10 notes/s: the wrist, waiting for the key held
    into each crossing's onset, arrives late and fast, so at the strike's usual start the
    crossing finger's key is out of its reach. The key starts down once the finger
    reaches it (STRIKE_REACH_TOL), faster, never in less than MIN_STRIKE_TIME."""
    from piano_anim.motion import build as motion_build

    plan = posed(performance_from(_run(10.0, [60, 64, 67, 72, 76, 79, 84, 79, 76, 72, 67, 64, 60])))

    def out_at_strike(motion):
        out = []
        for kp in plan.hands["R"].optimised:
            for note, finger in zip(kp.notes, kp.fingers):
                key = motion.keys[note.pitch]
                i = int(np.searchsorted(key.times, note.start - 1e-9))
                strike = key.times[i - 1 - len(C.STRIKE_EASE_AT)]
                t = np.linspace(strike, note.start, 5)
                if not reaches(motion, finger, np.array(kp.fingertips[finger - 1]), t, C.STRIKE_REACH_TOL).all():
                    out.append((note.pitch, note.start, note.start - strike))
        return out

    motion = build_motion(plan, fps=30.0)
    late = out_at_strike(motion)
    assert all(travel == pytest.approx(C.MIN_STRIKE_TIME) for _, _, travel in late)
    assert not strokes_off(motion, plan)
    monkeypatch.setattr(motion_build, "strike_limits", lambda *a: (np.zeros(0, int), np.zeros(0)))
    assert len(out_at_strike(build_motion(plan, fps=30.0))) > len(late)


def test_free_fingertip_keys_blender_would_merge_into_a_neighbour_are_dropped():
    """Blender's FCurve.update merges keys less than 0.01 frame apart (the first's time,
    the last's value): a free key 0.3 ms after the top of a ride would lift the pad off
    its key as the key reaches its top, one 0.3 ms before an approach would take the
    approach's place. Those go; the stroke's own keys stay, however close."""
    from piano_anim.motion.fingertips import CONTACT, HOVER, _apart_in_frames

    gap = 0.0003  # under 0.01 frame at 30 fps (0.33 ms)
    t = np.array([0.0, 0.1, 0.1 + gap, 0.3, 0.4 - gap, 0.4, 0.45, 0.45 + gap, 0.6])
    kind = np.array([HOVER, CONTACT, HOVER, HOVER, HOVER, HOVER, CONTACT, CONTACT, HOVER])
    pos = np.arange(len(t) * 3, dtype=float).reshape(-1, 3)
    kept_t, kept_pos, kept_kind = _apart_in_frames(t, pos, kind, 30.0)
    # the free key after the ride's top and the one before the approach (at 0.4 s) go
    assert kept_t.tolist() == [0.0, 0.1, 0.3, 0.4, 0.45, 0.45 + gap, 0.6]
    assert (kept_pos == pos[[0, 1, 3, 5, 6, 7, 8]]).all() and len(kept_kind) == len(kept_t)
    # at 240 fps 0.3 ms is 0.07 frame: nothing to merge
    assert len(_apart_in_frames(t, pos, kind, 240.0)[0]) == len(t)
