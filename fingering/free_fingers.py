"""Where the fingers that play nothing wait (paper section 3.2).

A finger idle in chord i goes towards the key it plays next, looking at most
``LOOKAHEAD`` chords ahead, but stays within the comfortable span of the nearest
playing finger on each side (step 3). Then the paper's nudge: thumb, ring and little
finger move half a key to the left, index and middle half a key to the right, or a
key the other way if another fingertip is already there, so that idle fingers do not
sit on top of each other (Figure 4). Last, every idle finger keeps its side of its
neighbours, at least OCCUPIED across from them (``in_finger_order``): the pre-placement
may leave a thumb beyond the index or a ring finger beyond the middle one. The paper
describes the right hand; the left hand does the mirror image (in hand units, where it
looks like a right hand).
"""

import numpy as np

from ..assets.finger_spans import FingerSpans
from .constants import LOOKAHEAD, NUDGE, OCCUPIED


def _neighbours(playing: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per layer and finger (L, 5), the playing finger nearest to it on the thumb's side
    and on the little finger's (-1 if none)."""
    lower, upper = np.full(playing.shape, -1), np.full(playing.shape, -1)
    for j in range(1, 5):
        lower[:, j] = np.where(playing[:, j - 1], j - 1, lower[:, j - 1])
        upper[:, 4 - j] = np.where(playing[:, 5 - j], 5 - j, upper[:, 5 - j])
    return lower, upper


def in_finger_order(u, movable, gap):
    """Positions (..., n) across the keys that increase from the thumb side to the
    little-finger side (n neighbouring fingers), with the ``movable`` ones (same shape,
    bool) moved so that each is at least ``gap`` beyond its thumb-side neighbour and
    short of its little-finger-side one: a pass from the thumb side, then one back."""
    u = np.array(u, float)
    n = u.shape[-1]
    for f in range(1, n):
        u[..., f] = np.where(movable[..., f], np.maximum(u[..., f], u[..., f - 1] + gap), u[..., f])
    for f in range(n - 2, -1, -1):
        u[..., f] = np.where(movable[..., f], np.minimum(u[..., f], u[..., f + 1] - gap), u[..., f])
    return u


# Per set of playing fingers (bit f for finger f, 0-based): whether each plays, and its
# nearest playing neighbours (_neighbours): a chord's lookups by its set
_PLAYS = (np.arange(32)[:, None] >> np.arange(5)) & 1 > 0
_BITS = 1 << np.arange(5)
_LOWER, _UPPER = _neighbours(_PLAYS)


def finger_set(playing: np.ndarray) -> np.ndarray:
    """(...) the set of fingers that play (``playing``, (..., 5) bool) as a number, bit f
    for finger f (0-based): a row of _PLAYS and of the tables made by the set."""
    return playing @ _BITS  # (a product: fewer numpy calls than five slices added)


def place_free_fingers(pos: np.ndarray, spans: FingerSpans) -> np.ndarray:
    """Fingertip positions (L, 5) in hand units, from the playing positions ``pos``
    (L, 5; NaN where a finger plays nothing in that chord). Steps 2 and 3 for the five
    fingers at once; the nudges finger by finger, each seeing the fingers placed before."""
    L = len(pos)
    playing = ~np.isnan(pos)
    tips = pos.copy()
    fingers = np.arange(5)
    # Step 2: towards the key each finger plays next, nearest chord first.
    target = np.full((L, 5), np.nan)
    for k in range(min(LOOKAHEAD, L - 1), 0, -1):
        ahead = np.full((L, 5), np.nan)
        ahead[: L - k] = pos[k:]
        target = np.where(np.isnan(ahead), target, ahead)
    # Not needed soon: the relaxed hand shape around the nearest playing finger. The
    # neighbours and their spans looked up by the set of fingers that play.
    code = finger_set(playing)
    lower, upper = _LOWER, _UPPER  # per finger set
    nearest = np.where((lower >= 0) & ((upper < 0) | (fingers - lower <= upper - fingers)), lower, upper)
    # (a neighbour's place in ``pos``, flat: -1, none, is the last finger's, as an index -1
    # takes; its value is not used)
    rows = 5 * np.arange(L)[:, None]
    at = np.take(np.stack([nearest % 5, lower % 5, upper % 5]), code, axis=1) + rows  # (3, L, 5)
    relaxed_at, at_lower, at_upper = np.take(pos, at)
    table = np.stack(
        [
            fingers - nearest,
            lower >= 0,
            upper >= 0,
            spans.min_comf[lower + 1, fingers + 1],
            spans.max_comf[lower + 1, fingers + 1],
            spans.max_comf[fingers + 1, upper + 1],
            spans.min_comf[fingers + 1, upper + 1],
        ]
    )
    shift, has_lower, has_upper, min_lower, max_lower, max_upper, min_upper = np.take(table, code, axis=1)
    relaxed = relaxed_at + shift
    target = np.where(np.isnan(target), relaxed, target)
    # Step 3: within the comfortable span of the playing neighbours.
    has_lower, has_upper = has_lower > 0, has_upper > 0
    lo = np.where(has_lower, at_lower + min_lower, -np.inf)
    hi = np.where(has_lower, at_lower + max_lower, np.inf)
    lo = np.where(has_upper, np.maximum(lo, at_upper - max_upper), lo)
    hi = np.where(has_upper, np.minimum(hi, at_upper - min_upper), hi)
    with np.errstate(invalid="ignore"):  # lo + hi is -inf + inf only where unused
        x = np.where(lo <= hi, np.clip(target, lo, hi), (lo + hi) / 2).T.copy()
    # The nudge of Figure 4, the other way if that spot is taken (finger by finger, as
    # rows: whole arrays).
    tips, playing = tips.T.copy(), playing.T.copy()
    for j in range(5):
        nudged = x[j] + NUDGE[j]
        near = np.abs(nudged - tips) < OCCUPIED
        taken = near[0] | near[1] | near[2] | near[3] | near[4]  # .any(axis=0), faster
        tips[j] = np.where(playing[j], tips[j], np.where(taken, x[j] - NUDGE[j], nudged))
    return in_finger_order(tips.T, ~playing.T, OCCUPIED)
