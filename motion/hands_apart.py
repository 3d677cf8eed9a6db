"""Where the two hands' parts meet, the free fingertips of one keep clear of the other's.

Both thumbs waiting over the same keys, or one hand's free fingers left where the other
plays, would put one hand's pads through the other's: a free (waiting or moving) target
closer than HANDS_GAP to any fingertip target of the other hand at that moment is moved
out to HANDS_GAP from it, straight away from it but never down (into the keys).
"""

import numpy as np

from . import constants as C
from .model import interp_rows


def near_times(t, pos, other):
    """The other hand's key times (its ``other`` Curves') where a hand's fingertip path
    (keys ``t``, ``pos``) comes within twice HANDS_GAP of it: its own keys alone would
    let the other's pass through between them."""
    out = [np.zeros(0)]
    for curve in other:
        ts = curve.times[(curve.times >= t[0]) & (curve.times <= t[-1])]
        d = np.linalg.norm(interp_rows(ts, t, pos) - interp_rows(ts, curve.times, curve.values), axis=1)
        out.append(ts[d < 2 * C.HANDS_GAP])
    return np.unique(np.concatenate(out))


def clear_of(t, pos, other, side):
    """Free targets ``pos`` (n, 3) at times ``t`` of a hand (``side``), moved to at least
    HANDS_GAP from each of ``other`` (the other hand's fingertip target Curves)."""
    pos = pos.copy()
    outward = np.array([1.0 if side == "R" else -1.0, 0.0, 0.0])  # towards the hand's own side
    for curve in other:
        q = interp_rows(t, curve.times, curve.values)
        away = pos - q
        near = np.flatnonzero(np.linalg.norm(away, axis=1) < C.HANDS_GAP)
        if not len(near):
            continue
        away = away[near]
        away[:, 2] = np.maximum(away[:, 2], 0.0)
        length = np.linalg.norm(away, axis=1)
        away = np.where(length[:, None] > 1e-6, away, outward)
        pos[near] = q[near] + C.HANDS_GAP * away / np.linalg.norm(away, axis=1)[:, None]
    return pos
