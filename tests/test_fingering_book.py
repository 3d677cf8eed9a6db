"""Right-hand arpeggios as Beringer & Dunhill finger them where a line meets a black key:
a run rising from a black key is led in by the index, and an arpeggio's top turn on a
black key keeps the finger the key takes within the run."""

from piano_anim.fingering.evaluate import chords_of, playability
from piano_anim.fingering.planner import plan_fingering
from piano_anim.score.model import Note


def note(pitch, start, end, hand="R"):
    return Note(pitch, start, end, 80, hand, 0, 0)


def arpeggio(pitches, start=0.0):
    """Semiquavers up ``pitches`` and back down, the last note held."""
    line = pitches + pitches[-2::-1]
    notes = [note(p, start + 0.125 * i, start + 0.125 * i + 0.12) for i, p in enumerate(line)]
    notes[-1] = note(line[-1], notes[-1].start, notes[-1].start + 0.5)
    return notes


def right_hand(notes):
    plan = plan_fingering(chords_of(notes))
    assert playability(plan, notes).problems == 0
    return [fc.fingers[0] for fc in plan.hands["R"].chords]


def test_a_run_rising_from_a_black_key_begins_with_the_index():
    """C minor in root position, then from E-flat (first inversion), two octaves each: the
    second begins E-flat 2 G 1, though E-flat takes 3 within it (E-flat G C: 3 1 2)."""
    root = arpeggio([60, 63, 67, 72, 75, 79, 84])
    first = arpeggio([63, 67, 72, 75, 79, 84, 87], start=root[-1].end + 0.1)
    fingers = right_hand(root + first)
    second = fingers[len(root) :]
    assert second[:2] == [2, 1]
    assert second[3] == 3  # E-flat 5 within the run


def test_two_black_keys_lead_in_with_the_index_and_the_fingers_their_spans_give():
    """D-flat major from A-flat (A-flat D-flat F), after the root position: A-flat 2
    D-flat 4 F 1, the thumb on the first white key (the book's 2 4 1, not 2 3 1)."""
    root = arpeggio([61, 65, 68, 73, 77, 80, 85])
    second = arpeggio([68, 73, 77, 80, 85, 89, 92], start=root[-1].end + 0.1)
    fingers = right_hand(root + second)
    assert fingers[len(root) : len(root) + 3] == [2, 4, 1]


def test_an_arpeggios_top_turn_on_a_black_key_keeps_the_runs_finger():
    """The dominant seventh of D from G (G A C-sharp E), two octaves: C-sharp takes 4 in
    every octave, the top C-sharp too (not the little finger on the black key)."""
    pitches = [67, 69, 73, 76, 79, 81, 85]  # G4 A4 C#5 E5 G5 A5 C#6
    fingers = right_hand(arpeggio(pitches))
    assert fingers[2] == 4  # C#5 within the run
    assert fingers[6] == 4  # C#6 at the top


def test_a_top_turn_on_a_white_key_still_takes_the_little_finger():
    """C major, two octaves: the top C with the little finger, though C takes the thumb
    within the run."""
    fingers = right_hand(arpeggio([60, 64, 67, 72, 76, 79, 84]))
    assert fingers[6] == 5
    assert fingers[3] == 1


def test_a_left_hand_arpeggio_begins_and_ends_on_a_black_key_with_the_runs_finger():
    """B-flat major, left hand, two octaves up from B-flat 2 and back: B-flat takes 3
    within the run (B-flat 3 D 2 F 1), and so at the bottom where the line begins and
    ends (not the ring finger)."""
    line = [46, 50, 53, 58, 62, 65, 70]  # B-flat 2 to B-flat 4
    notes = [note(n.pitch, n.start, n.end, "L") for n in arpeggio(line)]
    plan = plan_fingering(chords_of(notes))
    assert playability(plan, notes).problems == 0
    fingers = [fc.fingers[0] for fc in plan.hands["L"].chords]
    assert fingers[3] == fingers[9] == 3  # B-flat 3, up and down
    assert fingers[0] == fingers[-1] == 3


def test_a_right_hand_arpeggio_enters_and_leaves_its_black_keys_with_the_index():
    """The dominant seventh of B from F-sharp (F-sharp A-sharp C-sharp E), two octaves up
    and back: in with 2 3 4 and the thumb on E, out the same way back, 4 3 2, the index
    on the last F-sharp (not the thumb on the black key)."""
    fingers = right_hand(arpeggio([66, 70, 73, 76, 78, 82, 85, 88, 90]))
    assert fingers[:4] == [2, 3, 4, 1]
    assert fingers[-4:] == [1, 4, 3, 2]


def test_a_left_hand_arpeggio_turns_on_a_black_key_with_the_index():
    """The dominant seventh of B from E, left hand, two octaves up and back: at the top the
    index takes C-sharp 6, the fingers crossing over the thumb on E5 before it (E5 1 F-sharp
    4 A-sharp 3 C-sharp 2), not the thumb on the black key."""
    line = [64, 66, 70, 73, 76, 78, 82, 85]  # E4 F#4 A#4 C#5 E5 F#5 A#5 C#6
    notes = [note(n.pitch, n.start, n.end, "L") for n in arpeggio(line)]
    plan = plan_fingering(chords_of(notes))
    assert playability(plan, notes).problems == 0
    fingers = [fc.fingers[0] for fc in plan.hands["L"].chords]
    assert fingers[4:9] == [1, 4, 3, 2, 3]


def test_between_the_thumb_and_the_index_at_a_left_hand_top_the_interval_decides():
    """The dominant seventh of B from A-sharp, left hand, two octaves up and back (the
    book's second line): the index on the top A-sharp 5, and F-sharp 5 between it and the
    thumb on E5 takes the middle finger both ways, a third from the index (E 1 F-sharp 3
    A-sharp 2 F-sharp 3 E 1), though F-sharp 4 takes the ring finger within the run; a
    fourth from the index takes the ring finger (A-flat major from C: C 1 E-flat 4
    A-flat 2)."""
    b7 = [58, 61, 64, 66, 70, 73, 76, 78, 82]  # A#3 C#4 E4 F#4 A#4 C#5 E5 F#5 A#5
    a_flat = [48, 51, 56, 60, 63, 68]  # C3 E-flat 3 A-flat 3 C4 E-flat 4 A-flat 4
    for line, top, within in ((b7, [1, 3, 2, 3, 1], 4), (a_flat, [1, 4, 2, 4, 1], 1)):
        notes = [note(n.pitch, n.start, n.end, "L") for n in arpeggio(line)]
        plan = plan_fingering(chords_of(notes))
        assert playability(plan, notes).problems == 0
        fingers = [fc.fingers[0] for fc in plan.hands["L"].chords]
        peak = len(line) - 1
        assert fingers[peak - 2 : peak + 3] == top, (line, fingers)
        assert fingers[3] == within  # F-sharp 4 (C4) within the run


def test_the_black_key_lead_in_marks_the_notes_before_and_after_the_thumbs_white_keys():
    """The rule itself (runs._black_lead_in), where the costs around it would often give
    the same fingers anyway (the D-flat and B7 tests above pass on those alone): D-flat from
    A-flat, up and back, the first plan's thumb on the F's. In: A-flat with the index (2),
    D-flat by its span (-1); out the same way back; the left hand, a run not reached by a
    leap, or no thumb on the white key: nothing."""
    import numpy as np

    from piano_anim.fingering.runs import _black_lead_in

    pitches = np.array([68, 73, 77, 80, 85, 89, 92, 89, 85, 80, 77, 73, 68])
    thumb = np.isin(pitches, (77, 89))
    far = np.zeros(len(pitches), bool)
    far[0] = far[-1] = True
    begin, count = np.array([0]), np.array([len(pitches)])
    lead = _black_lead_in("R", begin, count, pitches, far, far, thumb)
    assert lead.tolist() == [2, -1] + [0] * 9 + [-1, 2]
    assert not _black_lead_in("L", begin, count, pitches, far, far, thumb).any()
    assert not _black_lead_in("R", begin, count, pitches, ~far, ~far, thumb).any()
    assert not _black_lead_in("R", begin, count, pitches, far, far, np.zeros_like(thumb)).any()
