"""A character's own hand (assets.measured_hand): measured the same in any frame and on
either side, built into the hand geometry, and fingered for its size: a small hand rolls a
tenth a large one spans."""

import numpy as np
import pytest
from midi_builder import reassigned_piece

from piano_anim import pipeline
from piano_anim.assets import hand_geometry as hg
from piano_anim.assets import measured_hand as mh
from piano_anim.assets.hand_size import HandSize


def _points(scale, side="R"):
    """Wrist and (5, 4, 3) joints of our reference hand times ``scale``, straight, in its frame."""
    geo = hg.hand_geometry("M", side)
    joints = np.array([hg.forward_kinematics(f)[:4] for f in geo.fingers]) * scale
    return np.zeros(3), joints


def _measured(scale):
    return mh.measure(*_points(scale))


def test_a_hand_measures_the_same_in_any_frame_and_on_either_side():
    wrist, joints = _points(0.9)
    ref = mh.measure(wrist, joints)
    c, s = np.cos(0.7), np.sin(0.7)
    rot = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]) @ np.array([[1, 0, 0], [0, 0, -1], [0, 1, 0]])
    moved = mh.measure(rot @ wrist + 5, joints @ rot.T + 5)
    left = mh.measure(*_points(0.9, "L"), side="L")
    for other in (moved, left):
        assert np.allclose(other.bases, ref.bases, atol=1e-9)
        assert np.allclose(other.chain_lengths, ref.chain_lengths, atol=1e-9)
    both = mh.mean([ref, left])
    assert both.asymmetry < 1e-9
    # the middle finger's base on the frame's y axis, the chain lengths as built
    assert np.allclose(ref.bases[2][0::2], 0.0, atol=1e-12)
    assert np.allclose(ref.chain_lengths[1], np.array(hg.hand_geometry("M").finger(2).chain_lengths) * 0.9)


def test_the_geometry_is_the_measured_hand():
    m = _measured(0.8)
    geo = hg.hand_geometry(HandSize(m.span_cm, m), "L")
    assert geo.scale == pytest.approx(0.8, abs=0.02)
    assert np.allclose(geo.finger(3).chain_lengths, m.chain_lengths[2])
    assert np.allclose(geo.finger(5).base, np.array(m.bases[4]) * (-1, 1, 1))  # the left hand mirrored


def test_a_small_hand_rolls_the_tenth_a_large_one_spans(tmp_path):
    path = reassigned_piece(tmp_path / "tenths.mid")
    rolled = {}
    for scale in (0.85, 1.25):
        m = _measured(scale)
        result = pipeline.run(path, pipeline.Options(hand_size=HandSize(m.span_cm, m)), until="fingering")
        rolled[scale] = sum(r.action == "rolled" for r in result.fingering.reassigned)
    assert rolled[0.85] >= 1 and rolled[1.25] == 0, rolled
