"""Repeated chords keep their fingering, a repeated note keeps its finger (C_keep in the
edge cost, constants.KEEP_FINGER_COST), unless the hand has time to change after a longer
note or a rest."""

import numpy as np
import pytest
from midi_builder import notes as midi_notes
from midi_builder import track, write

from piano_anim.assets.finger_spans import finger_spans
from piano_anim.fingering.constants import KEEP_FINGER_COST
from piano_anim.fingering.evaluate import chords_of, playability, repeated_refingered
from piano_anim.fingering.planner import plan_fingering
from piano_anim.fingering.solver import path_cost, solve_dijkstra, solve_dp
from piano_anim.fingering.trellis import build_trellis, transition_costs
from piano_anim.score import ImportOptions, load_performance
from piano_anim.score.model import Note

TICKS = 480  # per beat, 120 bpm: 0.5 s


def note(pitch, start, end, hand="R"):
    return Note(pitch, start, end, 80, hand, 0, 0)


def line(events, hand="R", step=0.25):
    """Notes of one hand from events (one pitch or a tuple of pitches each), evenly."""
    out = []
    for i, event in enumerate(events):
        for p in event if isinstance(event, tuple) else (event,):
            out.append(note(p, i * step, i * step + 0.9 * step, hand))
    return out


def fingers_of(plan, hand, pitches):
    """Fingers of every chord event of ``hand`` on exactly these pitches, in time order."""
    return [fc.fingers for fc in plan.hands[hand].chords if fc.chord.pitches == tuple(sorted(pitches))]


# Repeated chords amid what could tempt the hand to change fingers: a melody note before
# them that needs the thumb, a leap or a run after them. Pitches, per hand.
K545_CHORD = (54, 60, 63)  # F#3 C4 D#4, K545 first movement, left hand (bar 58)
PATTERNS = {
    "R": [
        # test_chords.mid: A4 then C5 E5 G5 three times, twice, then up to D5 F5 A5.
        ([69] + [(72, 76, 79)] * 3) * 2 + [74, (77, 81), (77, 81), 72, 74, 76, 77],
        # Four-note chord, then a scale down from below it.
        [(60, 64, 67, 72)] * 4 + [59, 57, 55, 53, 52, 50, 48],
        # Four-note chord on black keys, then a run up from its top.
        [(61, 66, 70, 73)] * 4 + [75, 77, 78, 80, 82, 83],
        # Three-note chord after a leap, then a leap down.
        [55, (67, 71, 74)] * 1 + [(67, 71, 74)] * 3 + [50, 52, 54, 55],
    ],
    "L": [
        # K545: F4 A4 twice, then F#3 C4 D#4 five times, then down to G3.
        [(65, 69)] * 2 + [K545_CHORD] * 5 + [(55, 59, 62), 55, 57, 59, 60],
        # Four-note chord, then a scale up from above it.
        [(36, 40, 43, 48)] * 4 + [50, 52, 53, 55, 57, 59],
        # Three-note chord after a melody note for the thumb, then a run down.
        [60, (48, 52, 55), (48, 52, 55), (48, 52, 55), 47, 45, 43, 41, 40],
        # Four-note chord on black keys, between leaps.
        [30, (42, 46, 49, 54), (42, 46, 49, 54), (42, 46, 49, 54), (42, 46, 49, 54), 66, 61],
    ],
}


def _midi(path, patterns):
    """Both hands' patterns in one file, one named track per hand, one after another."""
    tracks = []
    for hand, name in (("R", "Right"), ("L", "Left")):
        spec, tick = [], 0
        for events in patterns[hand]:
            for event in events:
                for p in event if isinstance(event, tuple) else (event,):
                    spec.append((p, tick, tick + TICKS // 2 - 20))
                tick += TICKS // 2
            tick += 4 * TICKS  # a bar's rest between patterns
        tracks.append(track(midi_notes(spec), name=name))
    return write(path, tracks)


def test_identical_repeated_chords_keep_their_fingering_in_both_hands(tmp_path):
    performance = load_performance(_midi(tmp_path / "repeats.mid", PATTERNS), ImportOptions())
    plan = plan_fingering(performance.chords)
    assert not plan.reassigned and playability(plan, performance.notes).problems == 0
    for hand, patterns in PATTERNS.items():
        for events in patterns:
            for chord in {e for e in events if isinstance(e, tuple) and events.count(e) >= 3}:
                assert len(fingers_of(plan, hand, chord)) == events.count(chord)
        # Every run of the same chord struck again and again has one fingering. (A chord
        # that comes back after other notes may change: what follows it differs.)
        chords = plan.hands[hand].chords
        for a, b in zip(chords, chords[1:]):
            if a.chord.pitches == b.chord.pitches:
                assert a.fingers == b.fingers, (hand, a.chord.pitches, a.chord.start)
    assert not repeated_refingered(plan)
    counters = playability(plan, performance.notes)
    assert counters.repeated_chords_refingered == counters.repeated_notes_refingered == 0


@pytest.mark.parametrize("size", ["S", "M", "L"])
def test_k545_repeated_left_hand_chord_keeps_its_fingering(shared_data, size):
    path = shared_data / "midi" / "pianoplayer" / "mozart_sonfacile.mid"
    performance = load_performance(path, ImportOptions())
    plan = plan_fingering(performance.chords, size)
    got = fingers_of(plan, "L", K545_CHORD)
    assert len(got) >= 5 and len(set(got)) == 1, got


def test_repeated_note_in_a_melody_keeps_its_finger():
    # Melodies within five keys, where nothing forces a change of fingers (Mary had a
    # little lamb, Ode to joy, a leap to a repeated note then steps down): every
    # repeated key keeps its finger.
    for pitches in (
        [64, 62, 60, 62, 64, 64, 64, 62, 62, 62, 64, 67, 67, 64, 62, 60, 62, 64, 64, 64, 64, 62, 62, 64, 62, 60],
        [64, 64, 65, 67, 67, 65, 64, 62, 60, 60, 62, 64, 64, 62, 62, 64, 64, 65, 67, 67, 65, 64, 62, 60, 60],
        [60, 67, 67, 67, 65, 64, 64, 62, 62, 60],
        # Scarborough Fair (BoosterMusic): D5 C5 A4 A4 G4 F4 E4 C4, 5 4 3 3 2 1 ...,
        # not 5 4 2 5 4 3 2 1, which changes fingers on A4 to save a shift later.
        [74, 72, 69, 69, 67, 65, 64, 60],
    ):
        for hand, shift in (("R", 0), ("L", -24)):
            plan = plan_fingering(chords_of(line([p + shift for p in pitches], hand)))
            chords = plan.hands[hand].chords
            assert len(chords) == len(pitches)
            for a, b in zip(chords, chords[1:]):
                if a.chord.pitches == b.chord.pitches:
                    assert a.fingers == b.fingers, (hand, pitches, [fc.fingers for fc in chords])


def test_changing_fingers_on_a_struck_key_costs_c_keep_even_after_a_rest():
    spans = finger_spans()
    chord = (60, 64, 67)
    # C E G twice in an even flow, then again after a note four times as long.
    notes = line([chord, chord, chord], step=0.25)
    notes += [note(p, 1.5, 1.7) for p in chord]
    trellis = build_trellis(chords_of(notes)["R"], "R", spans)
    choices = [tuple(f[:3]) for f in trellis.fingers[0]]
    same, other = choices.index((1, 3, 5)), choices.index((1, 2, 5))
    # Only the finger on E changes, from 3 to 2; finger 2 was idle (no reuse), so the
    # difference is C_keep and the travel of the idle fingers.
    even = trellis.edge[0, same, other] - trellis.edge[0, same, same]
    assert even >= KEEP_FINGER_COST
    # After the longer note the idle fingers' travel is eased (0.25 s / 1 s of it), C_keep
    # is not: a key struck again keeps its finger (Greensleeves' E4 after a long E4).
    after_rest = trellis.edge[2, same, other] - trellis.edge[2, same, same]
    assert KEEP_FINGER_COST <= after_rest < even
    # By component: none if all stay; a chord struck again with another hand shape pays
    # C_keep for each of its keys, however many fingers change.
    state = trellis.state
    parts = transition_costs(
        {k: v[:1] for k, v in state.items()}, {k: v[1:2] for k, v in state.items()}, np.array([0.25]), spans, "R"
    )
    assert parts["keep"][0, same, same] == 0
    assert parts["keep"][0, same, other] == 3 * KEEP_FINGER_COST
    assert parts["keep"][0, same, choices.index((2, 3, 4))] == 3 * KEEP_FINGER_COST


def test_a_key_joining_a_fuller_chord_is_fingered_with_the_chord():
    """G4 A4 (1 2), then A4 D5 F#5 together (Pachelbel's Canon has it): the chord takes
    the thumb on A4, not 2 4 5 (keeping 2 on the struck key, 4 and 5 on a major third at
    the edge of their span); no C_keep where the key joins a fuller chord. A chord
    struck again as it was still keeps its fingers (the tests above)."""
    notes = [note(67, 0.0, 0.3), note(69, 0.3, 0.6)] + [note(p, 0.6, 1.2) for p in (69, 74, 78)]
    chords = plan_fingering(chords_of(notes)).hands["R"].chords
    assert [fc.fingers for fc in chords[:2]] == [(1,), (2,)]
    assert chords[2].fingers[0] == 1, chords[2].fingers
    trellis = build_trellis(chords_of(notes)["R"], "R", finger_spans())
    state = trellis.state
    parts = transition_costs(
        {k: v[1:2] for k, v in state.items()},
        {k: v[2:3] for k, v in state.items()},
        np.array([0.3]),
        finger_spans(),
        "R",
    )
    assert not parts["keep"].any()


def test_both_solvers_agree_with_many_repeats():
    # Random pieces from a few pitches, so that notes and chords repeat often.
    rng = np.random.default_rng(11)
    spans = finger_spans()
    for _ in range(30):
        pool = rng.choice(np.arange(55, 75), size=6, replace=False)
        notes, t = [], 0.0
        for _ in range(int(rng.integers(2, 40))):
            size = rng.choice([1, 1, 2, 3])
            pitches = rng.choice(pool, size=size, replace=False)
            length = rng.choice([0.12, 0.25, 0.6])
            notes += [note(int(p), t, t + length) for p in pitches]
            t += rng.choice([0.12, 0.25, 1.0])
        trellis = build_trellis(chords_of(notes)["R"], "R", spans)
        dp_path, dp_cost = solve_dp(trellis)
        nx_path, nx_cost = solve_dijkstra(trellis)
        assert dp_cost == pytest.approx(nx_cost, rel=1e-9)
        assert path_cost(trellis, nx_path) == pytest.approx(dp_cost, rel=1e-9)


@pytest.mark.parametrize(
    "name",
    [
        "BoosterMusic__05-ScarboroughFair.mid",
        "BoosterMusic__06-Greensleeves.mid",
        "BoosterMusic__07-AmazingGrace.mid",
        "test_octaves.mid",
        "mozart_sonfacile.mid",
    ],
)
def test_repeated_notes_of_real_melodies_keep_their_finger(shared_data, name):
    # Files with repeated notes a planner without C_keep changes fingers on (Greensleeves:
    # E4 3 then 1; Amazing Grace: F4 2 then 1; test_octaves: F4 3 then 2, left hand).
    (path,) = shared_data.glob(f"**/{name}")
    performance = load_performance(path, ImportOptions())
    plan = plan_fingering(performance.chords)
    assert [(r.hand, r.after.chord.start) for r in repeated_refingered(plan)] == []
