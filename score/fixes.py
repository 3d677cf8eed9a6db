"""Fingers the user fixes on single notes (``--fix R:C4@1.5=1``): set on the notes as
``Note.finger`` (and their hand), which the fingering keeps."""

import dataclasses
from bisect import bisect_left, bisect_right
from dataclasses import dataclass

from ..assets.keyboard import pitch_name
from .constants import FIX_TOLERANCE
from .errors import OptionsError
from .model import Hand, Note


@dataclass(frozen=True, slots=True)
class FingerFix:
    hand: Hand | None  # "R", "L" or None (the hand that plays it)
    pitch: int
    time: float  # s, the note's onset as the file plays it (before a tempo scale)
    finger: int  # 1 thumb .. 5 little
    text: str = ""  # as the user wrote it


def apply_fixes(notes: list[Note], fixes: tuple[FingerFix, ...], tolerance: float = FIX_TOLERANCE) -> list[Note]:
    """``notes`` (sorted by onset) with each fix's note given its finger, and its hand when
    the fix names one: the note of the fix's pitch struck nearest its time, within
    ``tolerance``. Raises OptionsError for a fix that matches no note."""
    if not fixes:
        return notes
    out = list(notes)
    starts = [n.start for n in notes]
    for fix in fixes:
        lo, hi = bisect_left(starts, fix.time - tolerance), bisect_right(starts, fix.time + tolerance)
        near = [i for i in range(lo, hi) if out[i].pitch == fix.pitch]
        if not near:
            raise OptionsError(
                f"the fixed finger {fix.text or fix}: no {pitch_name(fix.pitch)} (MIDI {fix.pitch}) starts within "
                f"{tolerance:g} s of {fix.time:g} s (piano-anim finger lists every note's onset)"
            )
        i = min(near, key=lambda k: (abs(out[k].start - fix.time), fix.hand is not None and out[k].hand != fix.hand))
        out[i] = dataclasses.replace(out[i], finger=fix.finger, hand=fix.hand or out[i].hand)
    return out
