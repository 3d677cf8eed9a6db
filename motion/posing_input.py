"""The key poses of one hand as arrays (``posing.arrival.HandKeys``), joined to the
keystrokes of their notes."""

from dataclasses import dataclass, fields

import numpy as np

from ..posing.arrival import HandKeys, hand_keys
from ..posing.model import FINGER_OVER, THUMB_UNDER
from .timing import KeyStrokes

_CROSSING = (THUMB_UNDER, FINGER_OVER)


@dataclass(frozen=True)
class PoseArrays(HandKeys):
    """HandKeys with the keystrokes' times: ``onset`` and ``note_hold`` from the strokes."""

    last_onset: np.ndarray  # (n,) last note of the chord (rolled chords)
    release: np.ndarray  # (n,) when the chord's keys start rising (latest)
    velocity: np.ndarray  # (n,) mean velocity
    strike_time: np.ndarray  # (n,) mean key travel time of the chord
    tips: np.ndarray  # (n, 5, 3) KeyPose.fingertips
    instructed: np.ndarray  # (n, 5) playing or holding
    striking: np.ndarray  # (n, 5) striking a key of this chord
    crossing: np.ndarray  # (n,) thumb-under / finger-over poses
    note_stroke: np.ndarray  # row in KeyStrokes
    # (n, 3) each: the wrist at each chord's onset (KeyPose.arrival, else its pose)
    arrive_location: np.ndarray
    arrive_rotation: np.ndarray


def hand_poses(side, poses, row_of, strokes: KeyStrokes) -> PoseArrays:
    """``poses``: KeyPoses of hand ``side`` in time order; ``row_of``: each note of the
    performance they play (``posing.model.PosePlan.performance``) -> its row in ``strokes``."""
    n = len(poses)
    keys = hand_keys(side, poses, {note: strokes.hold_end[row_of[note]] for kp in poses for note in kp.notes})
    rows = np.array([row_of[note] for note in keys.notes], np.int64)
    chord_of = keys.note_chord
    striking = np.zeros((n, 5), bool)
    striking[chord_of, keys.note_finger - 1] = True
    first = np.searchsorted(chord_of, np.arange(n))

    def per_chord(values, ufunc):
        return ufunc.reduceat(values, first) if len(values) else np.zeros(n)

    return PoseArrays(
        **(
            {f.name: getattr(keys, f.name) for f in fields(HandKeys)}
            | {"onset": per_chord(strokes.onset[rows], np.minimum)}
        ),
        last_onset=per_chord(strokes.onset[rows], np.maximum),
        release=per_chord(strokes.hold_end[rows], np.maximum),
        velocity=per_chord(strokes.velocity[rows], np.add) / np.bincount(chord_of, minlength=n),
        strike_time=per_chord(strokes.onset[rows] - strokes.strike[rows], np.add) / np.bincount(chord_of, minlength=n),
        tips=np.array([kp.fingertips for kp in poses], float).reshape(n, 5, 3),
        instructed=np.array([kp.instructed for kp in poses], bool).reshape(n, 5) | striking,
        striking=striking,
        crossing=np.array([kp.technique in _CROSSING for kp in poses], bool),
        note_stroke=rows,
        arrive_location=np.array([(kp.arrival or kp.wrist).position for kp in poses], float).reshape(n, 3),
        arrive_rotation=np.array([(kp.arrival or kp.wrist).rotation for kp in poses], float).reshape(n, 3),
    )
