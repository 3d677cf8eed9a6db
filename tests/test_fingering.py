"""The fingering planner (paper section 3): costs, solvers, overflow, idle fingers, I/O,
and its agreement with published fingerings."""

import dataclasses
import itertools
import json
import math

import numpy as np
import pytest
from midi_builder import notes as midi_notes
from midi_builder import track, write

from piano_anim.assets import keyboard
from piano_anim.assets.finger_spans import finger_spans
from piano_anim.cli import main
from piano_anim.fingering import solver as solver_module
from piano_anim.fingering import trellis as trellis_module
from piano_anim.fingering.constants import (
    LIFT_AND_MOVE_S,
    OCCUPIED,
    REUSE_COST,
    ROLL_DELAY,
    THUMB_ON_BLACK_BESIDE_WHITE,
    TRANSITION_SPAN_WEIGHT,
    UNPLAYABLE,
)
from piano_anim.fingering.evaluate import (
    KNOWN_DEFECTS,
    chords_of,
    corpus_match_rates,
    playability,
    repeated_refingered,
    same_finger_in_legato,
)
from piano_anim.fingering.free_fingers import place_free_fingers
from piano_anim.fingering.pair_cost import pair_cost
from piano_anim.fingering.pig import HEADER, parse_pitch, plan_to_pig, read_pig
from piano_anim.fingering.planner import plan_fingering, plan_performance
from piano_anim.fingering.runs import scale_groups
from piano_anim.fingering.solver import path_cost, solve_dijkstra, solve_dp
from piano_anim.fingering.trellis import (
    COMBOS,
    breath_ease,
    build_trellis,
    hand_units,
    node_costs,
    playable,
    transition_costs,
)
from piano_anim.score import ImportOptions, load_performance
from piano_anim.score.model import Note, Performance

C4 = 60


def note(pitch, start, end=None, hand="R"):
    return Note(pitch, start, start + 0.2 if end is None else end, 80, hand, 0, 0)


def melody(pitches, hand="R", step=0.25):
    return [note(p, i * step, i * step + step * 0.9, hand) for i, p in enumerate(pitches)]


def fingers_by_start(plan, hand):
    return [fc.fingers for fc in plan.hands[hand].chords]


# --- C(a, b), the segmented pose cost --------------------------------------------


def test_pair_cost_is_zero_when_relaxed_and_grows_outside():
    spans = finger_spans("M")
    # Thumb and ring finger three white keys apart: the paper's most relaxed pose.
    assert pair_cost(1, 4, 3.0, spans) == 0
    costs = pair_cost(1, 4, np.array([3.0, 6.0, 7.0, 8.0]), spans)
    assert np.all(np.diff(costs) > 0)
    assert pair_cost(1, 4, 1.0, spans) > 0  # cramped costs too


def test_hand_size_scales_the_reach():
    # Thumb to little finger over a tenth (C4-E5, 9 white keys): beyond a small hand,
    # within a large one.
    d = float(keyboard.white_key_distance(C4, 76))
    assert pair_cost(1, 5, d, finger_spans("S")) >= UNPLAYABLE
    assert pair_cost(1, 5, d, finger_spans("L")) < UNPLAYABLE


def test_a_chord_is_held_only_if_every_two_fingers_reach():
    # Pachelbel's left hand D2 A2 F#3: 1-2 (5.4 white keys) and 2-5 (4.0) are each within
    # reach, 1-5 (9.4) is not (practical maximum 8.75 for the medium hand).
    chord = [note(p, 0.0, 1.0, "L") for p in (38, 45, 54)]
    assert not playable(chord, "L", finger_spans("M"))
    assert playable(chord[:2], "L", finger_spans("M")) and playable(chord[1:], "L", finger_spans("M"))


def test_fingers_held_together_keep_the_rigs_minimum_apart():
    # 2-5 on a third is in Parncutt's table but not within the rig's reach
    # (assets.finger_spans.RIG_MIN_SPAN_KEYS); 2-5 on a fourth is.
    spans = finger_spans("M")
    combo = [tuple(c) for c in COMBOS[2]].index((2, 5))

    def cost(pitches):
        return node_costs(hand_units(np.array(pitches), "R")[None], keyboard.is_black(pitches)[None], spans)[0, combo]

    assert cost([60, 64]) >= UNPLAYABLE and cost([60, 65]) < UNPLAYABLE


# --- the trellis and its solvers -------------------------------------------------


def test_layers_offer_every_finger_choice_in_pitch_order():
    chords = chords_of([note(60, 0), note(64, 0), note(67, 0), note(72, 1)])
    trellis = build_trellis(chords["R"], "R", finger_spans())
    assert trellis.valid[0].sum() == math.comb(5, 3)
    assert trellis.valid[1].sum() == 5
    for c in np.flatnonzero(trellis.valid[0]):
        assert list(trellis.fingers[0, c, :3]) == sorted(trellis.fingers[0, c, :3])


def test_distinct_rows_are_told_apart_even_where_their_hashes_collide(monkeypatch):
    rows = np.array([[1.0, 2.0], [3.0, 4.0], [1.0, 2.0], [0.0, -0.0], [0.0, 0.0], [3.0, 4.0]])
    for mix in (trellis_module._MIX, np.zeros(64, np.uint64)):  # the second: one hash for all
        monkeypatch.setattr(trellis_module, "_MIX", mix)
        first, inverse = trellis_module._first_of_each(rows)
        assert first.tolist() == [0, 1, 3, 4]  # 0.0 and -0.0 differ in their bytes
        assert inverse.tolist() == [0, 1, 0, 2, 3, 1]


def _random_piece(rng, n_chords):
    notes, t = [], 0.0
    for _ in range(n_chords):
        size = rng.choice([1, 1, 1, 2, 3, 4])
        pitches = rng.choice(np.arange(55, 80), size=size, replace=False)
        length = rng.choice([0.12, 0.25, 0.6])  # some notes are held over the next
        notes += [note(int(p), t, t + length) for p in pitches]
        t += rng.choice([0.12, 0.25])
    return chords_of(notes)["R"]


def test_dynamic_programming_finds_the_dijkstra_optimum():
    rng = np.random.default_rng(7)
    spans = finger_spans()
    for _ in range(40):
        trellis = build_trellis(_random_piece(rng, int(rng.integers(2, 40))), "R", spans)
        dp_path, dp_cost = solve_dp(trellis)
        nx_path, nx_cost = solve_dijkstra(trellis)
        assert dp_cost == pytest.approx(nx_cost, rel=1e-9)
        assert path_cost(trellis, dp_path) == pytest.approx(dp_cost, rel=1e-9)
        assert path_cost(trellis, nx_path) == pytest.approx(nx_cost, rel=1e-9)


def test_dijkstra_sums_equal_the_layer_loop_float_for_float():
    # The planner's solver takes the least sums into the nodes from scipy's Dijkstra; the
    # plans stay the layer-by-layer programme's only if the sums are the same floats.
    rng = np.random.default_rng(5)
    spans = finger_spans()
    trellises = [build_trellis(_random_piece(rng, int(rng.integers(2, 60))), "R", spans) for _ in range(6)]
    dijkstra = [s for s, _ in solver_module._least_sums(trellises, [solver_module._steps(t) for t in trellises])]
    for by_dijkstra, by_layer in zip(dijkstra, solver_module._layer_by_layer(trellises)):
        assert np.array_equal(by_dijkstra, by_layer)


def test_dijkstra_path_takes_the_lowest_of_equal_sums_as_the_layer_loop():
    # Dijkstra's predecessor of a node is the first of equal sums it meets; the planner's
    # path is the programme's, whose argmin takes the lowest. Costs in whole units tie
    # often: the path mended from the predecessors (or, past too many mends, from every
    # node's back pointers) must be the layer loop's.
    rng = np.random.default_rng(3)
    spans = finger_spans()
    for round_to in (None, 0, -1):
        trellises = [build_trellis(_random_piece(rng, int(rng.integers(2, 60))), "R", spans) for _ in range(8)]
        if round_to is not None:
            trellises = [
                dataclasses.replace(t, node=np.round(t.node, round_to), edge=np.round(t.edge, round_to))
                for t in trellises
            ]
        for t, best, (path, _) in zip(
            trellises, solver_module._layer_by_layer(trellises), solver_module.solve_dp_all(trellises)
        ):
            steps, cost = solver_module._steps(t)
            back = solver_module._back_pointers(best, steps, cost).tolist()
            expected = solver_module._walk(back, int(best[-1].argmin()), *best.shape)
            assert np.array_equal(path, expected)


def test_dynamic_programming_takes_steps_that_cost_less_than_nothing():
    # Dijkstra cannot take negative costs: the solver then goes layer by layer.
    rng = np.random.default_rng(9)
    trellis = build_trellis(_random_piece(rng, 4), "R", finger_spans())
    trellis = dataclasses.replace(trellis, node=trellis.node - 50.0)
    path, cost = solve_dp(trellis)
    finite = [np.flatnonzero(np.isfinite(row)) for row in trellis.node]
    brute = min(path_cost(trellis, np.array(p)) for p in itertools.product(*finite))
    assert solver_module._least_sums([trellis], [solver_module._steps(trellis)]) is None
    assert cost == pytest.approx(brute, rel=1e-12)
    assert path_cost(trellis, path) == pytest.approx(cost, rel=1e-12)


def _moves_by_arithmetic(prev, nxt, spans):
    """shape_costs' sums of the finger moves as its arithmetic gives them on every node
    pair (the fingers' keys side by side, not looked up): stretch, crossing (with the
    thumb passage's shape), thumb on black beside a white key, the MOVE_* kinds, and
    the fingers hurried."""
    shape = prev["pitch"].shape[:2] + nxt["pitch"].shape[1:2] + (5,)

    def full(key):
        return np.broadcast_to(prev[key][:, :, None], shape), np.broadcast_to(nxt[key][:, None], shape)

    (p_pitch, n_pitch), (p_black, n_black), (p_pos, n_pos) = full("pitch"), full("black"), full("pos")
    args = (p_pitch, n_pitch, p_black, n_black, p_pos, n_pos)
    stretch, cross, passage = np.zeros(shape[:3]), np.zeros(shape[:3]), np.zeros(shape[:3])
    bits = np.zeros(shape[:3], np.uint8)
    for _, _, terms, crossing, bit in trellis_module._finger_moves(*args, spans):
        for t in terms:
            stretch += t
        cross += crossing
        bits |= bit.astype(np.uint8)
    for _, _, t in trellis_module._passage_terms(*args):
        passage += t
    thumb_black = trellis_module._thumb_black_by_white_step(
        n_black[..., 0], n_pitch[..., 0], p_pitch, p_black
    ) + trellis_module._thumb_black_by_white_step(p_black[..., 0], p_pitch[..., 0], n_pitch, n_black)
    struck = (n_pitch >= 0) & ~np.broadcast_to(nxt["held"][:, None], shape)
    moved = struck & (p_pitch >= 0) & (p_pitch != n_pitch)
    hurried = moved & ~trellis_module._hurry_exempt(*args, spans)
    return stretch, cross + passage, thumb_black, bits, hurried.sum(axis=3)


def test_finger_moves_looked_up_are_the_moves_arithmetic():
    """shape_costs looks each move of a finger to another up by the two keys alone
    (trellis._move_tables): on every node pair of real layers (chords, held notes, lines;
    both hands, three hand sizes) the same floats as the moves' arithmetic on the
    fingers' keys side by side. A cost of a move that came to depend on more than its
    two keys would show here."""
    rng = np.random.default_rng(3)
    for hand in ("R", "L"):
        chords = [dataclasses.replace(c, hand=hand) for c in _random_piece(rng, 80)]
        if hand == "L":  # below middle C
            chords = [
                dataclasses.replace(
                    c, notes=tuple(dataclasses.replace(n, pitch=n.pitch - 24, hand="L") for n in c.notes)
                )
                for c in chords
            ]
        for size in ("S", "M", "L"):
            spans = finger_spans(size)
            state = build_trellis(tuple(chords), hand, spans).state
            prev, nxt = {k: v[:-1] for k, v in state.items()}, {k: v[1:] for k, v in state.items()}
            parts = trellis_module.shape_costs(prev, nxt, spans, hand)
            stretch, cross, thumb_black, bits, hurried = _moves_by_arithmetic(prev, nxt, spans)
            n_struck = ((nxt["pitch"] >= 0) & ~nxt["held"]).sum(axis=2)[:, None, :]
            shift = (n_struck > 1) & (((prev["pitch"] >= 0) & ~prev["held"]).sum(axis=2)[:, :, None] > 1)
            assert np.array_equal(parts["stretch"], TRANSITION_SPAN_WEIGHT * np.where(shift, 0.0, stretch))
            assert np.array_equal(parts["cross"], np.where(shift, 0.0, cross))
            assert np.array_equal(parts["thumb_black"], np.where(shift, 0.0, THUMB_ON_BLACK_BESIDE_WHITE * thumb_black))
            for name, bit in (("thumb_under", 1), ("finger_over", 2), ("jump", 4)):
                assert np.array_equal(parts[name], ((bits & bit) > 0) & ~shift), name
            assert np.array_equal(parts["hurried"], np.where(shift, np.minimum(hurried, 1), hurried))
            assert parts["cross"].any() and parts["stretch"].any()  # the piece has passages and stretches


def test_hand_shifts_into_no_roll_leave_only_their_inversions_out():
    """shape_costs(..., rolls) skips the finger moves of hand shifts (both chords of two
    keys or more) that go into no roll's upper part: every component the edges take is as
    without it; only ``inverted`` (read for rolls alone) is left False there."""
    rng = np.random.default_rng(4)
    spans = finger_spans()
    state = build_trellis(tuple(_random_piece(rng, 120)), "R", spans).state
    prev, nxt = {k: v[:-1] for k, v in state.items()}, {k: v[1:] for k, v in state.items()}
    rolls = rng.random(len(prev["pitch"])) < 0.5
    full = trellis_module.shape_costs(prev, nxt, spans, "R")
    part = trellis_module.shape_costs(prev, nxt, spans, "R", rolls)
    struck = lambda s: ((s["pitch"] >= 0) & ~s["held"]).sum(axis=2)  # noqa: E731
    shifts = ((struck(nxt)[:, None, :] > 1) & (struck(prev)[:, :, None] > 1)).all(axis=(1, 2))
    for name in full:
        if name != "inverted":
            assert np.array_equal(full[name], part[name], equal_nan=True), name  # (NaN: padding nodes)
    kept = rolls | ~shifts
    assert np.array_equal(full["inverted"][kept], part["inverted"][kept])
    assert not part["inverted"][~kept].any()
    assert full["inverted"][~kept].any()  # the piece has inverted hand shifts into no roll


def test_single_notes_keys_struck_are_the_general_ones():
    """shape_costs takes the keys struck of two single notes (five nodes of one finger
    each) by _one_note_keys, on (T, 5, 5) arrays: for every two keys of the piano, both
    hands and three hand sizes, the same values and types as the general _keys_struck on
    (T, 5, 5, 5); four-note chords (five nodes too) are not single notes."""
    keys = np.arange(keyboard.LOWEST_PITCH, keyboard.HIGHEST_PITCH + 1)
    first, second = (k.ravel() for k in np.meshgrid(keys, keys, indexing="ij"))

    def state(pitches, hand):
        slots = np.full((len(pitches), 5), -1)
        slots[:, 0] = pitches
        held = np.zeros((len(pitches), 5), bool)
        return trellis_module._finger_state(np.ones(len(pitches), int), slots, held, (len(pitches), 5), hand)

    for hand in ("R", "L"):
        prev, nxt = state(first, hand), state(second, hand)
        assert trellis_module._single_notes(prev["pitch"], nxt["pitch"])
        for size in ("S", "M", "L"):
            tables = trellis_module._move_tables(hand, finger_spans(size))
            general = trellis_module._keys_struck(prev, nxt, tables, 0)
            single = trellis_module._one_note_keys(prev, nxt, tables, 0)
            for a, b in zip(general, single, strict=True):
                assert a.dtype == b.dtype and np.array_equal(a, b)
            assert general[0].any() and general[2].any() and general[3].any()  # moved, C_keep, hurried
    four = np.full((1, 4), 60) + np.arange(4)
    chord = trellis_module._finger_state(
        np.array([4]), np.pad(four, ((0, 0), (0, 1)), constant_values=-1), np.zeros((1, 5), bool), (1, 5), "R"
    )
    assert not trellis_module._single_notes(chord["pitch"], prev["pitch"][:1])


def test_hands_built_together_are_each_built_alone():
    """build_trellises costs the hands' transitions together (the left hand's rows look
    up the second half of both hands' tables): each trellis equal, array for array, to
    the hand's built alone, on a piece of chords, held notes and lines in both hands,
    and with one hand that has a single chord."""
    rng = np.random.default_rng(5)
    spans = finger_spans()
    right = tuple(_random_piece(rng, 90))
    left = tuple(
        dataclasses.replace(
            c, hand="L", notes=tuple(dataclasses.replace(n, pitch=n.pitch - 24, hand="L") for n in c.notes)
        )
        for c in _random_piece(rng, 70)
    )
    for hands in ([(right, "R"), (left, "L")], [(left[:1], "L"), (right, "R")]):
        together = trellis_module.build_trellises(hands, spans)
        for (chords, hand), joint in zip(hands, together, strict=True):
            alone = build_trellis(chords, hand, spans)
            assert joint.hand == hand and joint.layers == alone.layers
            for name in ("fingers", "valid", "node", "edge", "kind", "moves", "move_of", "pitches", "held"):
                assert np.array_equal(getattr(joint, name), getattr(alone, name)), name
    assert np.isfinite(together[1].edge).any() and together[1].moves.any()


# --- piano rules ----------------------------------------------------------------


def test_c_major_scale_passes_the_thumb_under_after_e_and_b():
    plan = plan_fingering(chords_of(melody([60, 62, 64, 65, 67, 69, 71, 72, 74, 76, 77, 79, 81, 83, 84])))
    assert [f for (f,) in fingers_by_start(plan, "R")] == [1, 2, 3, 1, 2, 3, 4, 1, 2, 3, 1, 2, 3, 4, 5]


def test_left_hand_c_major_scale_up_and_down():
    up = [48, 50, 52, 53, 55, 57, 59, 60, 62, 64, 65, 67, 69, 71, 72]
    plan = plan_fingering(chords_of(melody(up + up[-2::-1], hand="L", step=0.125)))
    ascending = [5, 4, 3, 2, 1, 3, 2, 1, 4, 3, 2, 1, 3, 2, 1]
    assert [f for (f,) in fingers_by_start(plan, "L")] == ascending + ascending[-2::-1]


def test_c_major_arpeggio_passes_the_thumb_under_the_middle_finger():
    arpeggio = [60, 64, 67, 72, 76, 79, 84]
    plan = plan_fingering(chords_of(melody(arpeggio + arpeggio[-2::-1], step=0.125)))
    assert [f for (f,) in fingers_by_start(plan, "R")] == [1, 2, 3, 1, 2, 3, 5, 3, 2, 1, 3, 2, 1]


MAJOR = [0, 2, 4, 5, 7, 9, 11]


def major_scale(tonic, first_degree=0, octaves=2):
    """Up ``octaves`` octaves from a degree of the major scale on ``tonic`` and back."""
    degrees = range(first_degree, first_degree + 7 * octaves + 1)
    up = [tonic + 12 * (d // 7) + MAJOR[d % 7] for d in degrees]
    return up + up[-2::-1]


def _names(groups):
    return {keyboard.NOTE_NAMES[pc]: int(f) for pc, f in enumerate(groups) if f}


def test_scale_groups_are_the_textbook_fingerings():
    C, F, B, Eb, Bb = 0, 5, 11, 3, 10
    assert _names(scale_groups(C, "R")) == {"C": 1, "D": 2, "E": 3, "F": 1, "G": 2, "A": 3, "B": 4}
    assert _names(scale_groups(C, "L")) == {"C": 1, "B": 2, "A": 3, "G": 1, "F": 2, "E": 3, "D": 4}
    assert _names(scale_groups(F, "R")) == {"F": 1, "G": 2, "A": 3, "A#": 4, "C": 1, "D": 2, "E": 3}
    assert _names(scale_groups(B, "L")) == {"B": 1, "A#": 2, "G#": 3, "F#": 4, "E": 1, "D#": 2, "C#": 3}
    assert _names(scale_groups(Eb, "R")) == {"C": 1, "D": 2, "D#": 3, "F": 1, "G": 2, "G#": 3, "A#": 4}
    assert _names(scale_groups(Bb, "L")) == {"D": 1, "C": 2, "A#": 3, "A": 1, "G": 2, "F": 3, "D#": 4}
    for tonic in range(12):
        for hand in "RL":
            groups = scale_groups(tonic, hand)
            scale = (tonic + np.array(MAJOR)) % 12
            assert sorted(groups[scale]) == [1, 1, 2, 2, 3, 3, 4], (tonic, hand)
            assert not keyboard.is_black(scale[groups[scale] == 1]).any(), (tonic, hand)


def test_scale_from_its_third_keeps_the_fingering_of_its_key():
    # G major in the left hand from B2: the thumb on D and G as in the scale from G, not
    # on E before the F-sharp.
    pitches = major_scale(43, first_degree=2)
    plan = plan_fingering(chords_of(melody(pitches, hand="L", step=0.125)))
    fingers = [f for (f,) in fingers_by_start(plan, "L")]
    assert [p for p, f in zip(pitches, fingers) if f == 1] == [p for p in pitches if p % 12 in (2, 7)]
    assert fingers[0] == 3  # B as in the scale: the hand starts without a passage


def test_no_thumb_passage_just_before_the_top():
    # E-flat major in the right hand from G4 to G6: ... D 2, E-flat 3, F 4, G 5 at the
    # top, where the scale alone would pass the thumb to F for two notes.
    pitches = major_scale(63, first_degree=2)
    plan = plan_fingering(chords_of(melody(pitches, step=0.125)))
    fingers = [f for (f,) in fingers_by_start(plan, "R")]
    top = pitches.index(max(pitches))
    assert fingers[top - 3 : top + 2] == [2, 3, 4, 5, 4]
    assert fingers[:4] == [2, 3, 4, 1]  # G A-flat B-flat C as in the scale


def test_a_right_hand_scale_begins_and_ends_on_black_keys_with_the_index():
    """E-flat major from E-flat 4: E-flat 2 F 1 up and F 1 E-flat 2 at the end, E-flat 3
    within (Beringer & Dunhill's first fingering of every scale on a black key); A-flat
    major: A-flat 2 B-flat 3 C 1, and back. The left hand keeps the scale's finger (3)."""
    for tonic, lead in ((63, [2, 1]), (56, [2, 3, 1])):
        pitches = major_scale(tonic)
        plan = plan_fingering(chords_of(melody(pitches, step=0.125)))
        fingers = [f for (f,) in fingers_by_start(plan, "R")]
        assert fingers[: len(lead)] == lead and fingers[-len(lead) :] == lead[::-1], tonic
        assert fingers[7] == 3  # the tonic within the scale
    plan = plan_fingering(chords_of(melody([p - 12 for p in major_scale(63)], hand="L", step=0.125)))
    fingers = [f for (f,) in fingers_by_start(plan, "L")]
    assert fingers[0] == fingers[-1] == 3


def test_left_hand_b_major_starts_with_the_ring_finger():
    pitches = major_scale(47)
    plan = plan_fingering(chords_of(melody(pitches, hand="L", step=0.125)))
    fingers = [f for (f,) in fingers_by_start(plan, "L")]
    assert fingers[:8] == [4, 3, 2, 1, 4, 3, 2, 1]
    assert fingers[0] == fingers[-1] == 4


def test_arpeggio_on_a_black_key_anchors_the_thumb_on_its_white_key():
    # A-flat major, left hand: 2 1 4 2 1 4 2 upwards, the thumb on every C.
    arpeggio = [44, 48, 51, 56, 60, 63, 68]
    plan = plan_fingering(chords_of(melody(arpeggio + arpeggio[-2::-1], hand="L", step=0.125)))
    fingers = [f for (f,) in fingers_by_start(plan, "L")]
    assert fingers == [2, 1, 4, 2, 1, 4, 2, 4, 1, 2, 4, 1, 2]


def test_a_longer_note_eases_the_lifting_costs():
    ease = breath_ease([0.0, 0.125, 0.25, 0.375, 0.875, 1.0, 1.125])
    assert list(ease) == pytest.approx([1, 1, 1, 0.25, 1, 1])
    assert list(breath_ease([0.0, 0.5, 0.75, 1.0])) == [1, 1, 1]  # faster is no breath


def test_thumb_avoids_black_keys_in_a_line():
    # B-flat major, one octave up: the thumb takes C and F, never B-flat or E-flat.
    pitches = [70, 72, 74, 75, 77, 79, 81, 82]
    plan = plan_fingering(chords_of(melody(pitches)))
    for p, (f,) in zip(pitches, fingers_by_start(plan, "R")):
        if keyboard.is_black(p):
            assert f != 1


def test_crossings_only_between_thumb_and_fingers_two_to_four():
    rng = np.random.default_rng(3)
    pitches = list(60 + np.cumsum(rng.choice([-2, -1, 1, 2], size=200)))
    plan = plan_fingering(chords_of(melody(pitches, step=0.15)))
    fcs = plan.hands["R"].chords
    for prev, cur in zip(fcs, fcs[1:]):
        (a,), (b,) = prev.fingers, cur.fingers
        step = cur.chord.notes[0].pitch - prev.chord.notes[0].pitch
        if step and (b - a) * step < 0:  # out of order: must be a thumb passage
            assert 1 in (a, b) and 5 not in (a, b)


def test_held_note_keeps_its_finger_and_blocks_it():
    # C4 held for the whole bar while D4 E4 F4 G4 are played above it.
    notes = [note(60, 0.0, 2.5)] + [note(p, 0.5 * i, 0.5 * i + 0.45) for i, p in enumerate([62, 64, 65, 67], 1)]
    plan = plan_fingering(chords_of(notes))
    first, *rest = plan.hands["R"].chords
    (thumb,) = first.fingers
    for fc in rest:
        assert fc.held and fc.held[0][1] == thumb
        assert thumb not in fc.fingers
    assert playability(plan, notes).problems == 0


def test_repeated_chords_keep_their_fingering():
    notes = [note(p, t) for t in (0, 0.3, 0.6, 0.9) for p in (60, 64, 67)]
    plan = plan_fingering(chords_of(notes))
    assert len(set(fingers_by_start(plan, "R"))) == 1


def test_repeated_note_keeps_its_finger():
    plan = plan_fingering(chords_of(melody([67, 67, 67, 67])))
    assert len(set(fingers_by_start(plan, "R"))) == 1


def _reuse_cost(first, second, gap, finger=1):
    """C_f of ``finger`` playing ``first`` then ``second`` (single notes) ``gap`` s apart."""
    spans = finger_spans()
    trellis = build_trellis(chords_of([note(first, 0.0, 0.9 * gap), note(second, gap)])["R"], "R", spans)
    prev = {k: v[:1] for k, v in trellis.state.items()}
    nxt = {k: v[1:2] for k, v in trellis.state.items()}
    parts = transition_costs(prev, nxt, np.array([gap]), spans, "R")
    return float(parts["reuse"][0, finger - 1, finger - 1] + parts["hurry"][0, finger - 1, finger - 1])


def test_reusing_a_finger_costs_more_the_less_time_there_is():
    D4, E4, Cs4 = 62, 64, 61
    slow = _reuse_cost(D4, E4, LIFT_AND_MOVE_S)
    assert slow == pytest.approx(REUSE_COST)  # time to lift and move: the plain C_f
    assert _reuse_cost(D4, E4, 1.0) == pytest.approx(REUSE_COST)
    costs = [_reuse_cost(D4, E4, gap) for gap in (0.25, 0.2, 0.167, 0.125)]
    assert np.all(np.diff(costs) > 0) and costs[0] > slow
    assert costs[-1] > 3 * REUSE_COST
    # Sliding off a black key to the white key beside it stays cheap, in any hurry.
    assert _reuse_cost(Cs4, D4, 0.125) == pytest.approx(REUSE_COST)
    assert _reuse_cost(D4, Cs4, 0.125) > 3 * REUSE_COST  # white to black is no slide
    # An octave leap moves the hand anyway (5-5, 1-1 in the bass).
    assert _reuse_cost(48, 60, 0.125, finger=5) == pytest.approx(REUSE_COST)


def test_fast_stepwise_lines_change_fingers(monkeypatch):
    # Semiquavers up and down within a sixth, in both hands: neighbouring fingers or a
    # thumb passage every time, never one finger on two keys in a row; without the
    # reuse cost that grows with haste (REUSE_HASTE, and C_cut: each note sounds until
    # just before the next) the same lines reuse fingers.
    rng = np.random.default_rng(15)
    lines = [
        (hand, list(base + np.clip(np.cumsum(rng.choice([-2, -1, 1, 2], size=120)), -8, 8)))
        for hand, base in (("R", 64), ("L", 50))
    ]

    def faults():
        return [len(same_finger_in_legato(plan_fingering(chords_of(melody(p, hand=h, step=0.167))))) for h, p in lines]

    assert faults() == [0, 0]
    monkeypatch.setattr(trellis_module, "REUSE_HASTE", 0.0)
    monkeypatch.setattr(trellis_module, "CUT_SHORT_COST", 0.0)
    assert sum(faults()) > 0


def test_bach_invention_4_opening_changes_fingers(shared_data, monkeypatch):
    # Right hand, semiquavers 0.167 s apart: D4 E4 F4 G4 A4 B-flat4 C-sharp4.
    path = shared_data / "midi" / "pianoplayer" / "bach_invention4.mid"
    performance = load_performance(path, ImportOptions())
    plan = plan_fingering(performance.chords)
    opening = [fc for fc in plan.hands["R"].chords if fc.chord.start < 1.1]
    assert [p for fc in opening for p in fc.chord.pitches] == [62, 64, 65, 67, 69, 70, 61]
    fingers = [f for fc in opening for f in fc.fingers]
    assert fingers[0] != fingers[1]  # not the thumb on both D4 and E4
    assert all(a != b for a, b in zip(fingers, fingers[1:]))
    assert [r for r in same_finger_in_legato(plan) if r.after.start < 2.0] == []
    # The counter sees the fault where C_f ignores the time (and no note is held: C_cut
    # keeps a legato line's fingers apart too).
    monkeypatch.setattr(trellis_module, "REUSE_HASTE", 0.0)
    monkeypatch.setattr(trellis_module, "CUT_SHORT_COST", 0.0)
    before = same_finger_in_legato(plan_fingering(performance.chords))
    assert before and before[0].after.start < 1.1 and before[0].after.pitch in (64, 65, 67)


# --- more than one hand can play -------------------------------------------------


def test_overflow_goes_to_the_free_hand():
    # Seven notes in the right hand at once, nothing in the left.
    notes = [note(p, 0.0, 1.0) for p in (55, 59, 62, 65, 67, 71, 74)]
    plan = plan_fingering(chords_of(notes))
    moved = [r for r in plan.reassigned if r.action == "moved"]
    assert moved and all(r.new_hand == "L" for r in moved)
    assert {r.note.pitch for r in moved} <= {55, 59, 62}  # the lowest go left
    assert sum(len(fc.fingers) for h in "RL" for fc in plan.hands[h].chords) == 7
    counters = playability(plan, notes)
    assert counters.problems == 0 and counters.moved == len(moved)


def test_overflow_is_left_out_and_reported_when_the_other_hand_is_busy():
    right = [note(p, 0.0, 1.0) for p in (60, 62, 64, 65, 67, 69, 71)]
    left = [note(p, 0.0, 1.0, "L") for p in (48, 50, 52, 53, 55)]  # a full hand
    plan = plan_fingering(chords_of(right + left))
    left_out = [r for r in plan.reassigned if r.action == "left_out"]
    assert len(left_out) == 2 and plan.notices
    counters = playability(plan, right + left)
    assert counters.left_out == 2 and counters.problems == 0


def test_the_planner_groups_with_the_users_chord_tolerance(tmp_path):
    # C4 + G5 in the right hand, beyond its reach; C3 in the left hand 40 ms later
    # (38 ticks at 480 per beat, 120 bpm). C4 goes to the left hand: with a tolerance of
    # 50 ms it joins C3's chord, as the importer groups; with the default 30 ms it is a
    # chord of its own, before C3. The `finger` command honours --chord-tolerance too.
    path = write(
        tmp_path / "two_hands.mid",
        [
            track(midi_notes([(60, 0, 480), (79, 0, 480)]), name="Right"),
            track(midi_notes([(48, 38, 480)]), name="Left"),
        ],
    )
    for tolerance, left in ((0.05, [(48, 60)]), (None, [(60,), (48,)])):
        options = ImportOptions() if tolerance is None else ImportOptions(chord_tolerance=tolerance)
        plan = plan_performance(load_performance(path, options))
        assert [r.note.pitch for r in plan.reassigned if r.action == "moved"] == [60]
        assert [fc.chord.pitches for fc in plan.hands["L"].chords] == left
        out = tmp_path / f"{tolerance}.json"
        args = ["finger", str(path), "--format", "json", "-o", str(out)]
        assert main(args + ([] if tolerance is None else ["--chord-tolerance", str(tolerance)])) == 0
        assert [tuple(c["pitches"]) for c in json.loads(out.read_text())["hands"]["L"]["chords"]] == left


def test_a_tenth_the_other_hand_cannot_take_is_rolled_with_one_hand_shape():
    # Pachelbel's last left-hand chord D2 A2 F#3 (a tenth, beyond the medium hand) under
    # a full right-hand chord, which cannot take F#3. Rolled, F#3 comes a little later
    # with a finger the lower notes left free, in order: not the index again after a leap
    # (a leap is exempt from the reuse haste), and A2 held on.
    right = [note(p, 1.0, 2.0) for p in (62, 66, 69, 74)]
    left = [note(50, 0.5, 1.0, "L"), note(57, 0.75, 1.0, "L")] + [note(p, 1.0, 2.0, "L") for p in (38, 45, 54)]
    plan = plan_fingering(chords_of(right + left))
    (rolled,) = plan.reassigned
    assert (rolled.action, rolled.note.pitch) == ("rolled", 54)
    assert rolled.played.start == pytest.approx(1.0 + ROLL_DELAY) and rolled.played.end == 2.0
    assert [(n.kind, n.message) for n in plan.notices] == [
        (
            "rolled",
            f"L F#3 at 1.000 s: rolled, struck {ROLL_DELAY:.3f} s after the "
            "chord's lower notes (span beyond the hand's reach)",
        )
    ]
    lower, upper = plan.hands["L"].chords[-2:]
    assert lower.chord.pitches == (38, 45) and upper.chord.pitches == (54,) and upper.chord.continues
    assert upper.chord.start == rolled.played.start
    by_pitch = dict(zip(lower.chord.pitches, lower.fingers)) | dict(zip(upper.chord.pitches, upper.fingers))
    assert by_pitch[38] > by_pitch[45] > by_pitch[54]  # one hand shape, thumb on top
    assert [(n.pitch, f) for n, f in upper.held] == [(45, by_pitch[45])]
    counters = playability(plan, right + left)
    assert counters.rolled == 1 and counters.left_out == 0 and counters.problems == 0
    # the plan plays the performance with F#3 struck when it says
    notes = tuple(sorted(right + left, key=lambda n: (n.start, n.pitch)))
    played = plan.played(Performance(notes, chords_of(notes), (), (), ()))
    assert sorted(n.start for n in played.notes if n.pitch == 54) == [rolled.played.start]


# --- idle fingers (paper 3.2) -----------------------------------------------------


def test_idle_fingers_wait_near_their_next_key_in_hand_order():
    # Thumb on C4, then a leap to A4 for the little finger: while the thumb plays,
    # the little finger waits towards A4, within a comfortable span of the thumb.
    plan = plan_fingering(chords_of(melody([60, 69], step=0.5)))
    first, second = plan.hands["R"].chords
    assert first.fingers == (1,) and second.fingers == (5,)
    x = np.array(first.finger_x)
    assert x[0] == pytest.approx(keyboard.key_centre_x(60))
    assert x[4] == pytest.approx(keyboard.key_centre_x(69) - 0.5 * keyboard.WHITE_KEY_WIDTH)
    assert np.all(np.diff(x) > 0)  # fingers 1..5 left to right in the right hand


def test_idle_fingers_keep_their_side_of_the_playing_ones():
    # Index on 10 and little finger on 12 (hand units), then a leap up for the thumb:
    # step 3 lets the idle thumb go up to a comfortable thumb-under span beyond the
    # index (towards 20), but while the index plays it waits on its own side of it.
    nan = np.nan
    pos = np.array([[nan, 10.0, nan, nan, 12.0], [20.0, nan, nan, nan, nan]])
    tips = place_free_fingers(pos, finger_spans("M"))
    first = tips[0]
    assert first[1] == 10.0 and first[4] == 12.0  # the playing fingers stay
    assert np.all(np.diff(first) >= OCCUPIED - 1e-12)
    assert first[0] == pytest.approx(10.0 - OCCUPIED)


def test_left_hand_is_mirrored():
    plan = plan_fingering(chords_of(melody([48, 50, 52, 53, 55], hand="L")))
    assert [f for (f,) in fingers_by_start(plan, "L")] == [5, 4, 3, 2, 1]
    assert np.all(np.diff(plan.hands["L"].chords[0].finger_x) < 0)


# --- PIG and the command line ----------------------------------------------------


def test_pig_round_trip(tmp_path):
    assert parse_pitch("C#4") == 61 and parse_pitch("Bb3") == 58 and parse_pitch("A0") == 21
    notes = melody([60, 62, 64]) + melody([48, 47], hand="L")
    plan = plan_fingering(chords_of(notes))
    path = tmp_path / "plan.txt"
    path.write_text(plan_to_pig(plan))
    assert path.read_text().startswith(HEADER + "\n")
    back = {(p.note.hand, p.note.pitch, p.note.start): p.finger for p in read_pig(path)}
    want = {(h, n.pitch, n.start): f for n, (h, f) in plan.finger_of().items()}
    assert back == pytest.approx(want)
    lines = path.read_text().splitlines()[1:]
    assert all(int(line.split("\t")[7]) < 0 for line in lines if line.split("\t")[6] == "1")


def test_cli_writes_pig_json_and_chart(tmp_path, shared_data):
    midi = shared_data / "beringer" / "midi" / "scales_c_major.mid"
    out, js, png = tmp_path / "out.txt", tmp_path / "out.json", tmp_path / "out.png"
    assert main(["finger", str(midi), "-o", str(out), "--chart", str(png)]) == 0
    assert len(read_pig(out)) == len(load_performance(midi, ImportOptions()).notes)
    assert png.stat().st_size > 10_000
    assert main(["finger", str(midi), "-o", str(js), "--format", "json", "--hand-size", "20"]) == 0
    data = json.loads(js.read_text())
    assert data["hand_span_cm"] == 20
    assert all(len(c["finger_x"]) == 5 for c in data["hands"]["R"]["chords"])
    assert main(["finger", str(tmp_path / "missing.mid")]) == 2


# --- measured on real material --------------------------------------------------

# Floors for the Beringer & Dunhill fingerings (highest match over the alternatives), just
# below the rates benchmarks/bench_fingering.py prints, counting every note
# and without the notes of the data's known defects (evaluate.KNOWN_DEFECTS); piece by
# piece in test_fingering_quality.py. Left-hand scales stay below 95 % counting every
# note: B major's second and third sections are fingered two degrees off.
BERINGER_FLOORS = {
    ("scales", "R"): (0.999, 1.0),
    ("scales", "L"): (0.94, 1.0),
    ("arpeggios", "R"): (0.999, 1.0),
    ("arpeggios", "L"): (0.998, 0.999),
    ("broken_chords", "R"): (0.998, 0.998),
    ("broken_chords", "L"): (1.0, 1.0),
}


def test_beringer_match_rates(shared_data):
    folder = shared_data / "beringer" / "fingering"
    every, but_defects = corpus_match_rates(folder), corpus_match_rates(folder, defects=KNOWN_DEFECTS)
    for key, (floor, floor_but_defects) in BERINGER_FLOORS.items():
        hits, total = every[key]
        assert total > 500
        assert hits / total >= floor, key
        hits, total = but_defects[key]
        assert total > 500
        assert hits / total >= floor_but_defects, key


# Same finger on two different keys in a row in a legato line (evaluate.
# same_finger_in_legato) over all shared MIDI, per hand size. The one left for the large
# hand: Mozart K545, left hand E3 2 F3 2, 0.25 s after a note twice as long as the ones
# before (time to lift, as breath_ease sees it).
SAME_FINGER_IN_LEGATO_CEILING = {"S": 0, "M": 0, "L": 1}


@pytest.mark.parametrize("size", ["S", "M", "L"])
def test_no_unplayable_fingering_in_any_midi_file(shared_data, size):
    files = sorted(shared_data.glob("**/*.mid"))
    assert len(files) > 100
    same_finger = []
    for path in files:
        performance = load_performance(path, ImportOptions())
        plan = plan_fingering(performance.chords, size)
        counters = playability(plan, performance.notes)
        assert counters.problems == 0, (path.name, counters)
        same_finger += [(path.name, r.hand, r.after.start) for r in same_finger_in_legato(plan)]
        # A chord or note struck again keeps its fingers, except where the hand has time
        # to change them (after a longer note or a rest; see bench_fingering.py).
        changed = [(r.hand, r.after.chord.start) for r in repeated_refingered(plan) if not r.breath]
        assert changed == [], (path.name, changed)
    assert len(same_finger) <= SAME_FINGER_IN_LEGATO_CEILING[size], same_finger
