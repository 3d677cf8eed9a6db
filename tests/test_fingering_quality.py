"""Fingering as a teacher writes it: root-position triads in every key, and the Beringer &
Dunhill book piece by piece (tuned on part of the book, checked on the rest)."""

from pathlib import Path

import pytest

from piano_anim.fingering.evaluate import (
    KNOWN_DEFECTS,
    beringer_pieces,
    chords_of,
    corpus_match_rates,
    defects_of,
    held_out,
    piece_match,
    playability,
)
from piano_anim.fingering.pig import read_pig
from piano_anim.fingering.planner import plan_fingering, plan_performance
from piano_anim.score import ImportOptions, load_performance
from piano_anim.score.model import Note

DEMO = Path(__file__).resolve().parent.parent / "assets" / "demo.mid"
BERINGER = Path(__file__).resolve().parent.parent.parent / "shared" / "data" / "beringer" / "fingering"
ROOT_POSITION = {"R": (1, 3, 5), "L": (5, 3, 1)}  # for the notes low to high


def note(pitch, start, end, hand):
    return Note(pitch, start, end, 80, hand, 0, 0)


def triad(root, third):
    return (root, root + third, root + 7)


KEYS = [(root, third) for root in range(12) for third in (4, 3)]  # every major and minor triad
KEY_IDS = [
    f"{['C', 'Db', 'D', 'Eb', 'E', 'F', 'F#', 'G', 'Ab', 'A', 'Bb', 'B'][r]}{'m' if t == 3 else ''}" for r, t in KEYS
]


@pytest.mark.parametrize("hand", ["R", "L"])
@pytest.mark.parametrize(("root", "third"), KEYS, ids=KEY_IDS)
def test_root_position_triads_as_a_teacher_writes_them(root, third, hand):
    pitches = triad((60 if hand == "R" else 48) + root, third)
    block = [note(p, 0.0, 1.0, hand) for p in pitches]
    assert plan_fingering(chords_of(block)).hands[hand].chords[0].fingers == ROOT_POSITION[hand]
    broken = [note(p, 0.3 * i, 0.3 * i + 0.28, hand) for i, p in enumerate(pitches)]
    fingers = tuple(fc.fingers[0] for fc in plan_fingering(chords_of(broken)).hands[hand].chords)
    assert fingers == ROOT_POSITION[hand]
    # I IV V I, block chords a second apart: every one in root position, 1-3-5 / 5-3-1.
    notes = [note(p + shift, float(k), k + 0.95, hand) for k, shift in enumerate((0, 5, 7, 0)) for p in pitches]
    plan = plan_fingering(chords_of(notes))
    assert [fc.fingers for fc in plan.hands[hand].chords] == [ROOT_POSITION[hand]] * 4
    assert playability(plan, notes).problems == 0


def test_the_demo_left_hand_plays_its_triads_5_3_1():
    performance = load_performance(DEMO, ImportOptions())
    plan = plan_performance(performance)
    triads = [fc for fc in plan.hands["L"].chords if len(fc.chord.notes) == 3]
    assert len(triads) >= 6
    assert all(fc.fingers == (5, 3, 1) for fc in triads)  # the notes low to high: 5 on the root


def arpeggio(pitches, hand):
    """An arpeggio up ``pitches`` and back down, semiquavers, its last note held."""
    notes = [note(p, 0.125 * i, 0.125 * i + 0.12, hand) for i, p in enumerate(pitches + pitches[-2::-1])]
    notes[-1] = note(notes[-1].pitch, notes[-1].start, notes[-1].start + 0.5, hand)
    return notes


def fingers_of(notes, hand):
    return [fc.fingers[0] for fc in plan_fingering(chords_of(notes)).hands[hand].chords]


def test_the_thumb_passes_under_the_middle_finger_after_a_fourth():
    """B D F# B as its broken chord, 1 2 3 (5): the thumb passes under the middle finger
    to the B a fourth above F#, in every octave; the left hand's B-flat D F the same way
    (3 2 1, B-flat a fourth below F), not with the ring finger."""
    notes = arpeggio([66, 71, 74, 78, 83, 86, 90], "R")  # F#4 B4 D5 F#5 B5 D6 F#6
    right = fingers_of(notes, "R")
    assert right[3] == right[9] == 3  # F#5 up and down, between D5 (2) and B5 (1)
    assert playability(plan_fingering(chords_of(notes)), notes).problems == 0
    left = fingers_of(arpeggio([46, 50, 53, 58, 62, 65, 70], "L"), "L")  # B-flat 2 to B-flat 4
    assert left[3] == left[9] == 3  # B-flat 3, over the thumb on F3 and back


def test_a_right_hand_line_ends_on_a_black_key_with_the_index():
    """C minor from E-flat (E-flat G C, two octaves) ends ... C 2 G 1 E-flat 2, the index
    crossing over the thumb onto the black key, as a line on a black key begins; G minor
    from B-flat the same."""
    for pitches in ([63, 67, 72, 75, 79, 84, 87], [58, 62, 67, 70, 74, 79, 82]):
        fingers = fingers_of(arpeggio(pitches, "R"), "R")
        assert fingers[-2:] == [1, 2], pitches
        assert fingers[3] == 3  # the pattern's E-flat (B-flat) within the line stays 3


# Pieces of the book below 100 % and the notes each hand misses (bench_fingering.py lists
# them), counting every note, then without the notes of the data's known defects
# (evaluate.KNOWN_DEFECTS: scales_b_major's left hand, whose second and third sections
# give the textbook fingers two notes early; six single notes, each the only step of its
# kind in the book; two pieces that are copies of others).
MISSES = {
    ("arpeggios_common_fsharp_minor", "L"): 2,
    ("arpeggios_dim7_aflat", "R"): 1,
    ("arpeggios_dom7_c", "L"): 1,
    ("arpeggios_dom7_d", "L"): 1,
    ("broken_chords_b_minor", "R"): 1,
    ("scales_a_major", "L"): 1,
    ("scales_b_major", "L"): 58,
    ("scales_fsharp_major", "R"): 1,
}
MISSES_BUT_DEFECTS = {
    ("arpeggios_common_fsharp_minor", "L"): 2,
}
PIECES = sorted(beringer_pieces(BERINGER)) if BERINGER.is_dir() else []


@pytest.mark.parametrize("piece", PIECES)
def test_beringer_piece(shared_data, piece):
    """Every piece of the book at 100 % in both hands but the misses above, exactly (a
    miss fixed comes off the lists)."""
    paths = beringer_pieces(shared_data / "beringer" / "fingering")[piece]
    for hand, (hits, total) in piece_match(paths).items():
        assert total > 0
        assert total - hits == MISSES.get((piece, hand), 0), (piece, hand, hits, total)
    for hand, (hits, total) in piece_match(paths, defects=defects_of(piece)).items():
        assert total - hits == MISSES_BUT_DEFECTS.get((piece, hand), 0), (piece, hand, hits, total)


def test_the_b_major_scales_left_hand_is_fingered_two_degrees_off(shared_data):
    """The known defect of scales_b_major, in both alternatives: the left hand's first
    section has the textbook fingering (B 4 C# 3 D# 2 E 1 F# 4 G# 3 A# 2); in the second
    every note has the finger the textbook gives the degree two above it (B 2 C# 1 D# 4,
    the fingers two notes early), in the third the degree two below (D# 4 E 3 F# 2 G# 1:
    section 1's fingers laid on notes that begin two degrees higher): the thumb on C#, G#
    and D#. KNOWN_DEFECTS names exactly the notes of the second and third sections."""
    (defect,) = defects_of("scales_b_major")
    degrees = [11, 1, 3, 4, 6, 8, 10]  # B major's pitch classes
    textbook = dict(zip(degrees, [1, 3, 2, 1, 4, 3, 2]))  # B 4 where a line starts or ends
    for path in beringer_pieces(shared_data / "beringer" / "fingering")["scales_b_major"]:
        left = sorted((p for p in read_pig(path) if p.note.hand == "L"), key=lambda p: p.note.start)
        breaks = [i + 1 for i, (a, b) in enumerate(zip(left, left[1:])) if b.note.start - a.note.start > 0.3]
        sections = [left[a:b] for a, b in zip([0, *breaks], [*breaks, len(left)])]
        assert len(sections) == 3
        assert not any(defect.covers(p) for p in sections[0])
        assert all(defect.covers(p) for p in sections[1] + sections[2])
        for section, shift, ends in zip(sections, (0, 2, -2), (4, 2, 4)):
            assert section[0].finger == section[-1].finger == ends
            for p in section[1:-1]:
                degree = degrees.index(p.note.pitch % 12)
                assert p.finger == textbook[degrees[(degree + shift) % 7]], (path.name, p)


def test_every_known_defect_names_notes_of_the_book(shared_data):
    pieces = beringer_pieces(shared_data / "beringer" / "fingering")
    for defect in KNOWN_DEFECTS:
        notes = [p for path in pieces[defect.piece] for p in read_pig(path) if defect.covers(p)]
        assert notes and {p.note.hand for p in notes} == set(defect.hands), defect.piece


def test_the_tuning_holds_on_the_keys_held_out(shared_data):
    """33 of the 84 pieces (the keys evaluate.HELD_OUT_ROOTS) were kept out of the tuning;
    they match as well as the rest (99.9 % against 98.8 %; 99.9 % against 99.98 % without
    the data's known defects)."""
    folder = shared_data / "beringer" / "fingering"
    pieces = beringer_pieces(folder)
    held = {p for p in pieces if held_out(p)}
    assert len(held) == 33
    rates = corpus_match_rates(folder, pieces=held)
    hits, total = (sum(x) for x in zip(*rates.values()))
    assert total > 3000 and hits / total >= 0.995
    for category in ("scales", "arpeggios", "broken_chords"):
        for hand in ("R", "L"):
            assert rates[category, hand][0] / rates[category, hand][1] >= 0.985, (category, hand)
