"""The performance is played correctly, checked in the evaluated scene (after IK), on
three short shared files: a scale with thumb-under, a broken-chord exercise, a Piano
Booster chord piece. scripts/evaluate_performance.py is the check (and runs it on every
shared file); see its docstring for what is read and the tolerances."""

import copy
from pathlib import Path

import pytest

pytestmark = pytest.mark.blender

FILES = (
    "beringer/midi/scales_c_major.mid",  # two octaves up and down: thumb under, finger over
    "beringer/midi/broken_chords_c_major.mid",
    "midi/pianobooster/BeginnerCourse__02-ChordOfCMajor.mid",
)  # three-note chords, both hands


# the scale is the smoke set's shared piece: every check on it runs on each Blender CI tests
@pytest.fixture(
    scope="module",
    params=[pytest.param(FILES[0], marks=pytest.mark.smoke), *FILES[1:]],
    ids=lambda f: Path(f).stem,
)
def report(request, ev, shared_data):
    path = shared_data / request.param
    if not path.exists():
        pytest.skip(f"{path} not found")
    return ev.evaluate_file(str(path))


def test_every_note_is_played_by_its_finger_on_its_key(report):
    from piano_anim.score import load_performance

    assert report.notes > 30
    assert report.notes == len(load_performance(report.path).notes)  # every imported note is checked
    assert report.correct == report.notes, (report.failures, report.failed_notes)
    # well inside the per-note tolerances (2 mm) that ``correct`` counts with; more height
    # in C major, where the thumb adducts further (passed under to its key, IK leaves it
    # that high)
    assert report.max_offkey_mm <= 0.5 and report.max_height_mm <= 1.5


def test_no_key_goes_down_without_a_note(report):
    assert report.keys_without_note == 0, report.keys_without_note_pitches


def test_keys_seldom_move_with_no_finger_on_them(report):
    # the releasing finger rides its key up; the few samples left are pads IK leaves a
    # little more than TOL_Z off a key as it rises or starts down (docs/tuning-log.md,
    # branch alone17: 12, 8 and 0 samples here, 10 for the broken chords with the late
    # wrist of branch late17; the A major scales went from 660 to 2)
    assert report.keys_moving_alone <= 0.2 * report.notes, report.keys_moving_alone_at


def test_no_fingertip_sinks_into_a_key(report):
    assert report.sink_samples == 0, report.sinks


def test_fingertip_pads_of_a_hand_keep_apart(report):
    # free fingertips keep motion.constants.MIN_MOVING_GAP across x from their
    # neighbours (fingertips._spaced_free_moves). Closest in C major: the left thumb
    # passing under the index, which has let go early (build._reach_releases) and lifts
    # off with the hand.
    assert report.min_tip_distance_mm >= 8.0, report.min_tip_pair


def test_every_joint_stays_within_its_limits(report):
    assert report.limit_samples == 0, report.limit_worst


def test_the_palms_stay_above_the_keys(report):
    # the lowest skin of the palms above the key tops under it; the legato arrivals
    # (motion.build) may lower the wrist by 1 cm
    assert report.min_palm_clearance_mm > 10.0


@pytest.fixture
def animated(ev, shared_data):
    """(load result, piano_performance.json record) of the first file, in a new scene."""
    path = shared_data / FILES[0]
    if not path.exists():
        pytest.skip(f"{path} not found")
    return ev.animate_file(path)


def test_the_check_sees_a_wrong_finger_and_a_missing_key(ev, animated):
    """Negative control: the same scene checked against a plan with every finger moved
    one along fails at (nearly) every note; a key pressed by hand without a note is seen."""
    result, record = animated
    wrong = copy.deepcopy(record)
    for n in wrong["notes"]:
        n["finger"] = n["finger"] % 5 + 1
    bad = ev.evaluate_loaded(result, wrong, grid_step=10)
    assert bad.correct < 0.1 * bad.notes
    assert bad.failures.get("off key", 0) + bad.failures.get("height", 0) > 0.9 * bad.notes
    silent = copy.deepcopy(record)
    silent["notes"] = [n for n in silent["notes"] if n["pitch"] != 60]
    assert ev.evaluate_loaded(result, silent, grid_step=10).keys_without_note > 0


def test_the_check_sees_a_fingertip_sink_into_the_keys(ev, animated):
    """Negative control for the sink check: the right hand lowered by 1 cm (its armature
    object, IK targets and all) pushes its pads into the keys it plays."""
    result, record = animated
    assert ev.evaluate_loaded(result, record, grid_step=10).sink_samples == 0
    arm = result.objects.hands["R"].armature
    z = arm.location.z
    arm.location.z = z - 0.01
    try:
        sunk = ev.evaluate_loaded(result, record, grid_step=10)
    finally:
        arm.location.z = z
    assert sunk.sink_samples > 0 and sunk.max_sink_mm > 5.0, (sunk.sink_samples, sunk.max_sink_mm)
    assert {s[1] for s in sunk.sinks} == {"R"}  # only the lowered hand
    assert ev.evaluate_loaded(result, record, grid_step=10).sink_samples == 0  # restored


def test_the_check_sees_a_palm_in_the_keys(ev, animated):
    """Negative control for the palm check: the right hand lowered by 5 cm (its armature
    object) puts its palm below the key tops, by about as much as it went down."""
    result, record = animated
    before = ev.evaluate_loaded(result, record, grid_step=10).min_palm_clearance_mm
    arm = result.objects.hands["R"].armature
    z = arm.location.z
    arm.location.z = z - 0.05
    try:
        low = ev.evaluate_loaded(result, record, grid_step=10).min_palm_clearance_mm
    finally:
        arm.location.z = z
    assert 10.0 < before < 50.0 and low < 0.0 and low == pytest.approx(before - 50.0, abs=10.0)


def test_the_check_sees_a_joint_beyond_its_limits(ev, animated, monkeypatch):
    """Negative control for the limit check: the sampled rotation of the right index's
    distal joint turned 40 deg further (the rig's own limits, IK and FK, hold it in the
    scene, so the excess is added where the check reads it)."""
    import numpy as np

    result, record = animated
    bone = result.objects.hands["R"].tip_bone(2)
    read = ev._Sampler.hand
    a = np.radians(40.0)
    rx = np.array([[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])

    def bent(sampler, s):
        tips, targets, rots = read(sampler, s)
        j = [c[2] for c in sampler.chain[s]].index(bone) if s == "R" else None
        if j is not None:
            rots = rots.copy()
            rots[:, j] = rots[:, j] @ rx
        return tips, targets, rots

    monkeypatch.setattr(ev._Sampler, "hand", bent)
    over = ev.evaluate_loaded(result, record, grid_step=10)
    assert over.limit_samples > 0 and over.max_limit_excess_deg > 5.0, over.limit_worst
    assert over.limit_worst.startswith(bone)
    monkeypatch.undo()
    assert ev.evaluate_loaded(result, record, grid_step=10).limit_samples == 0


@pytest.fixture(scope="module")
def tenth(ev, tmp_path_factory):
    """The left hand's D2 A2 F#3 (a tenth: beyond the medium hand) under a full right-hand
    chord (120 bpm: 480 ticks a half second): (load result, record)."""
    from midi_builder import notes, track, write

    right = track(notes([(69, 0, 480), (74, 480, 960)] + [(p, 960, 1920) for p in (62, 66, 69, 74)]), "Right")
    left = track(notes([(50, 0, 480), (57, 480, 960)] + [(p, 960, 1920) for p in (38, 45, 54)]), "Left")
    return ev.animate_file(write(tmp_path_factory.mktemp("tenth") / "tenth.mid", [right, left]))


def test_a_tenth_beyond_the_hand_is_rolled_and_every_note_played(ev, tenth):
    """F#3 is struck a little after the others (the fingering rolls the chord), by its
    planned finger on its key, with no key down without a note and no joint beyond its
    limits."""
    from piano_anim.fingering.constants import ROLL_DELAY

    result, record = tenth
    f_sharp = [n for n in record["notes"] if n["pitch"] == 54]
    assert [(n["start_s"], n["end_s"], n["finger"]) for n in f_sharp] == [(1.0 + ROLL_DELAY, 2.0, 1)]
    assert any("F#3 at 1.000 s: rolled" in w.message for w in result.warnings)
    report = ev.evaluate_loaded(result, record)
    assert report.notes == 11 and report.correct == 11, (report.failures, report.failed_notes)
    assert report.keys_without_note == 0 and report.limit_samples == 0


def test_the_rolled_tenth_keeps_its_pads_out_of_the_keys(ev, tenth):
    """No pad in a key on sub-frames either: the left fifth finger on D2 dipped 4.5 mm into
    E2 between frames (1.033-1.067 s) while motion held D2 into the rolled F#3's chord,
    whose pose does not hold it (posing.arrival.last_chord)."""
    report = ev.evaluate_loaded(*tenth)
    assert report.sink_samples == 0, report.sinks


def test_notes_moved_to_the_other_hand_are_played_by_it(ev, tmp_path):
    """Seven notes in the right hand at once, the left hand free: the lowest go to the
    left hand, and the .blend's plan gives them that hand and its finger (it gave them
    the right hand and no finger), played correctly in the evaluated scene."""
    from midi_builder import notes, track, write

    right = track(notes([(p, 0, 960) for p in (55, 59, 62, 65, 67, 71, 74)]), "Right")
    left = track(notes([(36, 1440, 1920)]), "Left")
    result, record = ev.animate_file(write(tmp_path / "seven.mid", [right, left]))
    hands = {n["pitch"]: (n["hand"], n["finger"]) for n in record["notes"] if n["start_s"] == 0.0}
    moved = {p for p, (hand, _) in hands.items() if hand == "L"}
    assert moved and moved <= {55, 59, 62} and all(f > 0 for _, f in hands.values()), hands
    assert any("moved to the L hand" in w.message for w in result.warnings)
    report = ev.evaluate_loaded(result, record)
    assert report.correct == report.notes == 8, (report.failures, report.failed_notes)


def test_black_key_octaves_around_white_keys_are_played_and_held(ev, tmp_path):
    """A-flat, B-flat and C-sharp octave chords in the right hand, B-flat and A-flat ones
    in the left (the Maple Leaf Rag's): the white keys inside are struck between the black
    keys, every pad on its key from strike to release, none inside a key."""
    from midi_builder import notes, track, write

    right = [(68, 72, 75, 80), (70, 74, 77, 82), (73, 76, 85)]
    left = [(46, 53, 58), (44, 51, 56)]
    chords = lambda chords: [(p, 960 * k, 960 * k + 480) for k, c in enumerate(chords) for p in c]  # noqa: E731
    path = write(tmp_path / "octaves.mid", [track(notes(chords(right)), "Right"), track(notes(chords(left)), "Left")])
    report = ev.evaluate_loaded(*ev.animate_file(path))
    assert report.correct == report.notes == 17, (report.failures, report.failed_notes)
    assert report.hold_ok == 17 and report.sink_samples == 0, (report.failed_holds, report.sinks)
