"""The key poses of one hand as arrays, joined to the keystrokes of their notes."""

from dataclasses import dataclass

import numpy as np

from ..assets import keyboard as kb
from ..posing.model import FINGER_OVER, THUMB_UNDER
from .timing import KeyStrokes

_CROSSING = (THUMB_UNDER, FINGER_OVER)
_EDGE = 0.002  # contact points are kept this far inside a key's top


@dataclass(frozen=True)
class PoseArrays:
    side: str
    onset: np.ndarray  # (n,) chord onsets (first note)
    last_onset: np.ndarray  # (n,) last note of the chord (rolled chords)
    release: np.ndarray  # (n,) when the chord's keys start rising (latest)
    velocity: np.ndarray  # (n,) mean velocity
    strike_time: np.ndarray  # (n,) mean key travel time of the chord
    location: np.ndarray  # (n, 3) wrist
    rotation: np.ndarray  # (n, 3)
    tips: np.ndarray  # (n, 5, 3) KeyPose.fingertips
    instructed: np.ndarray  # (n, 5) playing or holding
    striking: np.ndarray  # (n, 5) striking a key of this chord
    crossing: np.ndarray  # (n,) thumb-under / finger-over poses
    note_chord: np.ndarray  # per played note: chord index
    note_last: np.ndarray  # the last chord whose pose holds it with its finger (FingeredChord.held)
    note_finger: np.ndarray  # finger 1..5
    note_stroke: np.ndarray  # row in KeyStrokes
    note_pitch: np.ndarray
    note_end: np.ndarray  # the note's end (s)
    note_xy: np.ndarray  # (m, 2) contact point on the key top


def _on_key(pitch, x, y):
    """Clamp a contact point into the key's top: a white key's front part, or its narrow
    back part between the black keys where posing put it there (posing.fingertips'
    ``between_black``)."""
    c = kb.key_centre_x(pitch)
    black = kb.is_black(pitch)
    back = ~black & (y >= kb.WHITE_KEY_NOTCH_Y)
    half = np.where(black, kb.BLACK_KEY_WIDTH, kb.WHITE_KEY_WIDTH - kb.WHITE_KEY_GAP) / 2 - _EDGE
    narrow = kb.white_key_back_spans(pitch)
    x_lo = np.where(back, narrow[:, 0] + _EDGE, c - half)
    x_hi = np.where(back, narrow[:, 1] - _EDGE, c + half)
    y_lo = np.where(black, kb.BLACK_KEY_FRONT_Y + _EDGE, np.where(back, kb.WHITE_KEY_NOTCH_Y + _EDGE, _EDGE))
    y_hi = np.where(black | back, kb.WHITE_KEY_LENGTH - _EDGE, kb.WHITE_KEY_NOTCH_Y - _EDGE)
    return np.column_stack([np.clip(x, x_lo, x_hi), np.clip(y, y_lo, y_hi)])


def hand_poses(side, poses, row_of, strokes: KeyStrokes) -> PoseArrays:
    """``poses``: KeyPoses of hand ``side`` in time order; ``row_of``: each note of the
    performance they play (``posing.model.PosePlan.performance``) -> its row in ``strokes``."""
    n = len(poses)
    row_list: list[int] = []
    chord_list: list[int] = []
    finger_list: list[int] = []
    xy_list: list = []
    end_list: list[float] = []
    striking = np.zeros((n, 5), bool)
    index: dict = {}  # (note, finger) -> its row
    last_list: list[int] = []
    for i, kp in enumerate(poses):
        for note, finger in kp.source.held:
            j = index.get((note, finger))
            if j is not None:
                last_list[j] = i
        for note, finger in zip(kp.notes, kp.fingers):
            index[(note, finger)] = len(row_list)
            last_list.append(i)
            row_list.append(row_of[note])
            chord_list.append(i)
            finger_list.append(finger)
            xy_list.append(kp.fingertips[finger - 1][:2])
            end_list.append(note.end)
            striking[i, finger - 1] = True
    rows = np.array(row_list, np.int64)
    chord_of = np.array(chord_list, np.int64)
    pitch = strokes.pitch[rows]
    xy = np.array(xy_list, float).reshape(-1, 2)
    first = np.searchsorted(chord_of, np.arange(n))

    def per_chord(values, ufunc):
        return ufunc.reduceat(values, first) if len(values) else np.zeros(n)

    return PoseArrays(
        side=side,
        onset=per_chord(strokes.onset[rows], np.minimum),
        last_onset=per_chord(strokes.onset[rows], np.maximum),
        release=per_chord(strokes.hold_end[rows], np.maximum),
        velocity=per_chord(strokes.velocity[rows], np.add) / np.bincount(chord_of, minlength=n),
        strike_time=per_chord(strokes.onset[rows] - strokes.strike[rows], np.add) / np.bincount(chord_of, minlength=n),
        location=np.array([kp.wrist.position for kp in poses], float).reshape(n, 3),
        rotation=np.array([kp.wrist.rotation for kp in poses], float).reshape(n, 3),
        tips=np.array([kp.fingertips for kp in poses], float).reshape(n, 5, 3),
        instructed=np.array([kp.instructed for kp in poses], bool).reshape(n, 5) | striking,
        striking=striking,
        crossing=np.array([kp.technique in _CROSSING for kp in poses], bool),
        note_chord=chord_of,
        note_last=np.array(last_list, np.int64),
        note_finger=np.array(finger_list, np.int64),
        note_stroke=rows,
        note_pitch=pitch,
        note_end=np.array(end_list, float),
        note_xy=_on_key(pitch, xy[:, 0], xy[:, 1]),
    )
