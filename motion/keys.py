"""Key and pedal curves, and the key floor the free fingertips hover over.

A key turns about its balance-rail pivot (``assets.keyboard``: KEY_PIVOT_Y, KEY_PIVOT_Z)
by 0 .. KEY_PRESS_ANGLE. Pedals are 0 (up) .. 1 (down) with the intervals of the MIDI
pedal controllers (Performance.pedals).
"""

import numpy as np

from ..assets import keyboard as kb
from . import constants as C
from .model import LINEAR, Curve
from .timing import KeyStrokes, strike_keys

_BLACK = np.array([p for p in range(kb.LOWEST_PITCH, kb.HIGHEST_PITCH + 1) if kb.is_black(p)])
_BLACK_X = kb.key_centre_x(_BLACK)  # increasing with pitch


def hover_floor(x0, x1, y0, y1, margin=0.0):
    """Highest key top at rest under the box [x0, x1] x [y0, y1] (arrays) widened by
    ``margin`` on every side (a fingertip pad is not a point): the black keys' top where
    the box reaches one (their tops start at BLACK_KEY_FRONT_Y), else the white keys'
    top, or the key slip's top where the box is all in front of the keys. A fingertip
    moving in a straight line inside the box above this (plus a clearance) touches no
    key."""
    lo, hi = np.minimum(x0, x1) - margin, np.maximum(x0, x1) + margin
    back = np.maximum(y0, y1) + margin
    half = kb.BLACK_KEY_WIDTH / 2
    i = np.searchsorted(_BLACK_X + half, lo)
    hits = (i < len(_BLACK_X)) & (_BLACK_X[np.minimum(i, len(_BLACK_X) - 1)] - half <= hi)
    over_black = hits & (back >= kb.BLACK_KEY_FRONT_Y)
    in_front = back < 0.0
    return np.where(over_black, kb.BLACK_KEY_HEIGHT, np.where(in_front, kb.KEY_SLIP_TOP_Z, 0.0))


def pad_floor(x0, x1, y0, y1):
    """Lowest height of a free fingertip pad moving in a straight line inside the box
    [x0, x1] x [y0, y1] (arrays; x0 = x1, y0 = y1 for a point): HOVER_CLEARANCE above
    every key top (or the key slip in front of the keys) within PAD_MARGIN of it."""
    return hover_floor(x0, x1, y0, y1, C.PAD_MARGIN) + C.HOVER_CLEARANCE


def key_curves(strokes: KeyStrokes) -> dict[int, Curve]:
    """Pitch -> key angle: 0 until the strike (or part-way down, struck again from
    part-way up), accelerating down to KEY_PRESS_ANGLE at the onset (timing.strike_keys),
    held to the end of the hold, 0 again once up (or part-way, timing.REPEAT_RISE). Four
    keys per stroke and the strike's, nothing in the holds or rests."""
    a = kb.KEY_PRESS_ANGLE
    down, share = strike_keys(strokes)
    times = np.column_stack([down, strokes.hold_end, strokes.up])
    values = a * np.column_stack([share, np.ones(len(strokes)), 1.0 - strokes.rise])
    bounds = np.flatnonzero(np.diff(strokes.pitch)) + 1
    return {
        int(p[0]): Curve(t.ravel(), v.ravel(), LINEAR)
        for p, t, v in zip(np.split(strokes.pitch, bounds), np.split(times, bounds), np.split(values, bounds))
        if len(p)
    }


def pedal_curves(pedals) -> dict[str, Curve]:
    """Pedal name -> 0..1: down over PEDAL_PRESS_TIME before each interval, fully down
    through it, up over PEDAL_PRESS_TIME after it (shortened when the next interval
    starts sooner, so a pedal change is still seen going up)."""
    out = {}
    for name in sorted({p.pedal for p in pedals}):
        iv: list[list[float]] = []
        for s, e in sorted((p.start, p.end) for p in pedals if p.pedal == name):
            if iv and s - iv[-1][1] < 4 * C.MIN_KEY_STEP:  # touching: one long press
                iv[-1][1] = max(iv[-1][1], e)
            else:
                iv.append([s, max(e, s + C.MIN_KEY_STEP)])
        start, end = np.array(iv).T
        ramp_in = np.full(len(iv), C.PEDAL_PRESS_TIME)
        ramp_out = np.full(len(iv), C.PEDAL_PRESS_TIME)
        gap = start[1:] - end[:-1]
        squeeze = np.minimum(1.0, 0.4 * gap / C.PEDAL_PRESS_TIME)
        ramp_out[:-1] *= squeeze
        ramp_in[1:] *= squeeze
        times = np.stack([start - ramp_in, start, end, end + ramp_out], axis=1)
        values = np.tile([0.0, 1.0, 1.0, 0.0], (len(iv), 1))
        out[name] = Curve(times.ravel(), values.ravel(), LINEAR)
    return out
