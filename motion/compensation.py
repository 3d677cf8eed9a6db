"""Wrist compensation after a strike (section 6.3): the key's reaction lifts the wrist.

Soft notes: the wrist goes up and back (up-down). Loud notes, played from the arm: the
wrist first sinks with the stroke, rebounds up, and settles (down-up-down). The size is
proportional to the chord's velocity.
"""

import numpy as np

from . import constants as C

_TAU = np.linspace(0.0, 1.0, 7)[1:]  # keys after the onset (the onset key exists already)
_UP_DOWN = np.sin(np.pi * _TAU)
_DOWN_UP_DOWN = -np.sin(2.0 * np.pi * _TAU) * (1.0 - 0.5 * _TAU)
DEEPEST_SINK = float(-_DOWN_UP_DOWN.min())  # of a loud response, per unit of its amplitude


def compensation_keys(onset, free_until, velocity, scale=None):
    """Vertical wrist offsets after each chord's onset.

    ``onset``: (n,) chord onsets; ``free_until``: (n,) when the wrist starts its next
    transition (the response must end by then); ``velocity``: (n,) chord velocities;
    ``scale``: (n,) a share of the response per chord (1 by default; less where the rise
    would take a held key's finger off it).
    Returns (times, chord index, z offset) of the keys to add, the response squeezed
    into shorter holds and left out where less than COMPENSATION_MIN_TIME remains.
    """
    length = np.minimum(C.COMPENSATION_TIME, free_until - onset)
    chords = np.flatnonzero(length >= C.COMPENSATION_MIN_TIME)
    amp = C.COMPENSATION_AMPLITUDE * np.clip(velocity[chords], 0, 127) / 127.0
    if scale is not None:
        amp = amp * scale[chords]
    shape = np.where((velocity[chords] >= C.LOUD_VELOCITY)[:, None], _DOWN_UP_DOWN, _UP_DOWN)
    times = onset[chords, None] + length[chords, None] * _TAU
    return times.ravel(), np.repeat(chords, len(_TAU)), (amp[:, None] * shape).ravel()
