"""Fingertip targets of a chord (paper 4.1.1): where each pad touches its key.

Across the keyboard (paper Z) a pad is on its key's centre; along the key (paper X) it is
where a finger really strikes (white keys near the front, or just in front of the black
keys when the hand plays a black key nearby; black keys on their front part); its
height (paper Y) is the top of the pressed key at that point. Fingers that play nothing
wait above their pre-placed place (``FingeredChord.finger_x``).
"""

import numpy as np

from ..assets import keyboard
from ..fingering.model import FingeredChord
from . import constants as C
from .kinematics import HandModel

_ALL_PITCHES = np.arange(keyboard.LOWEST_PITCH, keyboard.HIGHEST_PITCH + 1)


def white_contact_y(model: HandModel):
    """Where fingers 1..5 strike a white key along it: the thumb at WHITE_CONTACT_Y and
    the others as far behind as their pads are in the rig's natural curl, so a hand in
    its standard pose has its pads on the keys without turning (the longer fingers play
    further in, as on a real keyboard)."""
    return C.WHITE_CONTACT_Y + model.rest_pads[:, 1] - model.rest_pads[0, 1]


def contact_points(model: HandModel, pitches, fingers, pressed=True, between_black=False):
    """Pad targets (n, 3) on the keys ``pitches`` played together by ``fingers`` (1..5);
    ``between_black``: the white keys near black ones struck between them, on the centre
    of their narrow back part (C.WHITE_CONTACT_Y_BETWEEN_BLACK)."""
    pitches = np.asarray(pitches, int)
    black = keyboard.is_black(pitches)
    x = keyboard.key_centre_x(pitches)
    y = white_contact_y(model)[np.asarray(fingers) - 1]
    if black.any():
        gap = np.abs(x[:, None] - x[black][None, :]) / keyboard.WHITE_KEY_WIDTH
        near = (gap <= C.NEAR_BLACK_KEYS).any(1)
        y = np.where(near, np.maximum(y, C.WHITE_CONTACT_Y_NEAR_BLACK), y)
        if between_black:
            inside = near & ~black
            y = np.where(inside, C.WHITE_CONTACT_Y_BETWEEN_BLACK, y)
            x = np.where(inside, keyboard.white_key_back_spans(pitches).mean(axis=1), x)
    y = np.where(black, C.BLACK_CONTACT_Y, y)
    return np.column_stack([x, y, keyboard.key_top_z(pitches, y, keyboard.KEY_PRESS_ANGLE if pressed else 0.0)])


_CENTRES = keyboard.key_centre_x(_ALL_PITCHES)
_BLACK = keyboard.is_black(_ALL_PITCHES)


def _key_under(x):
    """Pitch of the key whose top is under ``x``: a black key if x is on its top."""
    on_black = _BLACK & (np.abs(_CENTRES - x) <= keyboard.BLACK_KEY_WIDTH / 2)
    if on_black.any():
        return int(_ALL_PITCHES[on_black][0])
    return int(_ALL_PITCHES[~_BLACK][np.argmin(np.abs(_CENTRES[~_BLACK] - x))])


def chord_targets(model: HandModel, fc: FingeredChord, between_black=False):
    """(tips (5, 3), instructed (5,) bool, pitch per finger or -1) for one fingered
    chord, thumb first. Held keys count as played (they are down). ``between_black``: as
    contact_points."""
    played = dict(zip(fc.fingers, fc.chord.pitches))
    played.update({f: n.pitch for n, f in fc.held if f not in played})
    fingers = sorted(played)
    tips = np.empty((5, 3))
    instructed = np.zeros(5, bool)
    pitch = np.full(5, -1)
    if fingers:
        pts = contact_points(model, [played[f] for f in fingers], fingers, between_black=between_black)
        for f, p in zip(fingers, pts):
            tips[f - 1] = p
            instructed[f - 1] = True
            pitch[f - 1] = played[f]
    idle = np.nonzero(~instructed)[0]
    if len(idle):
        x = np.asarray(fc.finger_x)[idle]
        tips[idle] = contact_points(model, [_key_under(v) for v in x], idle + 1, pressed=False)
        tips[idle, 0] = x
        tips[idle, 2] += C.HOVER_Z
    return tips, instructed, pitch
