"""Fingering (paper section 3): which finger plays every note, and where the idle
fingers wait.

``plan_performance(performance, size)`` (or ``plan_fingering(chords_per_hand, size)``)
returns a :class:`FingeringPlan`: per hand a :class:`HandPlan` of
:class:`FingeredChord`, one per chord event, with the finger of every note and the x of
all five fingertips. Notes one hand cannot play are moved to the other hand, rolled (a
chord beyond reach: its upper notes struck a little later) or left out (more than five
notes), and listed in ``FingeringPlan.reassigned``; ``FingeringPlan.played(performance)``
is the performance as the plan plays it. A finger written for a note (``Note.finger``)
is a constraint of the trellis: the plan plays the note with it and fingers the rest
around it, or drops it with a ``finger_dropped`` notice where no playable plan keeps it.
"""

from .model import FingeredChord, FingeringPlan, HandPlan, Reassignment
from .planner import plan_fingering, plan_performance

__all__ = [
    "FingeredChord",
    "FingeringPlan",
    "HandPlan",
    "Reassignment",
    "plan_fingering",
    "plan_performance",
]
