"""Fingering as a teacher writes it: root-position triads in every key, and the Beringer &
Dunhill book piece by piece (tuned on part of the book, checked on the rest)."""

from pathlib import Path

import pytest

from piano_anim.fingering.evaluate import (
    beringer_pieces,
    chords_of,
    corpus_match_rates,
    held_out,
    piece_match,
    playability,
)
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


# Pieces of the book below 100 % and the notes each hand misses (bench_fingering.py lists
# them). scales_b_major, left hand: the file's second and third sections give the
# textbook fingers two notes early (B2 2 C#3 1 D#3 4 ... is 4 3 2 1 4 3 2 1 shifted by
# two), which no fingering of the notes matches.
MISSES = {
    ("arpeggios_common_b_major", "L"): 4,
    ("arpeggios_common_b_minor", "R"): 3,
    ("arpeggios_common_bflat_major", "L"): 4,
    ("arpeggios_common_bflat_minor", "R"): 2,
    ("arpeggios_common_c_minor", "R"): 2,
    ("arpeggios_common_f_minor", "R"): 2,
    ("arpeggios_common_fsharp_minor", "L"): 2,
    ("arpeggios_common_g_minor", "R"): 2,
    ("arpeggios_dim7_aflat", "R"): 2,
    ("arpeggios_dim7_b", "R"): 1,
    ("arpeggios_dim7_bflat", "R"): 1,
    ("arpeggios_dim7_dflat", "R"): 1,
    ("arpeggios_dim7_e", "R"): 2,
    ("arpeggios_dim7_e", "L"): 1,
    ("arpeggios_dim7_f", "R"): 1,
    ("arpeggios_dim7_fsharp", "R"): 1,
    ("arpeggios_dim7_fsharp", "L"): 2,
    ("arpeggios_dim7_g", "R"): 1,
    ("arpeggios_dim7_g", "L"): 1,
    ("arpeggios_dom7_a", "R"): 1,
    ("arpeggios_dom7_aflat", "R"): 4,
    ("arpeggios_dom7_b", "R"): 2,
    ("arpeggios_dom7_b", "L"): 6,
    ("arpeggios_dom7_c", "L"): 1,
    ("arpeggios_dom7_d", "R"): 1,
    ("arpeggios_dom7_d", "L"): 1,
    ("arpeggios_dom7_dflat", "R"): 4,
    ("arpeggios_dom7_e", "R"): 2,
    ("arpeggios_dom7_eflat", "L"): 2,
    ("arpeggios_dom7_fsharp", "L"): 2,
    ("arpeggios_dom7_g", "R"): 1,
    ("broken_chords_b_minor", "R"): 1,
    ("scales_a_major", "L"): 1,
    ("scales_b_major", "L"): 58,
    ("scales_eflat_major", "R"): 2,
    ("scales_fsharp_major", "R"): 3,
}
PIECES = sorted(beringer_pieces(BERINGER)) if BERINGER.is_dir() else []


@pytest.mark.parametrize("piece", PIECES)
def test_beringer_piece(shared_data, piece):
    """Every piece of the book at 100 % in both hands but the misses above (no more)."""
    paths = beringer_pieces(shared_data / "beringer" / "fingering")[piece]
    for hand, (hits, total) in piece_match(paths).items():
        assert total > 0
        assert total - hits <= MISSES.get((piece, hand), 0), (piece, hand, hits, total)


def test_the_tuning_holds_on_the_keys_held_out(shared_data):
    """33 of the 84 pieces (the keys evaluate.HELD_OUT_ROOTS) were kept out of the tuning;
    they match as well as the rest (99.2 % against 98.1 %)."""
    folder = shared_data / "beringer" / "fingering"
    pieces = beringer_pieces(folder)
    held = {p for p in pieces if held_out(p)}
    assert len(held) == 33
    rates = corpus_match_rates(folder, pieces=held)
    hits, total = (sum(x) for x in zip(*rates.values()))
    assert total > 3000 and hits / total >= 0.99
    for category in ("scales", "arpeggios", "broken_chords"):
        for hand in ("R", "L"):
            assert rates[category, hand][0] / rates[category, hand][1] >= 0.985, (category, hand)
