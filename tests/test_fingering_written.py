"""Written fingerings (score.model.Note.finger) as constraints of the trellis
(fingering.written): honoured where playable, the passage fingered around them, the
impossible ones dropped with a notice."""

import signal
from dataclasses import replace

import pytest

from piano_anim.fingering.evaluate import chords_of, playability
from piano_anim.fingering.planner import plan_fingering
from piano_anim.fingering.written import KIND
from piano_anim.score.model import Note

C_MAJOR = [60, 62, 64, 65, 67, 69, 71, 72, 74, 76, 77, 79, 81, 83, 84]


def note(pitch, start, end=None, hand="R", finger=0):
    return Note(pitch, start, start + 0.2 if end is None else end, 80, hand, 0, 0, finger)


def melody(pitches, hand="R", step=0.2, fingers=None):
    fingers = fingers or {}
    return [note(p, i * step, i * step + step * 0.9, hand, fingers.get(i, 0)) for i, p in enumerate(pitches)]


def fingers_of(plan, hand="R"):
    return [f for fc in plan.hands[hand].chords for f in fc.fingers]


def test_a_fixed_finger_in_a_scale_is_played_and_its_neighbours_follow():
    free = fingers_of(plan_fingering(chords_of(melody(C_MAJOR))))
    assert free[:8] == [1, 2, 3, 1, 2, 3, 4, 1]  # the textbook scale
    # G4 (index 4) with the thumb instead of 2: the thumb passes under at G, not at F.
    notes = melody(C_MAJOR, fingers={4: 1})
    plan = plan_fingering(chords_of(notes))
    fixed = fingers_of(plan)
    assert fixed[4] == 1
    assert fixed != free
    # Consistent around it: F4 before it is not the thumb as well, A4 after is the index,
    # and the line stays in order (a finger passage, no jump, no finger twice in a row).
    assert fixed[3] != 1 and fixed[5] == 2
    assert all(a != b for a, b in zip(fixed, fixed[1:]))
    assert playability(plan, notes).problems == 0
    assert plan.notices == ()


def test_a_fixed_finger_in_the_left_hand_scale():
    pitches = [p - 24 for p in C_MAJOR[::-1]]  # C4 down to C2
    notes = melody(pitches, hand="L", fingers={2: 4})
    plan = plan_fingering(chords_of(notes))
    fingers = fingers_of(plan, "L")
    assert fingers[2] == 4
    assert fingers[1] != 4 and fingers[3] != 4
    assert playability(plan, notes).problems == 0


def test_fixed_chord_fingers_are_kept():
    # C major triad, right hand: free it is 1 3 5; written 1 2 4 (the editor's choice).
    chord = [note(p, 0.0, 1.0) for p in (60, 64, 67)]
    assert plan_fingering(chords_of(chord)).hands["R"].chords[0].fingers == (1, 3, 5)
    written = [replace(n, finger=f) for n, f in zip(chord, (1, 2, 4))]
    assert plan_fingering(chords_of(written)).hands["R"].chords[0].fingers == (1, 2, 4)
    # Only the middle note written: the others are chosen around it, in order.
    one = [replace(chord[1], finger=2)] + [chord[0], chord[2]]
    fingers = plan_fingering(chords_of(one)).hands["R"].chords[0].fingers
    assert fingers[1] == 2 and fingers[0] == 1 and fingers[2] > 2


def test_two_notes_of_a_chord_on_one_finger_give_a_notice_and_a_playable_plan():
    chord = [note(60, 0.0, 1.0, finger=3), note(64, 0.0, 1.0, finger=3), note(67, 0.0, 1.0)]
    plan = plan_fingering(chords_of(chord))
    fingers = plan.hands["R"].chords[0].fingers
    assert 3 in fingers and len(set(fingers)) == 3 and list(fingers) == sorted(fingers)
    assert [n.kind for n in plan.notices] == [KIND]
    assert "finger 3" in plan.notices[0].message
    assert playability(plan, chord).problems == 0


def test_fingers_out_of_order_or_beyond_reach_are_dropped():
    # The ring finger written below the index in the right hand: one of them is kept.
    chord = [note(60, 0.0, 1.0, finger=4), note(64, 0.0, 1.0, finger=2)]
    plan = plan_fingering(chords_of(chord))
    assert len(plan.notices) == 1 and plan.notices[0].kind == KIND
    assert plan.hands["R"].chords[0].fingers in ((1, 2), (4, 5))
    assert playability(plan, chord).problems == 0
    # Thumb and index on an octave: beyond their reach, the planner fingers it 1-5.
    wide = [note(60, 0.0, 1.0, finger=1), note(72, 0.0, 1.0, finger=2)]
    plan = plan_fingering(chords_of(wide))
    assert plan.hands["R"].chords[0].fingers == (1, 5)
    assert len(plan.notices) == 1


def test_a_fix_the_hand_cannot_reach_in_time_is_dropped():
    # One finger written for two different keys 0.05 s apart: faster than it can move.
    notes = [note(60, 0.0, 0.04, finger=2), note(62, 0.05, 0.3, finger=2)]
    plan = plan_fingering(chords_of(notes))
    assert [n.kind for n in plan.notices] == [KIND]
    assert "D4" in plan.notices[0].message
    assert fingers_of(plan)[0] == 2 and fingers_of(plan)[1] != 2
    assert playability(plan, notes).problems == 0


def test_every_note_written_is_played_as_written():
    fingers = {i: f for i, f in enumerate([1, 2, 3, 1, 2, 3, 4, 5])}
    notes = melody(C_MAJOR[:8], fingers=fingers)
    plan = plan_fingering(chords_of(notes))
    assert fingers_of(plan) == [1, 2, 3, 1, 2, 3, 4, 5]
    assert plan.notices == ()


def test_a_move_too_fast_whose_written_fingers_are_dropped_is_planned_and_told():
    # Five-note chords 50 ms apart on other keys: every finger moves faster than it can,
    # whatever the fingers. Two notes of the second are written with finger 3: one is
    # dropped as a chord's conflict, the other as the hand cannot get there in time; the
    # move stays unplayable (the planner once looped here for ever).
    signal.signal(signal.SIGALRM, lambda *_: pytest.fail("the planner did not finish"))
    signal.alarm(60)
    try:
        first = [note(p, 0.0, 0.04) for p in (60, 62, 64, 65, 67)]
        second = [note(p, 0.05, 0.5, finger=3 if p in (70, 72) else 0) for p in (69, 70, 72, 74, 76)]
        plan = plan_fingering(chords_of(first + second))
    finally:
        signal.alarm(0)
    assert [fc.fingers for fc in plan.hands["R"].chords] == [(1, 2, 3, 4, 5)] * 2
    assert [n.kind for n in plan.notices] == [KIND, KIND]
    assert "cannot get there in time" in plan.notices[1].message
    assert "unplayable_span" in plan.hands["R"].chords[1].flags
