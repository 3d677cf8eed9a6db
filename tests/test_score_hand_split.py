"""The automatic hand split: it recovers the hands of real two-hand pieces (the shared files,
the two-staff scores of benchmarks/data/hand_split) and of hard studies, and keeps every
hand within what one hand can do.

The floors are the figures of benchmarks/hand_split_accuracy.py when they were set, less
about a point (docs/tuning-log.md); the split is deterministic, so a drop below one is a
change of behaviour, not noise.
"""

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "benchmarks"))
from hand_split_accuracy import HELD_OUT_SEEDS, TUNING_SEED, score_pieces, shared_pieces, study_pieces

from piano_anim.score.constants import CHORD_TOLERANCE, MAX_NOTES_PER_HAND, MAX_SPAN
from piano_anim.score.hand_split import split_agreement, split_hands
from piano_anim.score.model import Note

SCORE_FLOORS = {
    "beach_prayer_of_a_tired_child": 0.97,
    "chopin_mazurka06-2": 0.915,
    "cpebach_h186": 0.965,
    "joplin_maple_leaf_rag": 0.97,
    "liliuokalani_aloha_oe": 0.88,
    "schoenberg_opus19_movement2": 0.46,
    "schoenberg_opus19_movement6": 0.83,
    "schubert_Lindenbaum": 0.955,
    "schumann_clara_opus17_movement3": 0.875,
    "schumann_clara_polonaise_op1n1": 0.95,
    "schumann_clara_polonaise_op1n2": 0.97,
    "schumann_clara_polonaise_op1n3": 0.875,
    "schumann_clara_polonaise_op1n4": 0.95,
    "schumann_robert_dichterliebe_no2": 0.795,
    "weber_concertino_clarinet": 0.94,
}
SHARED_FLOORS = {
    "bach_invention4": 0.99,
    "bach_prelude": 0.99,
    "mozart_sonfacile": 0.96,
    "pachelbel_canon": 0.98,
    "test_chords": 1.0,
    "test_scales": 1.0,
}
# The worst of the three seeds. A crossing within one onset group (the left hand above the
# right at once) is beyond the split, which gives the lowest notes of a group to the left.
STUDY_FLOORS = {
    "alberti_over_middle_c": 0.99,
    "same_register": 0.89,
    "hand_crossing": 0.665,
    "left_hand_leaps": 0.99,
    "right_hand_below_middle_c": 1.0,
    "big_chords": 0.95,
    "alternating_hands": 0.77,
    "repeated_chords_alternating": 0.99,
    "left_melody_under_chords": 0.96,
}


def _share(rows):
    return sum(ok for ok, _ in rows) / sum(n for _, n in rows)


@pytest.fixture(scope="module")
def shared(shared_data):
    return [(c, name, notes, split_agreement(notes), len(notes)) for c, name, notes in shared_pieces(shared_data)]


@pytest.fixture(scope="module")
def scores():
    return {name: (notes, split_agreement(notes), len(notes)) for _, name, notes in score_pieces()}


@pytest.fixture(scope="module")
def studies():
    return {
        (seed, name): (notes, split_agreement(notes), len(notes))
        for seed in (TUNING_SEED, *HELD_OUT_SEEDS)
        for _, name, notes in study_pieces(seed)
    }


def test_split_recovers_shared_file_hands(shared):
    by_collection: dict = {}
    for coll, name, _, ok, n in shared:
        by_collection.setdefault(coll.split("/")[0], []).append((ok, n))
        if name in SHARED_FLOORS:
            assert ok / n >= SHARED_FLOORS[name], (name, ok / n)
    assert sum(n for rows in by_collection.values() for _, n in rows) > 19000
    assert _share(by_collection["beringer"]) >= 0.995
    assert _share(by_collection["pianoplayer"]) >= 0.97
    assert _share(by_collection["pianobooster"]) >= 0.945
    assert _share([r for rows in by_collection.values() for r in rows]) >= 0.99


def test_split_recovers_score_staves(scores):
    assert set(scores) == set(SCORE_FLOORS)
    for name, (_, ok, n) in scores.items():
        assert ok / n >= SCORE_FLOORS[name], (name, ok / n)
    assert _share([(ok, n) for _, ok, n in scores.values()]) >= 0.93


def test_real_pieces_reach_the_target(shared, scores):
    """Issue 21's target: at least 97% of the notes of real two-hand pieces (the shared
    files and the corpus scores together) in the pianist's (the staff's) hand."""
    rows = [(ok, n) for *_, ok, n in shared] + [(ok, n) for _, ok, n in scores.values()]
    assert _share(rows) >= 0.97


def test_split_recovers_study_hands(studies):
    assert {name for _, name in studies} == set(STUDY_FLOORS)
    for (seed, name), (_, ok, n) in studies.items():
        assert ok / n >= STUDY_FLOORS[name], (seed, name, ok / n)
    for seed in (TUNING_SEED, *HELD_OUT_SEEDS):
        assert _share([(ok, n) for (s, _), (_, ok, n) in studies.items() if s == seed]) >= 0.92, seed


def beyond_reach(notes, hands, tolerance=CHORD_TOLERANCE):
    """Onset groups after which a hand, with the keys it still holds, spans more than
    MAX_SPAN or holds more than five keys, though another split of that group (its
    lowest notes to the left hand, the rest to the right) keeps both hands within reach."""
    order = sorted(range(len(notes)), key=lambda i: (notes[i].start, notes[i].pitch))
    groups: list[list[int]] = []
    for i in order:
        if not groups or notes[i].start - notes[groups[-1][0]].start > tolerance:
            groups.append([])
        groups[-1].append(i)
    starts = np.array([n.start for n in notes])
    ends = np.array([n.end for n in notes])
    pitches = np.array([n.pitch for n in notes])
    hands = np.asarray(hands)
    bad = []
    for group in groups:
        t = starts[group[0]]
        sounding = (starts < t - tolerance) & (ends > t + 1e-6)
        held = {h: pitches[sounding & (hands == h)].tolist() for h in "LR"}
        group = sorted(group, key=lambda i: notes[i].pitch)
        splits = (["L"] * k + ["R"] * (len(group) - k) for k in range(len(group) + 1))
        if not _within_reach(notes, group, held, [hands[i] for i in group]) and any(
            _within_reach(notes, group, held, split) for split in splits
        ):
            bad.append([notes[i].pitch for i in group])
    return bad


def _within_reach(notes, group, held, split):
    """Whether both hands, holding ``held`` (hand -> pitches), stay within reach when they
    strike the notes of ``group`` as ``split`` says."""
    for h in "LR":
        keys = held[h] + [notes[i].pitch for i, x in zip(group, split) if x == h]
        if keys and (max(keys) - min(keys) > MAX_SPAN or len(keys) > MAX_NOTES_PER_HAND):
            return False
    return True


def _split(notes):
    return split_hands([n.pitch for n in notes], [n.start for n in notes], [n.end for n in notes])


def test_no_hand_beyond_reach_where_the_other_could_take_it(shared, studies, scores):
    """Never six keys in one hand, never a hand stretched beyond a ninth, while the other
    hand could take the notes: on the performed files and the studies (whose lengths are
    real holds), and on the scores no more often than the staves do (a score's long notes
    are often held by the pedal, not the hand)."""
    performed = [(name, notes) for _, name, notes, _, _ in shared]
    performed += [(name, notes) for (_, name), (notes, _, _) in studies.items()]
    for name, notes in performed:
        assert beyond_reach(notes, _split(notes)) == [], name
    for name, (notes, _, _) in scores.items():
        assert len(beyond_reach(notes, _split(notes))) <= len(beyond_reach(notes, [n.hand for n in notes])), name


def test_the_check_finds_a_hand_beyond_reach():
    """beyond_reach, the rule of the test above, does catch what it looks for."""
    chord = [Note(p, 0.0, 1.0, 80, "R", 0, 0) for p in (36, 40, 43, 48, 52, 55, 60, 64)]
    assert beyond_reach(chord, ["R"] * 8) == [[36, 40, 43, 48, 52, 55, 60, 64]]
    assert beyond_reach(chord, ["L"] * 4 + ["R"] * 4) == []
    wide = [Note(48, 0.0, 2.0, 80, "L", 0, 0), Note(67, 1.0, 1.5, 80, "L", 0, 0)]
    assert beyond_reach(wide, ["L", "L"]) == [[67]]


@pytest.mark.parametrize("size", [6, 8, 10])
def test_a_big_chord_is_shared_between_the_hands(size):
    """A chord of six to ten keys, even one that a score gives all to the right hand, is
    split so that neither hand holds more than five or spans more than a ninth."""
    pitches = [41, 45, 48, 50, 53, 57, 60, 64, 65, 69][-size:]
    hands = split_hands(pitches, [0.0] * size, [1.0] * size, hints=["R"] * size)
    for h in "LR":
        mine = [p for p, x in zip(pitches, hands) if x == h]
        assert len(mine) <= MAX_NOTES_PER_HAND
        assert not mine or max(mine) - min(mine) <= MAX_SPAN


def _hinted(notes):
    hints = [x.hand for x in notes]
    hands = split_hands([x.pitch for x in notes], [x.start for x in notes], [x.end for x in notes], hints=hints)
    return hands, sum(h == x for h, x in zip(hands, hints)) / len(notes)


def test_hints_are_followed_where_a_hand_can_play_them(scores, studies):
    """A score's staves given as hints come back as the hands, but for notes no hand could
    play as written (a staff's notes held wider than a hand by the pedal, a hand above
    the other within one chord) and never beyond a hand's reach where the staves are not."""
    total = []
    for name, (notes, ok, n) in scores.items():
        hands, agree = _hinted(notes)
        assert agree >= ok / n, name
        assert len(beyond_reach(notes, hands)) <= len(beyond_reach(notes, [x.hand for x in notes])), name
        total.append((agree * n, n))
    assert _share(total) >= 0.97
    for (seed, name), (notes, _, _) in studies.items():
        if name != "hand_crossing":
            assert _hinted(notes)[1] == 1.0, (seed, name)


def test_a_hand_holding_keys_leaves_a_new_note_to_the_free_hand():
    """The left hand holds C3 E3 G3 (little finger, middle, thumb); an A3 lies above its
    thumb, and goes to the right hand, free since its C5, though the left is nearer."""
    pitches = [48, 52, 55, 72, 57]
    starts = [0.0, 0.0, 0.0, 0.0, 0.5]
    ends = [2.0, 2.0, 2.0, 0.4, 1.0]
    assert split_hands(pitches, starts, ends).tolist() == ["L", "L", "L", "R", "R"]


@pytest.mark.parametrize("hold", [0.3, 0.6])
def test_two_voices_keep_to_their_hands_in_the_middle(hold):
    """Beach's Prayer of a Tired Child: a line of thirds around E4, its lower note in the
    left hand and its upper in the right, each hand then leaping out (A#3, A#4). Either
    hand reaches both notes of a third; the voices stay in their hands all the same."""
    thirds = [(63, 67), (62, 65), (60, 63), (62, 65), (63, 67), (65, 68), (63, 67), (60, 63)]
    pitches, starts, ends = [], [], []
    for i, (lo, hi) in enumerate(thirds):
        t = 0.6 * i
        pitches += [lo, hi, 58, 70]
        starts += [t, t, t + 0.3, t + 0.3]
        ends += [t + hold, t + hold, t + 0.6, t + 0.6]
    hands = split_hands(pitches, starts, ends).tolist()
    assert hands[2:] == ["L", "R"] * (len(pitches) // 2 - 1)


def test_a_quick_run_stays_in_its_hand():
    """Mozart's K. 545, bars 11-12: the left hand leaves its bass for a trill C#4-D4 in
    eighth-of-a-beat notes, then goes on with B3-D4 under the right hand's falling D6 B5
    G5. The right hand is free and as near, yet a pianist keeps the trill in one hand:
    a hand does not take over a run the other is playing, note by note."""
    trill = [(61 if i < 8 else 60) if i % 2 == 0 else 62 for i in range(16)] + [59, 62] * 4 + [59]
    pitches = [55, 71, 74, 79, 43, 67] + trill + [86, 83, 79]
    starts = [0.0] * 4 + [0.5, 0.5] + [1.5 + 0.125 * i for i in range(len(trill))] + [3.5, 3.75, 4.0]
    ends = [0.5] * 4 + [1.0, 1.0] + [t + 0.125 for t in starts[6 : 6 + len(trill)]] + [3.75, 4.0, 4.75]
    hands = split_hands(pitches, starts, ends).tolist()
    assert hands == ["L", "R", "R", "R", "L", "R"] + ["L"] * len(trill) + ["R"] * 3


def test_a_bass_in_octaves_stays_in_the_left_hand():
    """Weber's Concertino op. 26 (piano), bar 4: the left hand's octave G2-G3 under the
    right hand's chords in the tenor (A#3 C#4 E4, B3 D4 F4), then the octave three times
    alone. The right hand is as near the G3, but a hand playing octaves goes on playing
    them: each G2-G3 stays in the left hand."""
    octave = (43, 55)
    pitches = [*octave, 58, 61, 64, 59, 62, 65] + [*octave] * 3
    starts = [0.0] * 5 + [0.6] * 3 + [0.9, 0.9, 1.2, 1.2, 1.5, 1.5]
    ends = [0.9, 0.9, 0.6, 0.6, 0.6, 0.9, 0.9, 0.9, 1.2, 1.2, 1.5, 1.5, 1.8, 1.8]
    hands = split_hands(pitches, starts, ends).tolist()
    assert hands == ["L", "L"] + ["R"] * 6 + ["L"] * 6


def test_empty_and_single_notes():
    assert split_hands([], [], []).tolist() == []
    assert split_hands([40], [0.0], [1.0]).tolist() == ["L"]
    assert split_hands([80], [0.0], [1.0]).tolist() == ["R"]
