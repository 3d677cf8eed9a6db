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


def _neighbour(playing: np.ndarray, j: int, below: bool) -> np.ndarray:
    """Per layer, the playing finger nearest to j on one side (-1 if none)."""
    side = range(j - 1, -1, -1) if below else range(j + 1, 5)
    found = np.full(len(playing), -1)
    for f in side:
        found = np.where((found < 0) & playing[:, f], f, found)
    return found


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


def place_free_fingers(pos: np.ndarray, spans: FingerSpans) -> np.ndarray:
    """Fingertip positions (L, 5) in hand units, from the playing positions ``pos``
    (L, 5; NaN where a finger plays nothing in that chord)."""
    L = len(pos)
    playing = ~np.isnan(pos)
    tips = pos.copy()
    rows = np.arange(L)
    for j in range(5):
        idle = ~playing[:, j]
        # Step 2: towards the key finger j plays next, nearest chord first.
        target = np.full(L, np.nan)
        for k in range(min(LOOKAHEAD, L - 1), 0, -1):
            ahead = np.full(L, np.nan)
            ahead[: L - k] = pos[k:, j]
            target = np.where(np.isnan(ahead), target, ahead)
        # Not needed soon: the relaxed hand shape around the nearest playing finger.
        lower, upper = _neighbour(playing, j, True), _neighbour(playing, j, False)
        nearest = np.where((lower >= 0) & ((upper < 0) | (j - lower <= upper - j)), lower, upper)
        relaxed = pos[rows, nearest] + (j - nearest)
        target = np.where(np.isnan(target), relaxed, target)
        # Step 3: within the comfortable span of the playing neighbours.
        lo = np.full(L, -np.inf)
        hi = np.full(L, np.inf)
        has = lower >= 0
        a = lower[has]
        lo[has] = pos[rows[has], a] + spans.min_comf[a + 1, j + 1]
        hi[has] = pos[rows[has], a] + spans.max_comf[a + 1, j + 1]
        has = upper >= 0
        b = upper[has]
        lo[has] = np.maximum(lo[has], pos[rows[has], b] - spans.max_comf[j + 1, b + 1])
        hi[has] = np.minimum(hi[has], pos[rows[has], b] - spans.min_comf[j + 1, b + 1])
        with np.errstate(invalid="ignore"):  # lo + hi is -inf + inf only where unused
            x = np.where(lo <= hi, np.clip(target, lo, hi), (lo + hi) / 2)
            # The nudge of Figure 4, the other way if that spot is taken.
            nudged = x + NUDGE[j]
            near = np.abs(nudged[:, None] - tips) < OCCUPIED
            taken = near[:, 0] | near[:, 1] | near[:, 2] | near[:, 3] | near[:, 4]  # .any(axis=1), faster
        tips[:, j] = np.where(idle, np.where(taken, x - NUDGE[j], nudged), tips[:, j])
    return in_finger_order(tips, ~playing, OCCUPIED)
